# cuda: the CUDA backend (built when nvcc is found; every test runs without it).
# Kernels sit beside the CPU code they reproduce; this folder holds the CUDA
# side: checked calls, device discovery, and (later) the sim and mesh kernels.
add_library(arfluid_cuda device_info.cu)
target_include_directories(arfluid_cuda PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(arfluid_cuda PUBLIC CUDA::cudart_static)
set_target_properties(arfluid_cuda PROPERTIES CUDA_SEPARABLE_COMPILATION OFF POSITION_INDEPENDENT_CODE ON)

arfluid_add_test(NAME cuda_device_test SOURCES tests/device_info_test.cu LIBS arfluid_cuda LABELS gpu)

# The CUDA backend of the SPH solver: each kernel file mirrors the CPU file of
# the same name in src/sim (clavet2005, contacts, neighbour_grid, wall_weight, solid).
add_library(arfluid_cuda_sim
  sim/clavet2005.cu
  sim/contacts.cu
  sim/cuda_backend.cpp
  sim/neighbour_grid.cu
)
target_link_libraries(arfluid_cuda_sim PUBLIC arfluid_cuda arfluid_sim)
set_target_properties(arfluid_cuda_sim PROPERTIES CUDA_SEPARABLE_COMPILATION OFF POSITION_INDEPENDENT_CODE ON)

arfluid_add_test(NAME cuda_sim_test SOURCES sim/tests/test_cuda_backend.cpp LIBS arfluid_cuda_sim arfluid_sim_backend LABELS gpu TIMEOUT 600)

add_executable(arfluid_cuda_sim_bench sim/bench/cuda_sim_bench_main.cpp)
target_link_libraries(arfluid_cuda_sim_bench PRIVATE arfluid_cuda_sim)

# The device helpers against their CPU twins, on the host: runs without a GPU (CI).
arfluid_add_test(NAME cuda_sim_twins_test SOURCES sim/tests/test_device_twins.cpp sim/tests/device_twins.cu
  LIBS arfluid_cuda_sim LABELS "sim" TIMEOUT 60)

# The mesh stage on the GPU: each kernel file mirrors the CPU file of the same
# name in src/mesh (colour_field, marching_cubes, surface_mesher).
add_library(arfluid_cuda_mesh
  mesh/colour_field.cu
  mesh/lattice_layout.cpp
  mesh/marching_cubes.cu
  mesh/surface_mesher.cpp
  mesh/cuda_surface_backend.cpp
)
target_link_libraries(arfluid_cuda_mesh PUBLIC arfluid_cuda arfluid_mesh arfluid_cuda_sim)
set_target_properties(arfluid_cuda_mesh PROPERTIES CUDA_SEPARABLE_COMPILATION OFF POSITION_INDEPENDENT_CODE ON)

arfluid_add_test(NAME cuda_mesh_test SOURCES mesh/tests/test_cuda_mesh.cpp LIBS arfluid_cuda_mesh arfluid_cuda_sim arfluid_mesh_backend
  LABELS gpu TIMEOUT 300)

# The layouts and the row gather against the CPU mesher, on the host: runs without a GPU (CI).
arfluid_add_test(NAME cuda_mesh_twins_test SOURCES mesh/tests/test_mesh_twins.cpp mesh/tests/colour_twin.cu
  LIBS arfluid_cuda_mesh LABELS "mesh" TIMEOUT 60)

add_executable(arfluid_cuda_mesh_bench mesh/bench/cuda_mesh_bench_main.cpp)
target_link_libraries(arfluid_cuda_mesh_bench PRIVATE arfluid_cuda_mesh arfluid_cuda_sim)

# Without a device the GPU tests skip with "NO GPU: <CUDA's reason>"; ctest
# then reports them as skipped, not passed.
if(TARGET cuda_sim_test)
  set_tests_properties(cuda_sim_test cuda_mesh_test PROPERTIES SKIP_REGULAR_EXPRESSION "NO GPU: ")
endif()
