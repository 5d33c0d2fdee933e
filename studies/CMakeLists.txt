regard_add_library(NAME studies
  SOURCES src/filter.cc src/study.cc
  PUBLIC_DEPS regard_core regard_ingest regard_fixations regard_scene regard_gaze regard_heatmap
  PRIVATE_DEPS yaml-cpp)

regard_add_test(NAME regard_studies_tests LABEL studies
  SOURCES src/filter_test.cc src/study_test.cc
  DEPS regard_studies)
