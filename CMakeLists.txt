cmake_minimum_required(VERSION 3.25)
project(drape VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(DRAPE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DRAPE_BUILD_TESTS "Build the tests" ON)
option(DRAPE_BUILD_BENCH "Build the benchmarks" ON)
option(DRAPE_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments the library)" OFF)
# The Python module (python/): Debian's interpreter, whose packages (pybind11-dev, python3-numpy)
# are the ones installed; a python3 earlier on PATH (pyenv) does not see them.
set(DRAPE_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the interpreter the module is for")
include(cmake/python.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

add_compile_options(-Wall -Wextra -Wpedantic)
# No fused multiply-add contraction: the same source gives the same bits on every build.
add_compile_options(-ffp-contract=off)
if(DRAPE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DRAPE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DRAPE_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer in every object; the fuzz targets add -fsanitize=fuzzer (its main).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The scenes/, materials/ and assets/ folders are compiled into the library so that built-in scenes and
# the material library always work.
file(GLOB_RECURSE DRAPE_ASSETS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/scenes/*.toml
     ${CMAKE_SOURCE_DIR}/scenes/*.obj ${CMAKE_SOURCE_DIR}/materials/*.toml
     ${CMAKE_SOURCE_DIR}/assets/*.obj)
set(DRAPE_ASSETS_CPP ${CMAKE_BINARY_DIR}/generated/builtin_assets.cpp)
add_custom_command(
  OUTPUT ${DRAPE_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DSCENES_DIR=${CMAKE_SOURCE_DIR}/scenes
          -DMATERIALS_DIR=${CMAKE_SOURCE_DIR}/materials -DASSETS_DIR=${CMAKE_SOURCE_DIR}/assets
          -DOUTPUT=${DRAPE_ASSETS_CPP}
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_assets.cmake
  DEPENDS ${DRAPE_ASSETS} ${CMAKE_SOURCE_DIR}/cmake/embed_assets.cmake
  COMMENT "Embedding scenes/, materials/ and assets/")

add_library(drape
  src/scene/scene.cpp
  src/scene/scene_colliders.cpp
  src/scene/scene_memory.cpp
  src/scene/scene_output.cpp
  src/scene/material_library.cpp
  src/io/toml_reader.cpp
  src/io/obj_reader.cpp
  src/io/assets.cpp
  src/output/output.cpp
  src/output/cache.cpp
  src/output/cache_spool.cpp
  src/output/cache_pc2.cpp
  src/output/cache_mdd.cpp
  src/output/cache_glb.cpp
  src/output/cache_usda.cpp
  src/output/cache_colliders.cpp
  src/output/png.cpp
  src/output/run_record.cpp
  src/model/model.cpp
  src/model/grid.cpp
  src/model/hinges.cpp
  src/model/selectors.cpp
  src/model/kinematics.cpp
  src/solvers/forces.cpp
  src/solvers/symplectic_euler.cpp
  src/solvers/explicit_euler.cpp
  src/solvers/verlet.cpp
  src/solvers/implicit_euler.cpp
  src/solvers/implicit_euler_factor.cpp
  src/solvers/block_factor.cpp
  src/solvers/xpbd.cpp
  src/solvers/xpbd_kernel.cpp
  src/solvers/xpbd_tethers.cpp
  src/solvers/projective.cpp
  src/solvers/projective_factor.cpp
  src/solvers/registry.cpp
  src/solvers/step_choice.cpp
  src/collision/collide.cpp
  src/collision/box.cpp
  src/collision/capsule.cpp
  src/collision/mesh.cpp
  src/collision/mesh_check.cpp
  src/collision/self.cpp
  src/collision/self_candidates.cpp
  src/collision/self_intersections.cpp
  src/collision/plane.cpp
  src/collision/sphere.cpp
  src/collision/sphere_fit.cpp
  src/collision/shapes.cpp
  src/collision/collider_meshes.cpp
  src/tearing/progressive.cpp
  src/tearing/split.cpp
  src/tearing/threshold.cpp
  src/sim/simulation.cpp
  src/sim/interaction.cpp
  src/sim/stats.cpp
  src/sim/reactions.cpp
  src/sim/checkpoint.cpp
  ${DRAPE_ASSETS_CPP})
add_library(drape::drape ALIAS drape)
# The XPBD step and its float kernels give the same bits whatever the vector width or the
# thread's share of a colour: no fused multiply-adds there (solvers/xpbd_kernel.cpp).
set_source_files_properties(src/solvers/xpbd.cpp src/solvers/xpbd_kernel.cpp PROPERTIES
                            COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
target_include_directories(drape PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(drape PUBLIC Eigen3::Eigen PRIVATE tomlplusplus::tomlplusplus
                      tinyobjloader::tinyobjloader fmt::fmt OpenMP::OpenMP_CXX)

# The textile lab (include/drape/lab.h): its tests are scenes run on the library, so it sits
# on top of it as its own target.
add_library(drape_lab src/lab/settle.cpp src/lab/cantilever.cpp src/lab/cusick.cpp
                      src/lab/validation.cpp)
add_library(drape::lab ALIAS drape_lab)
target_include_directories(drape_lab PUBLIC ${CMAKE_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(drape_lab PUBLIC drape::drape PRIVATE fmt::fmt)

# Pictures: the OpenGL renderer, shared by headless rendering (EGL) and the viewer.
add_library(drape_render src/render/scene.cpp src/render/renderer.cpp src/render/offscreen.cpp)
add_library(drape::render ALIAS drape_render)
target_include_directories(drape_render PUBLIC ${CMAKE_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(drape_render PUBLIC drape::drape PRIVATE PkgConfig::EPOXY fmt::fmt)

add_executable(drape_cli apps/drape/main.cpp apps/drape/command.cpp apps/drape/output_folder.cpp
               apps/drape/progress.cpp apps/drape/run_command.cpp apps/drape/render_command.cpp
               apps/drape/view_command.cpp apps/drape/viewer/viewer.cpp
               apps/drape/viewer/viewer_input.cpp apps/drape/viewer/viewer_panels.cpp
               apps/drape/export_command.cpp apps/drape/scenes_command.cpp
               apps/drape/info_command.cpp apps/drape/bench_command.cpp apps/drape/bench_scaling.cpp
               apps/drape/materials_command.cpp apps/drape/lab_command.cpp
               apps/drape/validate_command.cpp apps/drape/validate_plot.cpp
               apps/drape/sweep_command.cpp)
set_target_properties(drape_cli PROPERTIES OUTPUT_NAME drape)
target_link_libraries(drape_cli PRIVATE drape::drape drape::lab drape::render CLI11::CLI11 fmt::fmt
                      PkgConfig::GLFW PkgConfig::IMGUI PkgConfig::EPOXY)

if(DRAPE_PYTHON)
  add_subdirectory(python)
  # `drape sweep` runs the interpreter on the package: the build tree's, else the installed one.
  target_compile_definitions(drape_cli PRIVATE
    DRAPE_PYTHON_EXECUTABLE="${DRAPE_PYTHON_EXECUTABLE}"
    DRAPE_PYTHON_BUILD_DIR="${CMAKE_BINARY_DIR}/python"
    DRAPE_PYTHON_INSTALL_DIR="${CMAKE_INSTALL_PREFIX}/${DRAPE_PYTHON_INSTALL_DIR}")
endif()
if(DRAPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DRAPE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DRAPE_FUZZ)
  add_subdirectory(fuzz)
endif()
