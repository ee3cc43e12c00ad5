// ThreadSanitizer suppressions for the live pipeline's tests (TSan builds only).
//
// As the runtime's tests (src/runtime/tests/tsan_suppressions.cpp): moodycamel's
// fence-based publication, which TSan does not model. And the libraries we do
// not build with TSan: OpenCV (its own thread pool inside detectMarkers and
// remap) and Mesa's lavapipe (its rasteriser threads) synchronise in code TSan
// cannot see, so it reports their memory as racing. `called_from_lib` drops
// what their own calls do; `race:` entries drop reports whose stack is inside
// them. Everything our code does between the stage threads is still checked.
#if defined(ARFLUID_TSAN)
extern "C" const char* __tsan_default_suppressions() {
  return "race:concurrentqueue/concurrentqueue.h\n"
         "called_from_lib:libopencv_core.so.406\n"
         "called_from_lib:libopencv_imgproc.so.406\n"
         "called_from_lib:libopencv_aruco.so.406\n"
         "called_from_lib:libopencv_calib3d.so.406\n"
         "race:libvulkan_lvp.so\n"
         "race:libopencv_core.so.406\n"
         "race:libopencv_imgproc.so.406\n"
         "race:libopencv_aruco.so.406\n"
         "race:libopencv_calib3d.so.406\n"
         // OpenCV's thread-local storage, freed by glibc as each stage thread ends.
         "mutex:__nptl_deallocate_tsd\n";
}
#endif
