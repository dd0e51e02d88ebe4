# libFuzzer targets (clang only; -DDRAPE_FUZZ=ON, which also instruments the library). Built by
# `make fuzz` through the drape_fuzzers target; see fuzz/README.md.
set(DRAPE_FUZZERS scene_fuzzer obj_fuzzer run_record_fuzzer checkpoint_fuzzer)
foreach(fuzzer ${DRAPE_FUZZERS})
  add_executable(${fuzzer} ${fuzzer}.cpp)
  target_include_directories(${fuzzer} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(${fuzzer} PRIVATE drape::drape)
  target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(drape_fuzzers DEPENDS ${DRAPE_FUZZERS})
