# live: the AR application — the four stages (capture, pose, sim+mesh, render)
# joined on the runtime's queues, mailboxes, stages and fixed-rate loop.
add_library(arfluid_live
  tool_motion.cpp
  live_pipeline.cpp
  headless_output.cpp
  profile.cpp
  stress.cpp
)
target_include_directories(arfluid_live PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(arfluid_live PUBLIC arfluid_runtime arfluid_capture arfluid_tracking arfluid_sim arfluid_sim_backend arfluid_scene arfluid_mesh arfluid_mesh_backend
                                          arfluid_render)

add_subdirectory(tests)
