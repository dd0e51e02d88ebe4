find_package(benchmark REQUIRED)
add_executable(drape_bench step_bench.cpp)
target_link_libraries(drape_bench PRIVATE drape::drape benchmark::benchmark)
