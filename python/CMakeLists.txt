# The Python module `mapless`: _mapless, a pybind11 binding over the core (no middleware), and the
# pure-Python faces in mapless/ (PettingZoo's Parallel API, a batched VectorEnv, policy files).
# Built when pybind11 (pybind11-dev) and Debian's Python with numpy are found; the build tree's
# python/ folder is an importable package (PYTHONPATH=build/python), and `cmake --install` puts
# it in Debian's dist-packages.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter, whose numpy (python3-numpy) the module is for, not one earlier on PATH.
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND OR NOT Python_FOUND)
  message(STATUS "mapless: the Python module is not built (needs pybind11-dev and python3-dev)")
  return()
endif()
execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy" RESULT_VARIABLE _mapless_numpy OUTPUT_QUIET ERROR_QUIET)
if(NOT _mapless_numpy EQUAL 0)
  message(STATUS "mapless: the Python module is not built (${Python_EXECUTABLE} has no numpy: python3-numpy)")
  return()
endif()
set(MAPLESS_PYTHON_BUILT ON PARENT_SCOPE)
set(MAPLESS_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)

# NO_EXTRAS: no link-time optimisation of the binding (its core is in the static libraries).
pybind11_add_module(_mapless MODULE NO_EXTRAS src/bindings.cpp)
target_link_libraries(_mapless PRIVATE mapless_trainer mapless_warnings)
# pybind11's own headers trip -Wshadow and -Wconversion: they are included as system headers.
target_compile_options(_mapless PRIVATE -Wno-shadow -Wno-conversion)
set_target_properties(_mapless PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/mapless)
# The package's Python files beside the module, so that the build tree imports as installed.
set(MAPLESS_PY_FILES mapless/__init__.py mapless/spaces.py)
foreach(f ${MAPLESS_PY_FILES})
  configure_file(${f} ${CMAKE_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

set(MAPLESS_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING "Where `cmake --install` puts the Python package (relative to the prefix)")
install(TARGETS _mapless LIBRARY DESTINATION ${MAPLESS_PYTHON_INSTALL_DIR}/mapless COMPONENT full)
install(FILES ${MAPLESS_PY_FILES} DESTINATION ${MAPLESS_PYTHON_INSTALL_DIR}/mapless COMPONENT full)
