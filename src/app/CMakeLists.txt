# app: the `arfluid` executable — command-line parsing and one file per subcommand.
# Core-only builds (GPU machines without Debian's -dev packages) make the
# commands that need neither OpenCV nor Vulkan: sim, mesh, bench
# runtime|pipeline|sim|mesh|stage, so GPU numbers come from the same commands.
set(_core_commands
  main.cpp
  number_options.cpp
  progress.cpp
  stop_signal.cpp
  out_dir.cpp
  version.cpp
  cmd_sim.cpp
  cmd_mesh.cpp
  cmd_bench_runtime.cpp
  cmd_bench_pipeline.cpp
  cmd_bench_sim.cpp
  cmd_bench_mesh.cpp
  cmd_bench_stage.cpp
)
if(ARFLUID_CORE_ONLY)
  add_executable(arfluid ${_core_commands})
  target_compile_definitions(arfluid PRIVATE ARFLUID_CORE_APP=1)
else()
  add_executable(arfluid ${_core_commands}
    source_requests.cpp
    cmd_run.cpp
    cmd_stress.cpp
    cmd_bench_live.cpp
    cmd_bench_track.cpp
    cmd_track.cpp
    cmd_calibrate.cpp
    cmd_markers.cpp
    cmd_render.cpp
    cmd_bench_render.cpp
  )
  target_compile_definitions(arfluid PRIVATE ARFLUID_CORE_APP=0)
endif()
target_include_directories(arfluid PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(arfluid PRIVATE
  ARFLUID_VERSION="${PROJECT_VERSION}"
  ARFLUID_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  ARFLUID_HAVE_CUDA=$<BOOL:${ARFLUID_HAVE_CUDA}>
  ARFLUID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(arfluid PRIVATE CLI11::CLI11 arfluid_runtime arfluid_runtime_bench)
# Each stage library, where this build has it.
foreach(lib arfluid_sim arfluid_sim_backend arfluid_scene arfluid_mesh arfluid_mesh_backend arfluid_cuda arfluid_capture arfluid_tracking arfluid_tracking_bench arfluid_render arfluid_live)
  if(TARGET ${lib})
    target_link_libraries(arfluid PRIVATE ${lib})
  endif()
endforeach()
