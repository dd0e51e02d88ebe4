// STREAM-style triad a[i] = b[i] + s * c[i] over arrays far larger than the caches: the memory
// bandwidth that the step's passes are measured against. Counts 24 bytes per element (two
// reads, one write), as STREAM does. Best of 10 runs, at 1 and at all threads.
//   drape_triad [--mib 256]
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

int main(int argc, char** argv) {
  std::size_t mib = 256;
  if (argc == 3 && !std::strcmp(argv[1], "--mib")) mib = std::size_t(std::atol(argv[2]));
  const std::size_t n = mib * 1024 * 1024 / sizeof(double);
  std::vector<double> a(n), b(n, 1.0), c(n, 2.0);
  const int all = omp_get_max_threads();
  for (int threads : {1, all}) {
    double best = 1e300;
    for (int run = 0; run < 10; ++run) {
      const auto begin = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(static) num_threads(threads)
      for (std::ptrdiff_t i = 0; i < std::ptrdiff_t(n); ++i) a[i] = b[i] + 3.0 * c[i];
      best = std::min(
          best, std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count());
    }
    std::printf("triad, %zu MiB per array, %d thread%s: %.2f GB/s (check %g)\n", mib, threads,
                threads == 1 ? "" : "s", 24.0 * double(n) / best / 1e9, a[n / 2]);
    if (all == 1) break;
  }
  return 0;
}
