# issue 16: the pytest suite of the Python package, as ctest tests (run by scripts/test). The module is the
# one `pip install .` put into the repository's venv .venv/ (scripts/setup; scripts/test re-installs it
# incrementally first, so it is built from the same sources as this build's CLI, whose answers the suite
# compares with: ZT_CLI). No venv: the tests fail (they do not skip).
set(ZT_VENV_PYTHON ${PROJECT_SOURCE_DIR}/.venv/bin/python)
foreach(_zt_py_test IN ITEMS "Cases:test_cases.py test_errors.py test_stubs.py" "Batch:test_batch.py"
                             "CadQuery:test_cadquery.py test_section_export.py" "Cluster:test_cluster.py")
  string(REPLACE ":" ";" _zt_parts "${_zt_py_test}")
  list(GET _zt_parts 0 _zt_name)
  list(GET _zt_parts 1 _zt_files)
  separate_arguments(_zt_files)
  list(TRANSFORM _zt_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  add_test(NAME Python.${_zt_name}
           COMMAND ${ZT_VENV_PYTHON} -m pytest -q -p no:cacheprovider --rootdir ${CMAKE_CURRENT_SOURCE_DIR} ${_zt_files}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(Python.${_zt_name} PROPERTIES ENVIRONMENT "ZT_CLI=$<TARGET_FILE:zonotrace>;PYTHONDONTWRITEBYTECODE=1"
                       TIMEOUT 600 LABELS python)
endforeach()
