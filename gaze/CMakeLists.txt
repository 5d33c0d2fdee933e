regard_add_library(NAME gaze
  SOURCES src/rays.cc src/vergence.cc src/por.cc src/calibration.cc
  PUBLIC_DEPS regard_core regard_scene
  PRIVATE_DEPS Ceres::ceres nlohmann_json::nlohmann_json)

regard_add_test(NAME regard_gaze_tests LABEL gaze
  SOURCES src/vergence_test.cc src/por_test.cc src/calibration_test.cc src/vendor_test.cc
  DEPS regard_gaze regard_ingest regard_fixations)
