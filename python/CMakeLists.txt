# The Python package `chaintune`: the extension _chaintune (pybind11) and python/chaintune/,
# assembled in build/python/chaintune so that PYTHONPATH=build/python imports it. Built against
# Debian's /usr/bin/python3 (the first python3 on PATH may be another one, without Debian's
# numpy); off when Debian's pybind11-dev is missing.
set(Python_EXECUTABLE /usr/bin/python3)
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "chaintune: no Python bindings (needs pybind11-dev and /usr/bin/python3)")
  return()
endif()
message(STATUS "chaintune: Python bindings for ${Python_EXECUTABLE} (${Python_VERSION})")
set(CHAINTUNE_PYTHON_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
# NO_EXTRAS: no link-time optimisation of the module (it only binds the static libraries, and
# GCC's LTO link warns "using serial compilation"), no stripping.
pybind11_add_module(_chaintune NO_EXTRAS src/module.cc)
target_link_libraries(_chaintune PRIVATE chaintune::workflow)
set_target_properties(_chaintune PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/chaintune)
target_compile_definitions(_chaintune PRIVATE CHAINTUNE_VERSION="${PROJECT_VERSION}")
# The package's Python files (sources, stubs, py.typed) beside the module.
file(GLOB chaintune_package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/chaintune/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/chaintune/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/chaintune/py.typed)
# A target of every build (copy_if_different: nothing when they are the same), so that an edit of
# a .py file reaches build/python without relinking the module.
add_custom_target(chaintune_python_files ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/python/chaintune
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${chaintune_package_files} ${CMAKE_BINARY_DIR}/python/chaintune/
  COMMENT "" VERBATIM)
add_dependencies(_chaintune chaintune_python_files)

if(CHAINTUNE_BUILD_TESTS)
  # pytest: the bindings against the CLI, the example notebook executed headless, the docs'
  # links, `pip install .` into a fresh virtual environment (CTest entries, so that CTest runs
  # them beside the others).
  foreach(part bindings notebook docs install)
    if(part STREQUAL "bindings")
      set(select -k "not notebook" ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_chaintune.py)
    elseif(part STREQUAL "notebook")
      set(select -k notebook ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_chaintune.py)
    elseif(part STREQUAL "install")
      set(select ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_install.py)
    else()
      set(select ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_docs.py)
    endif()
    add_test(NAME python_${part} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${select}
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(python_${part} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;CHAINTUNE_CLI=$<TARGET_FILE:chaintune>;CHAINTUNE_BUILD_DIR=${CMAKE_BINARY_DIR};MPLBACKEND=Agg;PYDEVD_DISABLE_FILE_VALIDATION=1"
      TIMEOUT 600)
  endforeach()
endif()
