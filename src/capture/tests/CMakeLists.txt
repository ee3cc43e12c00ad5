arfluid_add_test(NAME capture_test SOURCES test_calibration.cpp test_markers.cpp test_sources.cpp test_hard_camera.cpp
  LIBS arfluid_capture LABELS capture TIMEOUT 120)
arfluid_add_test(NAME capture_charuco_test SOURCES test_charuco_calibration.cpp
  LIBS arfluid_capture LABELS capture TIMEOUT 180)
