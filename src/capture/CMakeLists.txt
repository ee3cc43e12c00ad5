# capture: frame sources (camera, video, image sequence, synthetic camera) and
# the camera model they are seen through.
add_library(arfluid_capture
  calibration.cpp
)
target_include_directories(arfluid_capture PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(arfluid_capture PUBLIC arfluid_runtime ${OpenCV_LIBS})
