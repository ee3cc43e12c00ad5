# Filter and history: Eigen only, fast, also run under the sanitizers' labels.
arfluid_add_test(NAME tracking_filter_test SOURCES test_pose_filter.cpp test_pose_history.cpp
  LIBS arfluid_runtime LABELS "tracking;sanitize" TIMEOUT 60)
# Synthetic camera at 1280x720 through the whole tracker, against its truth.
arfluid_add_test(NAME tracking_synthetic_test SOURCES test_synthetic_tracking.cpp
  LIBS arfluid_tracking LABELS tracking TIMEOUT 300)
target_include_directories(tracking_synthetic_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
# Motion blur: the stirred and far tools through 1/60 s exposures, beside plain OpenCV.
arfluid_add_test(NAME tracking_blur_test SOURCES test_blur_tracking.cpp
  LIBS arfluid_tracking_bench LABELS tracking TIMEOUT 300)
target_compile_definitions(tracking_blur_test PRIVATE ARFLUID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The blur fit on smeared frames of the stir script (a few frames: seconds).
arfluid_add_test(NAME tracking_blur_fit_test SOURCES test_blur_fit.cpp
  LIBS arfluid_tracking LABELS tracking TIMEOUT 120)
