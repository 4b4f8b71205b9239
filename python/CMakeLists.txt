# The Python package roasweep (docs/python.md), assembled in <build>/python/roasweep
# so that PYTHONPATH=<build>/python imports it from the build tree: the pure-Python files of
# python/roasweep/ (symbolic links, so edits need no rebuild) and the pybind11 extension
# roasweep._core. Built only with ROASWEEP_PYTHON=ON (top-level CMakeLists.txt).
set(ROASWEEP_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
set(_pkg ${ROASWEEP_PYTHON_DIR}/roasweep)
file(MAKE_DIRECTORY ${_pkg})
file(GLOB _py_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/roasweep/*.py)
foreach(_f ${_py_files})
  get_filename_component(_name ${_f} NAME)
  file(CREATE_LINK ${_f} ${_pkg}/${_name} SYMBOLIC)
endforeach()

# NO_EXTRAS: no LTO (the static libraries it links are not LTO objects) and no stripping.
pybind11_add_module(roasweep_python_core MODULE NO_EXTRAS src/core.cpp)
set_target_properties(roasweep_python_core PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${_pkg})
target_link_libraries(roasweep_python_core PRIVATE roasweep_sweeps)

if(ROASWEEP_BUILD_TESTS)
  add_dependencies(roasweep_suite roasweep_python_core)
  # pytest (Debian python3-pytest) on each test file; the tests that need the CLI find it in
  # ROASWEEP_BINARY. No cache or bytecode is written into the source tree.
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(_t ${_tests})
    get_filename_component(_name ${_t} NAME_WE)
    add_test(NAME python_${_name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${_t}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    # COST 10: each takes seconds (most GoogleTest cases well under one), so on a fresh clone,
    # with no timing history, ctest starts them early instead of leaving one at the end.
    set_tests_properties(python_${_name} PROPERTIES
      TIMEOUT 300 COST 10
      ENVIRONMENT "PYTHONPATH=${ROASWEEP_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;ROASWEEP_BINARY=$<TARGET_FILE:roasweep>;ROASWEEP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
