# render: the Vulkan AR renderer (camera image + liquid + solids + tank +
# overlay), to a GLFW window or offscreen to images/video. Shaders: ../../shaders.
add_library(arfluid_render
  vk_util.cpp
  context.cpp
  cpu_device_heap.cpp
  gpu_memory.cpp
  pipelines.cpp
  projection.cpp
  shapes.cpp
  font.cpp
  window.cpp
  swapchain.cpp
  renderer.cpp
  frame_writer.cpp
  bench_frame.cpp
)
target_include_directories(arfluid_render PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(arfluid_render PUBLIC arfluid_runtime arfluid_capture Vulkan::Vulkan ${OpenCV_LIBS}
                                     PRIVATE glfw)
# `VkFooInfo info{VK_STRUCTURE_TYPE_FOO}` (the rest zeroed) is the Vulkan idiom, not an oversight.
target_compile_options(arfluid_render PRIVATE -Wno-missing-field-initializers)
target_compile_definitions(arfluid_render PRIVATE ARFLUID_SHADER_BINARY_DIR="${ARFLUID_SHADER_BINARY_DIR}")
add_dependencies(arfluid_render arfluid_shaders)

add_subdirectory(tests)
add_subdirectory(bench)
