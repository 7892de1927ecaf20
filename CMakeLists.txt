cmake_minimum_required(VERSION 3.25)
project(zonotrace VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

# --- issue 16: the Python module (pip install . -> pyproject.toml, scikit-build-core) -------------------
# ZT_PYTHON builds only the libraries (core, io, and model + batch when OpenCASCADE, CGAL and OpenSubdiv
# are found) and the nanobind module zonotrace._zonotrace (python/): no CLI, server, benchmarks or tests.
option(ZT_PYTHON "Build the Python module only (libraries + python/; used by pip install .)" OFF)
if(ZT_PYTHON)
  set(ZT_BUILD_TESTS OFF)            # normal variables win over option() (CMP0077, NEW since 3.13)
  set(ZT_BUILD_BENCH OFF)
  set(ZT_BUILD_SERVER OFF)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)   # the static libraries end up in a shared module
endif()
# --- end issue 16 --------------------------------------------------------------------------------------
option(ZT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ZT_BUILD_TESTS "Build the test suite" ON)
option(ZT_BUILD_BENCH "Build the benchmarks" ON)
option(ZT_BUILD_SERVER "Build the gRPC server zonotrace-server" ON)
option(ZT_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; see fuzz/README.md)" OFF)

# Project-wide warning set; applied to our targets only (not to dependencies).
add_library(zt_warnings INTERFACE)
target_compile_options(zt_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(ZT_SANITIZE)
  target_compile_options(zt_warnings INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(zt_warnings INTERFACE -fsanitize=address,undefined)
endif()

if(ZT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ZT_FUZZ needs clang++ (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ (scripts/fuzz does this)")
  endif()
  # Every library of this build dir gets coverage counters and the sanitizers, so the fuzzer sees
  # into the readers; the targets themselves link libFuzzer (fuzz/CMakeLists.txt). System libraries
  # (OCCT, OpenMesh, OpenSubdiv, gRPC) stay uninstrumented.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

enable_testing()
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
# Writers (core/src/io): glTF via Debian's prebuilt tinygltf (no TINYGLTF_IMPLEMENTATION),
# VTK XML (always list COMPONENTS: without them configure looks for Qt), OpenMesh for tessellation.
find_package(TinyGLTF CONFIG REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonMisc IOXML)
find_package(OpenMesh CONFIG REQUIRED)   # no version argument: Debian ships no version file
if(ZT_PYTHON)  # issue 16: model + batch only when their libraries are there
  find_package(OpenCASCADE QUIET)
  find_package(CGAL CONFIG QUIET)
  find_path(OSD_INCLUDE_DIR opensubdiv/far/topologyRefiner.h)
  find_library(OSD_CPU_LIBRARY osdCPU)
  if(OpenCASCADE_FOUND AND CGAL_FOUND AND OSD_INCLUDE_DIR AND OSD_CPU_LIBRARY)
    set(ZT_BUILD_BATCH ON)
  else()
    message(STATUS "zonotrace: OpenCASCADE/CGAL/OpenSubdiv not all found: the Python module has no Model/batch")
    set(ZT_BUILD_BATCH OFF)
  endif()
endif()
option(ZT_BUILD_BATCH "Build the batch job (STEP/subdivision models; OCCT, OpenSubdiv, CGAL)" ON)
if(ZT_BUILD_BATCH)
  # core/src/model (OCCT STEP reader, OpenSubdiv Far, OpenMesh) and core/src/batch (CGAL box_intersection_d).
  find_package(OpenCASCADE REQUIRED)      # toolkits are linked by plain name (TKernel, TKSTEP, ...)
  find_package(CGAL CONFIG REQUIRED)
  # Debian's OpenSubdivConfig.cmake is broken (references a missing libosdCPU.a): find it by hand.
  find_path(OSD_INCLUDE_DIR opensubdiv/far/topologyRefiner.h REQUIRED)
  find_library(OSD_CPU_LIBRARY osdCPU REQUIRED)
endif()
if(ZT_BUILD_SERVER)
  # Imported targets are directory-scoped: find them here so proto/, server/ and tests/ all see them.
  find_package(Protobuf REQUIRED)         # module mode: Debian ships no protobuf-config.cmake
  find_package(gRPC CONFIG REQUIRED)      # gRPC::grpc++, gRPC::grpc++_reflection, gRPC::grpc_cpp_plugin
endif()
if(ZT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # MPFR: high-precision reference values in the soundness tests.
  find_path(MPFR_INCLUDE_DIR mpfr.h REQUIRED)
  find_library(MPFR_LIBRARY mpfr REQUIRED)
  find_library(GMP_LIBRARY gmp REQUIRED)
  add_library(zt_mpfr INTERFACE)
  target_include_directories(zt_mpfr INTERFACE ${MPFR_INCLUDE_DIR})
  target_link_libraries(zt_mpfr INTERFACE ${MPFR_LIBRARY} ${GMP_LIBRARY})
endif()
if(ZT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

set(ZT_CASES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/tests/cases)

add_subdirectory(core)
if(ZT_PYTHON)
  add_subdirectory(python)
else()
  add_subdirectory(tools)
endif()
if(ZT_BUILD_SERVER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/proto/CMakeLists.txt)
  add_subdirectory(proto)
  add_subdirectory(server)
endif()
if(ZT_FUZZ)
  add_subdirectory(fuzz)
endif()
if(ZT_BUILD_TESTS)
  add_subdirectory(tests)
  # issue 16: the Python package's pytest suite (needs the batch job; not in the sanitizer/fuzz builds)
  if(TARGET zonotrace_batch AND NOT ZT_SANITIZE AND NOT ZT_FUZZ)
    add_subdirectory(tests/python)
  endif()
endif()
if(ZT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
