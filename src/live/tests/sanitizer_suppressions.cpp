// Sanitizer settings for the live pipeline's tests (sanitizer builds only).
//
// ThreadSanitizer.
// As the runtime's tests (src/runtime/tests/tsan_suppressions.cpp): moodycamel's
// fence-based publication, which TSan does not model. And the libraries we do
// not build with TSan: OpenCV (its own thread pool inside detectMarkers and
// remap) and Mesa's lavapipe (its rasteriser threads) synchronise in code TSan
// cannot see, so it reports their memory as racing. `called_from_lib` drops
// what their own calls do; `race:` entries drop reports whose stack is inside
// them. PNG writes (the headless output's writer thread) go through OpenCV's
// imgcodecs into GDAL, whose own mutexes TSan sees taken in both orders
// within that one thread (`deadlock:` on GDAL's mutex calls). Everything our
// code does between the stage threads is still checked.
#if defined(ARFLUID_TSAN)
extern "C" const char* __tsan_default_suppressions() {
  return "race:concurrentqueue/concurrentqueue.h\n"
         "race:moodycamel::ConcurrentQueue\n"
         "called_from_lib:libopencv_core.so.406\n"
         "called_from_lib:libopencv_imgproc.so.406\n"
         "called_from_lib:libopencv_aruco.so.406\n"
         "called_from_lib:libopencv_calib3d.so.406\n"
         "race:libvulkan_lvp.so\n"
         "race:libopencv_core.so.406\n"
         "race:libopencv_imgproc.so.406\n"
         "race:libopencv_aruco.so.406\n"
         "race:libopencv_calib3d.so.406\n"
         "called_from_lib:libopencv_imgcodecs.so.406\n"
         "race:libopencv_imgcodecs.so.406\n"
         "deadlock:CPLAcquireMutex\n"
         "deadlock:CPLCreateOrAcquireMutexEx\n"
         // OpenCV's thread-local storage, freed by glibc as each stage thread ends.
         "mutex:__nptl_deallocate_tsd\n";
}
#endif

// AddressSanitizer's leak check. Mesa's lavapipe keeps a few small blocks per
// Vulkan instance (224 bytes over the stress run's two cycles) in the ICD's
// own state, and the Vulkan loader unloads the ICD at vkDestroyInstance: the
// blocks are then reachable from nowhere and LeakSanitizer reports them from
// "<unknown module>", which no suppression can match. So the test process
// loads the ICD first, never to be unloaded (RTLD_NODELETE); the loader's
// dlopen gets that same copy, and the blocks stay reachable from its globals.
// Every leak of ours, OpenCV's or the C++ library's is still reported. Without
// lavapipe installed the dlopen fails and nothing changes.
#if defined(ARFLUID_ASAN)
#include <dlfcn.h>

namespace {
const bool lavapipe_kept_loaded = dlopen("libvulkan_lvp.so", RTLD_LAZY | RTLD_NODELETE) != nullptr;
}  // namespace
#endif
