regard_add_library(NAME core
  SOURCES src/status.cc src/geometry.cc src/samples.cc src/recording.cc src/hash.cc src/files.cc src/suggest.cc src/segments.cc src/events_tsv.cc src/sample_columns.cc src/module.cc
  PUBLIC_DEPS glm::glm
  PRIVATE_DEPS PkgConfig::XXHASH ${CMAKE_DL_LIBS})

regard_add_test(NAME regard_core_tests LABEL core
  SOURCES src/status_test.cc src/geometry_test.cc src/recording_test.cc src/samples_test.cc src/hash_test.cc src/files_test.cc src/suggest_test.cc src/segments_test.cc src/events_tsv_test.cc src/sample_columns_test.cc
  DEPS regard_core)
