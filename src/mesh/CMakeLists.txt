# mesh: the liquid's surface — colour field on a sparse narrow-band grid,
# marching cubes (Lorensen & Cline 1987), optional Taubin smoothing and speck
# removal, binary PLY. The core library is Eigen + std (+ OpenMP), no OpenCV or
# Vulkan, so it builds in core-only GPU builds and the CUDA version can mirror it.
find_package(OpenMP)

add_library(arfluid_mesh
  bench_scenes.cpp
  brick_field.cpp
  colour_field.cpp
  lattice_shapes.cpp
  marching_cubes.cpp
  marching_cubes_tables.cpp
  mesh_components.cpp
  mesh_measures.cpp
  mesh_memory.cpp
  particles_csv.cpp
  ply.cpp
  spacing_estimate.cpp
  surface_mesher.cpp
  taubin_smoothing.cpp
)
target_include_directories(arfluid_mesh PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(arfluid_mesh PUBLIC arfluid_runtime arfluid_sim Eigen3::Eigen)
if(OpenMP_CXX_FOUND)
  target_link_libraries(arfluid_mesh PUBLIC OpenMP::OpenMP_CXX)
endif()

# --backend cpu|cuda|auto for the commands that mesh (surface_backend.hpp): the CPU
# mesher always, the CUDA one where this build has it (arfluid_cuda_mesh, in cuda/).
add_library(arfluid_mesh_backend surface_backend_choice.cpp)
target_link_libraries(arfluid_mesh_backend PUBLIC arfluid_mesh)
target_compile_definitions(arfluid_mesh_backend PRIVATE ARFLUID_HAVE_CUDA=$<BOOL:${ARFLUID_HAVE_CUDA}>)
if(ARFLUID_HAVE_CUDA)
  target_link_libraries(arfluid_mesh_backend PRIVATE arfluid_cuda_mesh)
endif()

arfluid_add_test(NAME mesh_marching_cubes_test SOURCES tests/test_marching_cubes.cpp
  LIBS arfluid_mesh LABELS "mesh;sanitize" TIMEOUT 120)
arfluid_add_test(NAME mesh_surface_test SOURCES tests/test_surface_mesher.cpp
  LIBS arfluid_mesh LABELS "mesh;sanitize" TIMEOUT 180)
arfluid_add_test(NAME mesh_surface_backend_test SOURCES tests/test_surface_backend.cpp
  LIBS arfluid_mesh_backend LABELS "mesh;sanitize" TIMEOUT 60)
if(TARGET mesh_surface_backend_test)
  target_compile_definitions(mesh_surface_backend_test PRIVATE ARFLUID_HAVE_CUDA=$<BOOL:${ARFLUID_HAVE_CUDA}>)
endif()
arfluid_add_test(NAME mesh_memory_test SOURCES tests/test_mesh_memory.cpp
  LIBS arfluid_mesh LABELS "mesh;sanitize" TIMEOUT 30)
arfluid_add_test(NAME mesh_io_test SOURCES tests/test_io.cpp
  LIBS arfluid_mesh LABELS "mesh;sanitize" TIMEOUT 60)

arfluid_add_benchmark(NAME mesh_bench SOURCES bench/mesh_bench.cpp LIBS arfluid_mesh)
