# The `zonotrace` command line: parses, validates and calls the core; holds no geometry.
file(GLOB ZT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(zonotrace ${ZT_CLI_SOURCES})
target_link_libraries(zonotrace PRIVATE zonotrace::core CLI11::CLI11 zt_warnings)
set_target_properties(zonotrace PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
if(TARGET zonotrace_io)
  target_link_libraries(zonotrace PRIVATE zonotrace::io)
endif()
if(TARGET zonotrace_batch)
  target_link_libraries(zonotrace PRIVATE zonotrace::batch)
endif()

# --- Kubernetes manifest (issue 15) ---------------------------------------------------------------------
# docker/k8s/*.yaml: strict offline schema check (kubernetes-validate, pinned, schemas in the package) at
# the pinned Kubernetes versions, then the policy check (non-root, read-only root, no capabilities,
# seccomp, resources, grpc probes, shutdown timing) and its self-test. tools/k8s/validate creates
# tools/k8s/.venv when missing (scripts/setup does too); if it cannot, the test FAILS rather than skips.
if(ZT_BUILD_TESTS)
  add_test(NAME K8s.Manifest COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/k8s/validate)
  set_tests_properties(K8s.Manifest PROPERTIES TIMEOUT 300 LABELS k8s)
endif()
