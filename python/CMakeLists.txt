# The Python package `graspmap` (docs/python.md): graspmap/__init__.py plus the pybind11 extension
# graspmap._graspmap, laid out in ${CMAKE_CURRENT_BINARY_DIR}/graspmap so that
# PYTHONPATH=<build>/python imports it from the build tree (the Python.Bindings test does).
# Python3 and pybind11 are found in the top-level CMakeLists.txt (the interpreter decides the ABI).
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

pybind11_add_module(graspmap_python MODULE graspmap_module.cpp graspmap_physics.cpp)
set_target_properties(graspmap_python PROPERTIES OUTPUT_NAME _graspmap
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/graspmap)
# Light libraries only: the module is what a Python controller or notebook imports.
target_link_libraries(graspmap_python PRIVATE graspmap::fixture graspmap::map graspmap::core)
target_include_directories(graspmap_python PRIVATE ${PROJECT_BINARY_DIR}/include)  # version.hpp
graspmap_set_warnings(graspmap_python)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # pybind11 links with -flto (Release); =auto runs the LTRANS jobs in parallel (and quiets lto-wrapper).
  target_link_options(graspmap_python PRIVATE -flto=auto)
endif()
# graspmap._models: object and hand models from files. It links the heavy libraries (graspmap::io and
# below), so graspmap/__init__.py imports it only when load_object or load_hand is first called.
pybind11_add_module(graspmap_python_models MODULE graspmap_models.cpp)
set_target_properties(graspmap_python_models PROPERTIES OUTPUT_NAME _models
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/graspmap)
target_link_libraries(graspmap_python_models PRIVATE graspmap::io graspmap::object graspmap::hand graspmap::core)
graspmap_set_warnings(graspmap_python_models)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_link_options(graspmap_python_models PRIVATE -flto=auto)
endif()

# The package's Python files: the module, the extensions' type stubs and the PEP 561 marker.
set(GRASPMAP_PYTHON_FILES graspmap/__init__.py graspmap/_graspmap.pyi graspmap/_models.pyi graspmap/py.typed)
foreach(_f IN LISTS GRASPMAP_PYTHON_FILES)
  configure_file(${_f} ${CMAKE_CURRENT_BINARY_DIR}/${_f} COPYONLY)
endforeach()

# Only graspmap's light targets (lib/CMakeLists.txt checks their own closures), pybind11 and Python.
get_target_property(_py_libs graspmap_python LINK_LIBRARIES)
foreach(_l IN LISTS _py_libs)
  if(NOT _l MATCHES "^(graspmap::(fixture|map|core|sim|maptools)|pybind11::.*|Python3?::.*)$")
    message(FATAL_ERROR "the Python module must link the light graspmap libraries only, but links ${_l}")
  endif()
endforeach()

# Install into <prefix>/${GRASPMAP_PYTHON_INSTALL_DIR}/graspmap, a path relative to the install prefix
# (not Python3_SITEARCH, which is absolute and would ignore `cmake --install --prefix`). Default:
# lib/pythonX.Y/dist-packages for a Debian interpreter (on its sys.path under both /usr and /usr/local),
# lib/pythonX.Y/site-packages otherwise (a venv or a python.org build, prefix = its sys.prefix).
execute_process(COMMAND ${Python3_EXECUTABLE} -c
  "import sys, sysconfig; print('dist-packages' if 'deb_system' in sysconfig.get_scheme_names() else 'site-packages')"
  OUTPUT_VARIABLE _py_site OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
set(GRASPMAP_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${_py_site}"
    CACHE STRING "Where `cmake --install` puts the graspmap Python package, relative to the prefix")
install(TARGETS graspmap_python graspmap_python_models LIBRARY DESTINATION ${GRASPMAP_PYTHON_INSTALL_DIR}/graspmap)
install(FILES ${GRASPMAP_PYTHON_FILES} DESTINATION ${GRASPMAP_PYTHON_INSTALL_DIR}/graspmap)
