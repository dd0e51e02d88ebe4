// Floating-point exceptions trap in every test: a NaN, a division by zero or an overflow fails
// the test loudly (SIGFPE) instead of spreading silently through a simulation.
#include <gtest/gtest.h>
#include <cfenv>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
  return RUN_ALL_TESTS();
}
