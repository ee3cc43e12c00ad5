// See window.hpp. GLFW is initialised by the first window and terminated by
// the last, so a process can open and close windows repeatedly.
#define GLFW_INCLUDE_VULKAN
#include "render/window.hpp"

#include <GLFW/glfw3.h>

#include "render/vk_util.hpp"

namespace arfluid::render {
namespace {

int g_windows = 0;
std::string g_last_error;

void on_glfw_error(int, const char* text) { g_last_error = text ? text : "unknown GLFW error"; }

}  // namespace

Window::Window(int width, int height, const std::string& title) {
  glfwSetErrorCallback(&on_glfw_error);
  if (g_windows == 0) {
    g_last_error.clear();
    if (!glfwInit()) throw WindowUnavailable("no display for a window (" + g_last_error + ")");
  }
  ++g_windows;
  try {
    if (!glfwVulkanSupported()) throw WindowUnavailable("GLFW found no Vulkan loader for window surfaces");
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!window_) throw WindowUnavailable("could not create a window (" + g_last_error + ")");
    glfwSetWindowUserPointer(window_, this);
    glfwSetCharCallback(window_, [](GLFWwindow* w, unsigned int codepoint) {
      static_cast<Window*>(glfwGetWindowUserPointer(w))->typed_.push_back(codepoint);
    });
  } catch (...) {
    if (--g_windows == 0) glfwTerminate();
    throw;
  }
}

Window::~Window() {
  glfwDestroyWindow(window_);
  if (--g_windows == 0) glfwTerminate();
}

std::vector<const char*> Window::instance_extensions() const {
  std::uint32_t n = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&n);
  return std::vector<const char*>(names, names + n);
}

VkSurfaceKHR Window::create_surface(VkInstance instance) const {
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  vk_check(glfwCreateWindowSurface(instance, window_, nullptr, &surface), "glfwCreateWindowSurface");
  return surface;
}

bool Window::should_close() const noexcept { return glfwWindowShouldClose(window_); }
void Window::request_close() noexcept { glfwSetWindowShouldClose(window_, GLFW_TRUE); }
void Window::poll_events() noexcept { glfwPollEvents(); }

std::vector<unsigned int> Window::take_typed() {
  std::vector<unsigned int> out;
  out.swap(typed_);
  return out;
}

void Window::set_size(int width, int height) noexcept { glfwSetWindowSize(window_, width, height); }

VkExtent2D Window::framebuffer_extent() const noexcept {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return {static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)};
}

}  // namespace arfluid::render
