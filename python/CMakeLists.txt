# The Python module: the extension drape._drape (pybind11) and the pure-Python package around
# it, both put in ${CMAKE_BINARY_DIR}/python/drape so that PYTHONPATH=build/python imports it.
set(DRAPE_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
pybind11_add_module(drape_python MODULE drape_module.cpp sim_binding.cpp library_binding.cpp)
set_target_properties(drape_python PROPERTIES OUTPUT_NAME _drape
                      LIBRARY_OUTPUT_DIRECTORY ${DRAPE_PYTHON_DIR}/drape)
target_link_libraries(drape_python PRIVATE drape::drape drape::lab fmt::fmt)

file(GLOB DRAPE_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/drape/*.py)
set(drape_python_copies)
foreach(source ${DRAPE_PYTHON_SOURCES})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${DRAPE_PYTHON_DIR}/drape/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source}
                             ${DRAPE_PYTHON_DIR}/drape/${name}
                     DEPENDS ${source})
  list(APPEND drape_python_copies ${DRAPE_PYTHON_DIR}/drape/${name})
endforeach()
add_custom_target(drape_python_package ALL DEPENDS ${drape_python_copies})
add_dependencies(drape_python drape_python_package)

# cmake --install: into the prefix's lib/python3.X/dist-packages, which Debian's interpreter
# searches for /usr/local (the default prefix) and /usr.
set(DRAPE_PYTHON_INSTALL_DIR
    lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
    CACHE STRING "where cmake --install puts the package, relative to the prefix")
install(TARGETS drape_python LIBRARY DESTINATION ${DRAPE_PYTHON_INSTALL_DIR}/drape)
install(FILES ${DRAPE_PYTHON_SOURCES} DESTINATION ${DRAPE_PYTHON_INSTALL_DIR}/drape)
