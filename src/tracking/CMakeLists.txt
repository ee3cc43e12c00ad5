# tracking: ArUco detection, planar poses with flip disambiguation, a Kalman
# filter per body, the poses CSV. The filter and the pose history are
# header-only and Eigen-only (pose_filter.hpp, pose_history.hpp) so the
# simulation stage can include them without OpenCV.
add_library(arfluid_tracking
  marker_detector.cpp
  tracker.cpp
  poses_csv.cpp
)
target_include_directories(arfluid_tracking PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(arfluid_tracking PUBLIC arfluid_capture arfluid_runtime ${OpenCV_LIBS})

add_subdirectory(tests)
add_subdirectory(bench)
