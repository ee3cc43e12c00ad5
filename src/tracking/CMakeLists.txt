# tracking: ArUco detection, planar poses with flip disambiguation, a Kalman
# filter per body, the poses CSV. The filter and the pose history are
# header-only and Eigen-only (pose_filter.hpp, pose_history.hpp) so the
# simulation stage can include them without OpenCV.
add_library(arfluid_tracking
  marker_detector.cpp
  tracker.cpp
  blur_correction.cpp
  blur_fit.cpp
  poses_csv.cpp
  plain_aruco.cpp
  track_evaluation.cpp
)
target_include_directories(arfluid_tracking PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(arfluid_tracking PUBLIC arfluid_capture arfluid_runtime ${OpenCV_LIBS})

# The tracking benchmark's sequences (`arfluid bench track`), beside plain OpenCV.
add_library(arfluid_tracking_bench bench/sequence_bench.cpp)
target_link_libraries(arfluid_tracking_bench PUBLIC arfluid_tracking)

add_subdirectory(tests)
add_subdirectory(bench)
