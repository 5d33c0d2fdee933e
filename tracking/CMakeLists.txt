# The head pose from the scene camera: its video and frame times, camera intrinsics, fiducial markers
# (OpenCV aruco: ArUco and AprilTag families), the marker map of a scene, and the camera's pose per
# frame (solvePnP). Videos are read and written by a module loaded on first use (src/video_io.h).
add_library(regard_video_io MODULE src/video_io_ffmpeg.cc)
target_link_libraries(regard_video_io PRIVATE regard_opencv_videoio)
target_include_directories(regard_video_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/core/include)
set_target_properties(regard_video_io PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/app)
regard_apply_flags(regard_video_io)
regard_add_library(NAME tracking
  SOURCES src/calibrate.cc src/camera.cc src/camera_file.cc src/marker_map.cc src/marker_file.cc src/map_builder.cc src/markers.cc src/npy.cc src/overlay.cc src/pose.cc
    src/scene_video.cc src/smoother.cc src/synth.cc src/track.cc src/video_io.cc src/video_reader.cc
  PUBLIC_DEPS regard_core regard_scene
  PRIVATE_DEPS regard_ingest regard_opencv_tracking Ceres::ceres yaml-cpp nlohmann_json::nlohmann_json)
# The module's absolute path only where it is loaded (as heatmap/'s image module).
set_property(SOURCE src/video_io.cc APPEND PROPERTY COMPILE_DEFINITIONS REGARD_VIDEO_IO_PATH="$<TARGET_FILE:regard_video_io>")
add_dependencies(regard_tracking regard_video_io)

regard_add_test(NAME regard_tracking_tests LABEL tracking
  SOURCES src/calibrate_test.cc src/camera_file_test.cc src/marker_map_test.cc src/pose_test.cc src/scene_video_test.cc src/track_test.cc
  DEPS regard_tracking regard_scene regard_opencv_tracking regard_opencv_videoio nlohmann_json::nlohmann_json)
