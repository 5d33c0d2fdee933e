# The speed-against-accuracy trade-offs (regard bench): a library the regard command calls, with
# its tests (label tradeoffs: a quick run of each).
regard_add_library(NAME tradeoffs
  SOURCES src/tradeoffs.cc src/write.cc
  PUBLIC_DEPS regard_core
  PRIVATE_DEPS regard_scene regard_heatmap regard_ingest regard_fixations regard_gaze regard_studies nlohmann_json::nlohmann_json)
set_property(SOURCE src/tradeoffs.cc APPEND PROPERTY COMPILE_DEFINITIONS REGARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

regard_add_test(NAME regard_tradeoffs_tests LABEL tradeoffs
  SOURCES src/tradeoffs_test.cc
  DEPS regard_tradeoffs nlohmann_json::nlohmann_json)
