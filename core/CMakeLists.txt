# zonotrace::core — the geometry library. One folder per data-flow stage
# (see DESIGN.md); sources are picked up per folder so adding a file needs no edit here.
# Heavy dependencies stay in their own folder's library: io/ (VTK, tinygltf, OpenMesh)
# builds zonotrace::io, so the core builds and tests fast without them.
file(GLOB_RECURSE ZT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER ZT_CORE_SOURCES EXCLUDE REGEX "/src/io/")
list(FILTER ZT_CORE_SOURCES EXCLUDE REGEX "/src/(model|batch)/")
add_library(zonotrace_core STATIC ${ZT_CORE_SOURCES})
add_library(zonotrace::core ALIAS zonotrace_core)
target_include_directories(zonotrace_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(zonotrace_core PUBLIC nlohmann_json::nlohmann_json Threads::Threads
                                     PRIVATE zt_warnings)
target_compile_definitions(zonotrace_core PUBLIC ZT_VERSION="${PROJECT_VERSION}")

# zonotrace::io — result writers (JSON, glTF/GLB, VTK .vtp/.vtm) and patch tessellation.
file(GLOB_RECURSE ZT_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/io/*.cpp)
if(ZT_IO_SOURCES)
  add_library(zonotrace_io STATIC ${ZT_IO_SOURCES})
  add_library(zonotrace::io ALIAS zonotrace_io)
  target_link_libraries(zonotrace_io PUBLIC zonotrace::core
                                     PRIVATE TinyGLTF::TinyGLTF OpenMeshCore ${VTK_LIBRARIES} zt_warnings)
  vtk_module_autoinit(TARGETS zonotrace_io MODULES ${VTK_LIBRARIES})
endif()

# zonotrace::model — STEP faces (OCCT) and Catmull-Clark meshes (OpenSubdiv Far, OpenMesh) as
# Bezier patches with their face parameters and trims; zonotrace::batch — broad phase (CGAL
# box_intersection_d), parallel pair loop, stitching, JSON Lines/resume/shards, progress.
if(ZT_BUILD_BATCH)
  file(GLOB_RECURSE ZT_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/model/*.cpp)
  add_library(zonotrace_model STATIC ${ZT_MODEL_SOURCES})
  add_library(zonotrace::model ALIAS zonotrace_model)
  target_include_directories(zonotrace_model SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR} ${OSD_INCLUDE_DIR})
  target_link_libraries(zonotrace_model PUBLIC zonotrace::core
                        PRIVATE TKernel TKMath TKG2d TKG3d TKGeomBase TKBRep TKGeomAlgo TKTopAlgo TKBO
                                TKShHealing TKXSBase TKSTEP TKMesh ${OSD_CPU_LIBRARY} OpenMeshCore zt_warnings)
  file(GLOB_RECURSE ZT_BATCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/batch/*.cpp)
  add_library(zonotrace_batch STATIC ${ZT_BATCH_SOURCES})
  add_library(zonotrace::batch ALIAS zonotrace_batch)
  target_link_libraries(zonotrace_batch PUBLIC zonotrace::model Threads::Threads PRIVATE CGAL::CGAL zt_warnings)
  # -o OUT.step / OUT.brep: the joined section as OCCT edges (src/batch/export.cpp)
  target_include_directories(zonotrace_batch SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
  target_link_libraries(zonotrace_batch PRIVATE TKernel TKMath TKG2d TKG3d TKGeomBase TKBRep TKGeomAlgo TKTopAlgo
                        TKXSBase TKSTEP)
  target_compile_definitions(zonotrace_batch PUBLIC ZT_HAVE_BATCH=1)
  if(TARGET zonotrace_io)  # -o OUT.vtm / .glb: all curves of the job through the result writers
    target_link_libraries(zonotrace_batch PRIVATE zonotrace::io)
    target_compile_definitions(zonotrace_batch PRIVATE ZT_HAVE_IO=1)
  endif()
endif()

# The interval patch evaluation switches the FPU to upward rounding (certify/interval_net.cpp):
# no constant folding or FMA contraction across the switch.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/certify/interval_net.cpp
                            PROPERTIES COMPILE_OPTIONS "-frounding-math;-ffp-contract=off")
