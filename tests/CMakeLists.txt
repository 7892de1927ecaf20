# One GoogleTest executable per core folder: tests/<folder>/*.cpp -> zt_test_<folder>.
# tests/support/ holds header-only test helpers (independent oracles), shared by all.
set(ZT_TEST_FOLDERS arith patch enclose search certify trace stitch result io cli model batch)
foreach(folder ${ZT_TEST_FOLDERS})
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(folder MATCHES "^(model|batch)$" AND NOT TARGET zonotrace_batch)
    set(_srcs "")   # the OCCT batch path is off in this build (e.g. the asan preset)
  endif()
  if(_srcs)
    add_executable(zt_test_${folder} ${_srcs})
    target_link_libraries(zt_test_${folder} PRIVATE zonotrace::core GTest::gtest_main GTest::gmock zt_mpfr zt_warnings)
    target_include_directories(zt_test_${folder} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(zt_test_${folder} PRIVATE ZT_CASES_DIR="${ZT_CASES_DIR}"
                               ZT_CLI_PATH="$<TARGET_FILE:zonotrace>")
    if(TARGET zonotrace_io)
      target_link_libraries(zt_test_${folder} PRIVATE zonotrace::io)
    endif()
    if(TARGET zonotrace_batch AND folder MATCHES "^(model|batch)$")
      target_link_libraries(zt_test_${folder} PRIVATE zonotrace::batch)
      target_include_directories(zt_test_${folder} SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
      target_link_libraries(zt_test_${folder} PRIVATE TKernel TKMath TKG2d TKG3d TKGeomBase TKBRep TKGeomAlgo
                            TKTopAlgo TKBO TKPrim TKFillet TKBool TKMesh TKShHealing TKXSBase TKSTEP CGAL::CGAL)
      target_compile_definitions(zt_test_${folder} PRIVATE ZT_STEP_DIR="${PROJECT_SOURCE_DIR}/tests/data/step"
                                 ZT_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
    endif()
    if(folder STREQUAL "certify")   # tests the internal interval evaluator too
      target_include_directories(zt_test_${folder} PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
    endif()
    if(folder STREQUAL "cli")
      add_dependencies(zt_test_${folder} zonotrace)   # runs the built command line
    endif()
    # The seeded property test runs 1000 pairs at the engine's default work budget in the release
    # build; under the sanitizers (about 10x slower) 120 pairs of the same generators.
    # One variable only: gtest_discover_tests (CMake 3.25) flattens a list given to PROPERTIES
    # into separate arguments, so only the first entry of an ENVIRONMENT list reaches the tests
    # (the others became stray property names; escaping the semicolons does not survive its
    # post-build step). The other knobs (ZT_PROPERTY_TANGENT_COUNT, ZT_STITCH_SPLITS, ...) run
    # at their defaults in both builds.
    # Tests that need another default in the sanitizer build read ZT_TEST_SANITIZED instead.
    set(_zt_env "ZT_PROPERTY_COUNT=1000")
    if(ZT_SANITIZE)
      set(_zt_env "ZT_PROPERTY_COUNT=120")
      target_compile_definitions(zt_test_${folder} PRIVATE ZT_TEST_SANITIZED=1)
    endif()
    gtest_discover_tests(zt_test_${folder} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 ENVIRONMENT "${_zt_env}")
  endif()
endforeach()

# The picture a person opens: .vtm written by the CLI, rendered offscreen by tools/paraview/render_vtm.py.
add_test(NAME Picture.RenderVtmOfACase
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/io/render_picture.sh $<TARGET_FILE:zonotrace>
                 ${ZT_CASES_DIR}/steinmetz-cylinders.json ${PROJECT_SOURCE_DIR}/tools/paraview/render_vtm.py
                 ${CMAKE_CURRENT_BINARY_DIR}/picture)
set_tests_properties(Picture.RenderVtmOfACase PROPERTIES TIMEOUT 120)

# Fuzz findings (tests/data/fuzz/<target>/) through the fuzz targets' own entry points
# (fuzz/*.cpp with ZT_FUZZ_ENTRY_ONLY: no libFuzzer), in this normal build.
set(_zt_fuzz_dir ${PROJECT_SOURCE_DIR}/fuzz)
add_executable(zt_test_fuzz_regression fuzz_regression/fuzz_regression_test.cpp ${_zt_fuzz_dir}/case_json.cpp
                                       ${_zt_fuzz_dir}/temp_file.cpp)
target_include_directories(zt_test_fuzz_regression PRIVATE ${_zt_fuzz_dir})
target_compile_definitions(zt_test_fuzz_regression PRIVATE ZT_FUZZ_ENTRY_ONLY
                           ZT_FUZZ_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data/fuzz")
target_link_libraries(zt_test_fuzz_regression PRIVATE zonotrace::core GTest::gtest_main zt_warnings)
if(TARGET zonotrace_model)
  target_sources(zt_test_fuzz_regression PRIVATE ${_zt_fuzz_dir}/obj.cpp ${_zt_fuzz_dir}/step.cpp)
  target_link_libraries(zt_test_fuzz_regression PRIVATE zonotrace::model)
  target_compile_definitions(zt_test_fuzz_regression PRIVATE ZT_FUZZ_HAVE_MODEL)
endif()
if(TARGET zt_proto AND TARGET zonotrace_io)
  target_sources(zt_test_fuzz_regression PRIVATE ${_zt_fuzz_dir}/request.cpp ${PROJECT_SOURCE_DIR}/server/src/convert.cpp)
  target_include_directories(zt_test_fuzz_regression PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
  target_link_libraries(zt_test_fuzz_regression PRIVATE zt_proto zonotrace::io gRPC::grpc++)
  if(TARGET VTK::CommonMisc)
    target_link_libraries(zt_test_fuzz_regression PRIVATE VTK::CommonMisc)
  endif()
  target_compile_definitions(zt_test_fuzz_regression PRIVATE ZT_FUZZ_HAVE_REQUEST)
endif()
gtest_discover_tests(zt_test_fuzz_regression DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
