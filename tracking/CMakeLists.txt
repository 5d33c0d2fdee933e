# The head pose from the scene camera: its video and frame times, camera intrinsics, fiducial markers
# (OpenCV aruco: ArUco and AprilTag families), the marker map of a scene, and the camera's pose per
# frame (solvePnP).
regard_add_library(NAME tracking
  SOURCES src/calibrate.cc src/camera.cc src/camera_file.cc src/marker_map.cc src/marker_file.cc src/map_builder.cc src/markers.cc src/npy.cc src/overlay.cc src/pose.cc
    src/scene_video.cc src/smoother.cc src/synth.cc src/track.cc src/video_reader.cc
  PUBLIC_DEPS regard_core regard_scene
  PRIVATE_DEPS regard_ingest regard_opencv_tracking Ceres::ceres yaml-cpp nlohmann_json::nlohmann_json)

regard_add_test(NAME regard_tracking_tests LABEL tracking
  SOURCES src/calibrate_test.cc src/camera_file_test.cc src/marker_map_test.cc src/pose_test.cc src/scene_video_test.cc src/track_test.cc
  DEPS regard_tracking regard_scene regard_opencv_tracking nlohmann_json::nlohmann_json)
