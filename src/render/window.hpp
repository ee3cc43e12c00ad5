// A GLFW window for on-screen output. Opening fails with WindowUnavailable
// (saying why: no display, no Vulkan loader for GLFW, ...) so that callers can
// fall back to offscreen rendering with a clear message.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

struct GLFWwindow;

namespace arfluid::render {

struct WindowUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Window {
 public:
  Window(int width, int height, const std::string& title);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  std::vector<const char*> instance_extensions() const;
  VkSurfaceKHR create_surface(VkInstance instance) const;  // owned by the caller

  bool should_close() const noexcept;
  void request_close() noexcept;
  void poll_events() noexcept;
  // Characters typed since the last call (Unicode code points), in order; filled by poll_events().
  std::vector<unsigned int> take_typed();
  VkExtent2D framebuffer_extent() const noexcept;  // {0, 0} while minimised
  void set_size(int width, int height) noexcept;

 private:
  GLFWwindow* window_ = nullptr;
  std::vector<unsigned int> typed_;
};

}  // namespace arfluid::render
