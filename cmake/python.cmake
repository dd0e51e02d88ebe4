# Whether the Python module can be built: pybind11's CMake package and the interpreter named by
# DRAPE_PYTHON_EXECUTABLE with its headers. DRAPE_PYTHON defaults to ON when both are found,
# OFF in the sanitizer and fuzz builds (an instrumented extension needs the sanitizer runtime
# preloaded into python).
set(drape_python_default OFF)
if(NOT DRAPE_SANITIZE AND NOT DRAPE_FUZZ AND EXISTS ${DRAPE_PYTHON_EXECUTABLE})
  set(Python_EXECUTABLE ${DRAPE_PYTHON_EXECUTABLE})
  find_package(Python 3.11 COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG QUIET)
  if(Python_FOUND AND pybind11_FOUND)
    set(drape_python_default ON)
  endif()
endif()
option(DRAPE_PYTHON "Build the Python module drape (python/) for DRAPE_PYTHON_EXECUTABLE"
       ${drape_python_default})
if(DRAPE_PYTHON AND NOT pybind11_FOUND)
  message(FATAL_ERROR "DRAPE_PYTHON needs pybind11 (Debian pybind11-dev) and the headers of "
                      "${DRAPE_PYTHON_EXECUTABLE} (python3-dev)")
endif()
if(DRAPE_PYTHON)
  # The extension is a shared object that takes the static libraries in, so they are -fPIC.
  # -fPIC alone also lets every global function be interposed at load time, which keeps GCC from
  # inlining them inside the library (drape bench --grid 70 measured 4 % slower than the default
  # PIE build); nothing in drape relies on interposition.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()
message(STATUS "Python module: ${DRAPE_PYTHON} (${DRAPE_PYTHON_EXECUTABLE})")
