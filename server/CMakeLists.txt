# zonotrace-server: the zonotrace.v1.Intersector gRPC service (see README.md here).
# gRPC stays in this folder (and proto/): the core builds and tests without it.

# The service without main(), shared by the executable and its tests.
add_library(zt_server_lib STATIC src/convert.cpp src/log.cpp src/security.cpp src/service.cpp)
target_include_directories(zt_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(zt_server_lib PUBLIC zt_proto zonotrace::core zonotrace::io gRPC::grpc++ nlohmann_json::nlohmann_json Threads::Threads
                                    PRIVATE zt_warnings)
# zonotrace::io uses vtkErrorCode (libvtkCommonMisc), which the top level does not list in VTK's
# COMPONENTS; without it the link fails with "DSO missing from command line". Harmless once io links it.
if(TARGET VTK::CommonMisc)
  target_link_libraries(zt_server_lib PUBLIC VTK::CommonMisc)
endif()

add_executable(zonotrace-server src/main.cpp)
# zt_proto again, directly: an OBJECT library's objects are linked only into its direct consumers, and
# health.pb.cc.o / error_details.pb.cc.o must be linked so reflection can describe them (STACK.md §1).
target_link_libraries(zonotrace-server PRIVATE zt_server_lib zt_proto gRPC::grpc++_reflection CLI11::CLI11
                                       zt_warnings)
set_target_properties(zonotrace-server PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# tests/server/*.cpp -> zt_test_server: end-to-end tests against a real zonotrace-server child process
# on a free loopback port (C++ client, grpcurl, the Python client).
if(ZT_BUILD_TESTS)
  file(GLOB _zt_server_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/server/*.cpp)
  if(_zt_server_tests)
    add_executable(zt_test_server ${_zt_server_tests})
    target_link_libraries(zt_test_server PRIVATE zt_server_lib zt_proto GTest::gtest_main zt_warnings)
    target_include_directories(zt_test_server PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_compile_definitions(zt_test_server PRIVATE
      ZT_CASES_DIR="${ZT_CASES_DIR}"
      ZT_SERVER_PATH="$<TARGET_FILE:zonotrace-server>"
      ZT_CLI_PATH="$<TARGET_FILE:zonotrace>"
      ZT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(zt_test_server zonotrace-server zonotrace)
    gtest_discover_tests(zt_test_server DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS server)
  endif()
endif()

# Baseline for the gRPC load test (server/bench/ghz_load.sh): the same case mix through intersect() in-process.
add_executable(zt_inprocess_throughput bench/inprocess_throughput.cpp)
target_link_libraries(zt_inprocess_throughput PRIVATE zonotrace::core zt_warnings)
