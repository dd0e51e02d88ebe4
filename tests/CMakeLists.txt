find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(drape_tests
  test_main.cpp
  physics_test.cpp
  scene_test.cpp
  model_test.cpp
  simulation_test.cpp
  cli_test.cpp)
target_include_directories(drape_tests PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(drape_tests PRIVATE drape::drape GTest::gtest fmt::fmt)
target_compile_definitions(drape_tests PRIVATE
  DRAPE_CLI="$<TARGET_FILE:drape_cli>"
  DRAPE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(drape_tests drape_cli)
gtest_discover_tests(drape_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
