# Integration tests across layers (unit tests sit next to the code in each layer).
regard_add_test(NAME regard_integration_tests LABEL integration
  SOURCES cli_test.cc
  DEPS regard_ingest regard_heatmap regard_scene regard_tracking nlohmann_json::nlohmann_json)
target_compile_definitions(regard_integration_tests PRIVATE
  REGARD_CLI="$<TARGET_FILE:regard>")
add_dependencies(regard_integration_tests regard)

# The study file against the commands' options (every option has a key, each key documented).
regard_add_test(NAME regard_study_options_tests LABEL integration
  SOURCES study_options_test.cc
  DEPS regard_studies yaml-cpp)
target_compile_definitions(regard_study_options_tests PRIVATE
  REGARD_CLI="$<TARGET_FILE:regard>")
add_dependencies(regard_study_options_tests regard)

# The stability suite (ctest -L stability): every method pushed past its limits must say so, never
# answer with garbage (docs/accuracy.md, "At the limits").
regard_add_test(NAME regard_stability_tests LABEL stability
  SOURCES stability_test.cc
  DEPS regard_gaze regard_heatmap regard_fixations regard_ingest regard_scene)
target_include_directories(regard_stability_tests PRIVATE ${PROJECT_SOURCE_DIR}/heatmap/src)
# Limits the layers' own unit tests push already, run again under the same label.
if(REGARD_BUILD_TESTS)
  foreach(limit
      "regard_gaze_tests|Vergence.ParallelDivergentBehindAndTooFarAreFlagged"
      "regard_gaze_tests|FitCalibration.DegenerateSetupsFreezeWhatTheyCannotIdentify"
      "regard_gaze_tests|FitCalibration.BadInputIsNamed"
      "regard_fixations_tests|NoEventSpansAPause.RecordingBlocksAndBackwardStepsSplitEvents"
      "regard_fixations_tests|Ivt.DiscardShortAndDegenerateInputs"
      "regard_heatmap_tests|AttentionTexture.TenMillionEventsOnOneTexelSumExactly")
    string(REPLACE "|" ";" parts "${limit}")
    list(GET parts 0 binary)
    list(GET parts 1 test)
    add_test(NAME Stability.${test} COMMAND ${binary} --gtest_filter=${test})
    # Passes only if the one test ran and passed (a renamed test would otherwise pass as "0 tests").
    set_tests_properties(Stability.${test} PROPERTIES LABELS stability
                         PASS_REGULAR_EXPRESSION "\\[  PASSED  \\] 1 test\\.")
  endforeach()
endif()

# docs/your-own-study.md, every shell block of it, run as a researcher would (skipped without the
# shared data).
add_test(NAME Docs.YourOwnStudyWalkthroughRuns
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/walkthrough_test.sh $<TARGET_FILE:regard>
                 ${PROJECT_SOURCE_DIR}/docs/your-own-study.md ${CMAKE_CURRENT_BINARY_DIR}/walkthrough
                 ${PROJECT_SOURCE_DIR}/../shared/data)
set_tests_properties(Docs.YourOwnStudyWalkthroughRuns PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)

# The web viewer in a real browser (Debian's Chromium, Playwright): a small simulated study run,
# then its pages checked (viewer/test/browser_test.mjs). Skipped (77) where Chromium is missing;
# not in the sanitizer build (it tests the pages, not the C++).
if(REGARD_VIEWER_JS AND NOT REGARD_SANITIZE)
  add_test(NAME Browser.TheViewerShowsTheStudy
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.sh $<TARGET_FILE:regard>
                   ${PROJECT_BINARY_DIR}/viewer ${CMAKE_CURRENT_BINARY_DIR}/browser)
  set_tests_properties(Browser.TheViewerShowsTheStudy PROPERTIES LABELS browser SKIP_RETURN_CODE 77
                       TIMEOUT 600)
endif()

# A study through Snakemake (docs/cluster.md): the same outputs as regard run, a resumed kill, a
# failed participant, a 200-participant plan and the Slurm profile's dry run. Skipped (77) where
# snakemake is missing; not in the sanitizer build (it tests the workflow, not the C++).
if(NOT REGARD_SANITIZE)
  add_test(NAME Cluster.SnakemakeGivesTheRunsOutputs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster_test.sh $<TARGET_FILE:regard>
                   ${CMAKE_CURRENT_BINARY_DIR}/cluster)
  set_tests_properties(Cluster.SnakemakeGivesTheRunsOutputs PROPERTIES LABELS cluster SKIP_RETURN_CODE 77
                       TIMEOUT 600)
endif()
