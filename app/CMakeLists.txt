add_executable(regard main.cc progress.cc reader_options.cc inspect.cc simulate.cc events.cc scene.cc gaze.cc bake.cc render.cc synth.cc run.cc bench.cc track.cc workflow.cc)
target_link_libraries(regard PRIVATE regard_ingest regard_fixations regard_scene regard_gaze regard_heatmap regard_studies regard_tradeoffs regard_tracking CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(regard PRIVATE REGARD_VERSION="${PROJECT_VERSION}")
regard_apply_flags(regard)
