# issue 16: the nanobind module zonotrace._zonotrace (built by `pip install .` through scikit-build-core,
# which sets ZT_PYTHON=ON: see the top-level CMakeLists.txt and docs/python.md).
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT RESULT_VARIABLE _zt_nb)
if(NOT _zt_nb EQUAL 0)
  message(FATAL_ERROR "nanobind not found for ${Python_EXECUTABLE} (pip install nanobind)")
endif()
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_zonotrace NB_STATIC src/module.cpp)
target_link_libraries(_zonotrace PRIVATE zonotrace::core zonotrace::io zt_warnings)
if(TARGET zonotrace_batch)
  target_link_libraries(_zonotrace PRIVATE zonotrace::batch)
  target_compile_definitions(_zonotrace PRIVATE ZT_PY_HAVE_BATCH=1)
endif()
install(TARGETS _zonotrace LIBRARY DESTINATION zonotrace)

# Type stubs of the extension module (nanobind's stubgen imports the built module).
nanobind_add_stub(_zonotrace_stub MODULE _zonotrace OUTPUT _zonotrace.pyi
                  PYTHON_PATH $<TARGET_FILE_DIR:_zonotrace> DEPENDS _zonotrace)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/_zonotrace.pyi DESTINATION zonotrace)
