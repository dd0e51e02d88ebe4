find_package(benchmark REQUIRED)
add_executable(drape_bench step_bench.cpp)
target_link_libraries(drape_bench PRIVATE drape::drape benchmark::benchmark)

# Memory bandwidth of this machine (STREAM-style triad), to put the step's figures against.
add_executable(drape_triad triad.cpp)
target_link_libraries(drape_triad PRIVATE OpenMP::OpenMP_CXX)

# The peer benchmark is the only target that links Bullet (Debian 3.24, its default
# single-precision build).
find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(BULLET IMPORTED_TARGET bullet)
endif()
if(BULLET_FOUND)
  add_executable(drape_peer_bench peer_bullet.cpp)
  target_link_libraries(drape_peer_bench PRIVATE drape::drape fmt::fmt PkgConfig::BULLET)
  if(TARGET drape_tests)  # the suite's smoke test of it (tests/cli_test.cpp)
    target_compile_definitions(drape_tests PRIVATE
                               DRAPE_PEER_BENCH="$<TARGET_FILE:drape_peer_bench>")
    add_dependencies(drape_tests drape_peer_bench)
  endif()
else()
  message(STATUS "Bullet not found (libbullet-dev): drape_peer_bench is not built")
endif()
