# Integration tests across layers (unit tests sit next to the code in each layer).
regard_add_test(NAME regard_integration_tests LABEL integration
  SOURCES cli_test.cc
  DEPS regard_ingest regard_heatmap nlohmann_json::nlohmann_json)
target_compile_definitions(regard_integration_tests PRIVATE
  REGARD_CLI="$<TARGET_FILE:regard>")
add_dependencies(regard_integration_tests regard)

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
