# The Python package's tests: pytest (Debian's python3-pytest) run through ctest, one ctest test per file so
# that `ctest --parallel` spreads them. Each imports the package from <build>/python, as built.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE pytest_missing OUTPUT_QUIET ERROR_QUIET)
if(pytest_missing)
  message(FATAL_ERROR "toptraj's Python tests need pytest for ${Python3_EXECUTABLE}: install the Debian package "
                      "'python3-pytest' (or run scripts/setup.sh), or configure with -DTOPTRAJ_PYTHON=OFF")
endif()

set(environment
  PYTHONPATH=${PROJECT_BINARY_DIR}/python
  PYTHONDONTWRITEBYTECODE=1
  TOPTRAJ_SOURCE_DIR=${PROJECT_SOURCE_DIR}
  TOPTRAJ_CLI_PATH=$<$<TARGET_EXISTS:toptraj_cli>:$<TARGET_FILE:toptraj_cli>>)

file(GLOB test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file ${test_files})
  get_filename_component(name ${test_file} NAME_WE)
  # --confcutdir: no conftest.py above this folder is loaded (a stray /tmp/conftest.py broke a clone in /tmp).
  set(command ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider --confcutdir=${CMAKE_CURRENT_SOURCE_DIR} ${test_file})
  if(name STREQUAL "test_install")
    # Builds the whole library again through pip (minutes): only with the long runs.
    add_test(NAME python.${name}.long COMMAND ${command})
    set_tests_properties(python.${name}.long PROPERTIES LABELS long ENVIRONMENT "${environment}" TIMEOUT 1800)
    continue()
  endif()
  add_test(NAME python.${name} COMMAND ${command})
  set_tests_properties(python.${name} PROPERTIES LABELS unit ENVIRONMENT "${environment}")
  # The same file with the long runs' larger case sets (TOPTRAJ_LONG_TESTS=1).
  add_test(NAME python.${name}.long COMMAND ${command})
  set_tests_properties(python.${name}.long PROPERTIES LABELS long ENVIRONMENT "${environment};TOPTRAJ_LONG_TESTS=1")
endforeach()
