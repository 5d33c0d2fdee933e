# libFuzzer targets, one per untrusted input (REGARD_FUZZ=ON, built with clang: ./dev fuzz).
foreach(pair "recording_fuzz|regard_ingest" "gltf_fuzz|regard_scene" "study_fuzz|regard_studies"
        "events_tsv_fuzz|regard_core" "marker_map_fuzz|regard_tracking"
        "scene_camera_fuzz|regard_tracking")
  string(REPLACE "|" ";" parts "${pair}")
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${lib})
  target_compile_definitions(${name} PRIVATE REGARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  regard_apply_flags(${name})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND fuzz_targets ${name})
endforeach()
target_link_libraries(recording_fuzz PRIVATE regard_fixations)  # what it reads is also detected on
add_custom_target(fuzz_all DEPENDS ${fuzz_targets})
