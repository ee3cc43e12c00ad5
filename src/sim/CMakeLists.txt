# sim: SPH liquid (Clavet et al. 2005 double density relaxation, SDF solids with
# Harada 2007 wall weights). Two libraries:
#   arfluid_sim    the core: Eigen + std (+ OpenMP), no OpenCV or Vulkan, so it
#                  builds in core-only GPU builds and the CUDA backend can mirror it;
#   arfluid_scene  the scene-file loader: OpenCV's FileStorage reads the YAML where
#                  the build has OpenCV, the loader's own reader (scene_yaml.cpp) elsewhere.
find_package(OpenMP)

add_library(arfluid_sim
  bench_scene.cpp
  clavet2005.cpp
  contacts.cpp
  cpu_backend.cpp
  neighbour_grid.cpp
  parameters.cpp
  particles_csv.cpp
  scene.cpp
  scene_tree.cpp
  scene_yaml.cpp
  simulation.cpp
  solid_path.cpp
  wall_weight.cpp
)
target_include_directories(arfluid_sim PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(arfluid_sim PUBLIC arfluid_runtime Eigen3::Eigen)
if(OpenMP_CXX_FOUND)
  target_link_libraries(arfluid_sim PUBLIC OpenMP::OpenMP_CXX)
endif()
# sqrt without the errno branch (IEEE results are the same; NaN checks still work);
# no fused multiply-add: the AVX-512 list build tests distances as the four-lane one does.
target_compile_options(arfluid_sim PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno -ffp-contract=off>)


# Throughput table without the app (core-only builds); `arfluid bench sim` prints the same.
add_executable(arfluid_sim_bench bench/sim_bench_main.cpp)
target_link_libraries(arfluid_sim_bench PRIVATE arfluid_sim)

arfluid_add_test(NAME sim_neighbour_grid_test SOURCES tests/test_neighbour_grid.cpp
  LIBS arfluid_sim LABELS "sim;sanitize" TIMEOUT 120)
arfluid_add_test(NAME sim_core_test SOURCES tests/test_core.cpp
  LIBS arfluid_sim LABELS "sim;sanitize" TIMEOUT 120)
arfluid_add_test(NAME sim_physics_test SOURCES tests/test_physics.cpp
  LIBS arfluid_sim LABELS "sim" TIMEOUT 300)
arfluid_add_test(NAME sim_surface_tension_test SOURCES tests/test_surface_tension.cpp
  LIBS arfluid_sim LABELS "sim" TIMEOUT 300)
arfluid_add_test(NAME sim_step_rule_test SOURCES tests/test_step_rule.cpp
  LIBS arfluid_sim LABELS "sim" TIMEOUT 120)

# The scene loader: FileStorage where OpenCV exists (the format's reference),
# else its own YAML reader, so core-only builds read the same scene files.
if(NOT ARFLUID_CORE_ONLY AND NOT OpenCV_FOUND)
  find_package(OpenCV 4.5 QUIET COMPONENTS core)
endif()
if(OpenCV_FOUND)
  add_library(arfluid_scene scene_file.cpp scene_read_opencv.cpp)
  target_link_libraries(arfluid_scene PUBLIC arfluid_sim opencv_core)
else()
  add_library(arfluid_scene scene_file.cpp scene_read_yaml.cpp)
  target_link_libraries(arfluid_scene PUBLIC arfluid_sim)
endif()
arfluid_add_test(NAME sim_scene_file_test SOURCES tests/test_scene_file.cpp tests/test_scene_yaml.cpp
  LIBS arfluid_scene LABELS "sim;sanitize" TIMEOUT 60)
if(TARGET sim_scene_file_test)
  target_compile_definitions(sim_scene_file_test PRIVATE ARFLUID_SCENE_BY_OPENCV=$<BOOL:${OpenCV_FOUND}>)
endif()
# Wall time per simulated second and compression of a scene file (issue 18, profiling/sim.md).
add_executable(arfluid_scene_bench bench/scene_bench_main.cpp)
target_link_libraries(arfluid_scene_bench PRIVATE arfluid_scene)

# --backend cpu|cuda|auto: the CPU backend always, the CUDA one where this build has it
# (arfluid_cuda_sim is defined in cuda/, added after this folder).
add_library(arfluid_sim_backend backend_choice.cpp)
target_link_libraries(arfluid_sim_backend PUBLIC arfluid_sim)
target_compile_definitions(arfluid_sim_backend PRIVATE ARFLUID_HAVE_CUDA=$<BOOL:${ARFLUID_HAVE_CUDA}>)
if(ARFLUID_HAVE_CUDA)
  target_link_libraries(arfluid_sim_backend PRIVATE arfluid_cuda_sim)
endif()
