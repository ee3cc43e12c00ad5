# cuda: the CUDA backend (built when nvcc is found; every test runs without it).
# Kernels sit beside the CPU code they reproduce; this folder holds the CUDA
# side: checked calls, device discovery, and (later) the sim and mesh kernels.
add_library(arfluid_cuda device_info.cu)
target_include_directories(arfluid_cuda PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(arfluid_cuda PUBLIC CUDA::cudart_static)
set_target_properties(arfluid_cuda PROPERTIES CUDA_SEPARABLE_COMPILATION OFF POSITION_INDEPENDENT_CODE ON)

arfluid_add_test(NAME cuda_device_test SOURCES tests/device_info_test.cu LIBS arfluid_cuda LABELS gpu)
