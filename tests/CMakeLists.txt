find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(drape_tests
  test_main.cpp
  physics_test.cpp
  scene_test.cpp
  model_test.cpp
  simulation_test.cpp
  jacobian_test.cpp
  solvers_test.cpp
  xpbd_float_test.cpp
  projective_test.cpp
  cli_test.cpp
  bending_test.cpp
  lab_test.cpp
  tearing_test.cpp
  contact_test.cpp
  self_collision_test.cpp
  render_test.cpp
  interaction_test.cpp
  tethers_test.cpp
  checkpoint_test.cpp
  allocation_test.cpp
  soak_test.cpp
  input_test.cpp
  cache_test.cpp
  implicit_euler_test.cpp
  step_choice_test.cpp
  reactions_test.cpp
  lab_seeds_test.cpp
  validation_test.cpp
  golden_test.cpp)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
target_include_directories(drape_tests PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(drape_tests PRIVATE drape::drape drape::lab drape::render GTest::gtest fmt::fmt
                      PkgConfig::STB)
target_compile_definitions(drape_tests PRIVATE
  DRAPE_CLI="$<TARGET_FILE:drape_cli>"
  DRAPE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  DRAPE_TEST_OUTPUT="${CMAKE_CURRENT_BINARY_DIR}/test_output")
add_dependencies(drape_tests drape_cli)
# glTF read back by an independent reader when libtinygltf-dev (a test package) is there.
find_package(TinyGLTF QUIET)
if(TinyGLTF_FOUND)
  target_compile_definitions(drape_tests PRIVATE DRAPE_HAVE_TINYGLTF=1)
  target_link_libraries(drape_tests PRIVATE TinyGLTF::TinyGLTF)
endif()
if(DRAPE_SANITIZE)
  # The sanitizer run checks memory and undefined behaviour on the same tests, at sizes that
  # keep it quick (helpers.h: kSanitized); the release run checks the physics at full size.
  target_compile_definitions(drape_tests PRIVATE DRAPE_SANITIZED=1)
endif()
# ctest runs tests side by side on the cores, so each test gets one OpenMP thread (tests that
# compare thread counts ask for threads explicitly); passive waiting avoids spinning on shared
# cores. Under the sanitizers Mesa's software rasteriser draws on the calling thread
# (LP_NUM_THREADS=0): LeakSanitizer's exit-time check now and then crashed ("Tracer caught
# signal 11") while llvmpipe's worker threads were being torn down, in the render tests. (The
# CLI runs the tests start skip that check altogether: test_main.cpp.)
set(DRAPE_TEST_ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
if(DRAPE_SANITIZE)
  list(APPEND DRAPE_TEST_ENVIRONMENT "LP_NUM_THREADS=0")
endif()
gtest_discover_tests(drape_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 ENVIRONMENT
                     "${DRAPE_TEST_ENVIRONMENT}")

# The layer rule (docs/architecture.md): every #include of include/, src/, apps/ and python/
# runs down the floors; the script names any that does not.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Layers.EveryIncludeRunsDownwards
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check-layers.py ${CMAKE_SOURCE_DIR})

# Formatting is part of the suite: code that clang-format would change fails CI.
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  file(GLOB_RECURSE DRAPE_FORMATTED CONFIGURE_DEPENDS
       ${CMAKE_SOURCE_DIR}/include/*.h ${CMAKE_SOURCE_DIR}/src/*.h ${CMAKE_SOURCE_DIR}/src/*.cpp
       ${CMAKE_SOURCE_DIR}/apps/*.h ${CMAKE_SOURCE_DIR}/apps/*.cpp ${CMAKE_SOURCE_DIR}/tests/*.h
       ${CMAKE_SOURCE_DIR}/tests/*.cpp ${CMAKE_SOURCE_DIR}/bench/*.cpp
       ${CMAKE_SOURCE_DIR}/python/*.h ${CMAKE_SOURCE_DIR}/python/*.cpp)
  add_test(NAME Format.ClangFormatIsClean
           COMMAND ${CLANG_FORMAT} --dry-run -Werror ${DRAPE_FORMATTED})
endif()

# A real client: Debian's Blender (a test package, `make deps-test`) imports the .glb and the
# PC2 and MDD caches and must find drape's positions. Release build only.
if(NOT DRAPE_SANITIZE)
  find_program(BLENDER blender PATHS /usr/bin)
  if(NOT BLENDER)
    set(BLENDER /usr/bin/blender)
  endif()
  add_test(NAME Blender.ImportsGlbPc2Mdd
           COMMAND ${CMAKE_SOURCE_DIR}/tests/blender/run.sh $<TARGET_FILE:drape_cli> ${BLENDER}
                   ${CMAKE_CURRENT_BINARY_DIR}/test_output/blender)
  set_tests_properties(Blender.ImportsGlbPc2Mdd PROPERTIES TIMEOUT 300)
endif()

# The Python module and sweeps (tests/python, pytest) for Debian's interpreter, with the module
# from this build. Not in the sanitizer build (DRAPE_PYTHON is OFF there).
if(DRAPE_PYTHON)
  set(python_tests ${CMAKE_SOURCE_DIR}/tests/python)
  add_test(NAME Python.module COMMAND ${DRAPE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                      ${python_tests}/test_module.py)
  add_test(NAME Python.sweep COMMAND ${DRAPE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                     ${python_tests}/test_sweep.py
                                     ${python_tests}/test_sweep_scheduler.py)
  set_tests_properties(Python.module Python.sweep PROPERTIES
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} TIMEOUT 300 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DRAPE_CLI=$<TARGET_FILE:drape_cli>;OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
endif()
