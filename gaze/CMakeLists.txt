regard_add_library(NAME gaze
  SOURCES src/rays.cc src/vergence.cc src/por.cc
  PUBLIC_DEPS regard_core regard_scene)

regard_add_test(NAME regard_gaze_tests LABEL gaze
  SOURCES src/vergence_test.cc src/por_test.cc
  DEPS regard_gaze)
