regard_add_library(NAME studies
  SOURCES src/cache.cc src/filter.cc src/study.cc src/trials.cc src/stats.cc src/simulate.cc src/run.cc src/summary.cc src/summary_tables.cc src/summary_pages.cc src/participant_report.cc src/renders.cc src/report.cc src/viewer.cc src/workflow.cc
  PUBLIC_DEPS regard_core regard_ingest regard_fixations regard_scene regard_gaze regard_heatmap regard_tracking
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)

regard_add_test(NAME regard_studies_tests LABEL studies
  SOURCES src/filter_test.cc src/study_test.cc src/stats_test.cc src/run_test.cc src/workflow_test.cc src/renders_test.cc
  DEPS regard_studies nlohmann_json::nlohmann_json)
target_compile_definitions(regard_studies PRIVATE REGARD_VERSION="${PROJECT_VERSION}")
if(REGARD_VIEWER_JS)
  target_compile_definitions(regard_studies PRIVATE REGARD_VIEWER_JS_PATH="${REGARD_VIEWER_JS}")
  add_dependencies(regard_studies regard_viewer)
endif()
