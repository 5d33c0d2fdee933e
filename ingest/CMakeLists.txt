regard_add_library(NAME ingest
  SOURCES
    src/line_reader.cc src/text.cc src/ingest.cc src/checks.cc src/quality.cc
    src/pupil_core.cc src/pupil_cloud.cc src/tobii.cc src/vr_unity.cc src/eyelink.cc src/delimited.cc
    src/synthetic.cc
  PUBLIC_DEPS regard_core
  PRIVATE_DEPS ZLIB::ZLIB simdjson::simdjson FastFloat::fast_float yaml-cpp nlohmann_json::nlohmann_json)

regard_add_test(NAME regard_ingest_tests LABEL ingest
  SOURCES
    src/line_reader_test.cc src/text_test.cc src/checks_test.cc src/quality_test.cc src/malformed_test.cc
    src/pupil_core_test.cc src/pupil_cloud_test.cc src/tobii_test.cc src/vr_unity_test.cc src/eyelink_test.cc
    src/delimited_test.cc src/synthetic_test.cc src/robustness_test.cc
  DEPS regard_ingest)
