regard_add_library(NAME scene
  SOURCES src/load.cc src/preflight.cc src/image.cc src/schema.cc src/state.cc src/raycast.cc src/targets.cc src/poses.cc src/shapes.cc src/write.cc src/synth.cc src/registration.cc
  PUBLIC_DEPS regard_core
  PRIVATE_DEPS TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json embree PkgConfig::STB Ceres::ceres)

regard_add_test(NAME regard_scene_tests LABEL scene
  SOURCES src/load_test.cc src/hostile_test.cc src/state_test.cc src/raycast_test.cc src/targets_test.cc src/poses_test.cc src/write_test.cc src/synth_test.cc src/registration_test.cc
  DEPS regard_scene)
