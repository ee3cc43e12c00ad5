# capture: frame sources (camera, video, image sequence, synthetic camera), the
# camera model they are seen through, the markers file, ChArUco calibration
# and printable marker sheets.
add_library(arfluid_capture
  calibration.cpp
  markers.cpp
  camera_source.cpp
  image_sequence_source.cpp
  open_source.cpp
  plane_renderer.cpp
  synthetic_camera.cpp
  synthetic_script.cpp
  hand_occluder.cpp
  synthetic_charuco.cpp
  charuco_board.cpp
  charuco_calibration.cpp
  marker_sheet.cpp
)
target_include_directories(arfluid_capture PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(arfluid_capture PUBLIC arfluid_runtime ${OpenCV_LIBS})

add_subdirectory(tests)
