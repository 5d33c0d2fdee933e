# Integration tests across layers (unit tests sit next to the code in each layer).
regard_add_test(NAME regard_integration_tests LABEL integration
  SOURCES cli_test.cc
  DEPS regard_ingest regard_heatmap nlohmann_json::nlohmann_json)
target_compile_definitions(regard_integration_tests PRIVATE
  REGARD_CLI="$<TARGET_FILE:regard>")
add_dependencies(regard_integration_tests regard)
