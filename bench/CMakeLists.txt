# Benchmarks (Google Benchmark): `./dev bench`; figures go to docs/performance.md.
add_executable(ingest_bench ingest_bench.cc)
target_link_libraries(ingest_bench PRIVATE regard_ingest benchmark::benchmark ZLIB::ZLIB)
target_compile_definitions(ingest_bench PRIVATE REGARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
regard_apply_flags(ingest_bench)

add_executable(fixations_bench fixations_bench.cc)
target_link_libraries(fixations_bench PRIVATE regard_fixations regard_ingest benchmark::benchmark)
regard_apply_flags(fixations_bench)

add_executable(scene_bench scene_bench.cc)
target_link_libraries(scene_bench PRIVATE regard_scene regard_gaze benchmark::benchmark)
target_compile_definitions(scene_bench PRIVATE REGARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
regard_apply_flags(scene_bench)

add_executable(heatmap_bench heatmap_bench.cc)
target_link_libraries(heatmap_bench PRIVATE regard_heatmap regard_scene benchmark::benchmark)
regard_apply_flags(heatmap_bench)

add_executable(tracking_bench tracking_bench.cc)
target_link_libraries(tracking_bench PRIVATE regard_tracking regard_opencv_tracking regard_opencv_videoio benchmark::benchmark)
regard_apply_flags(tracking_bench)

# Many detector settings against per-sample labels, each file read once (bench/andersson2017/evaluate.py).
add_executable(agreement_grid agreement_grid.cc)
target_link_libraries(agreement_grid PRIVATE regard_fixations regard_ingest nlohmann_json::nlohmann_json)
regard_apply_flags(agreement_grid)

# A learned per-sample classifier (OpenCV's random forest) against the adaptive detector, leave one
# participant out (docs/accuracy.md, "What was tried and dropped").
find_library(REGARD_OPENCV_ML opencv_ml)  # libopencv-ml-dev
if(REGARD_OPENCV_ML)
  add_executable(classifier_cv classifier_cv.cc)
  target_link_libraries(classifier_cv PRIVATE regard_fixations regard_ingest regard_opencv ${REGARD_OPENCV_ML})
  regard_apply_flags(classifier_cv)
endif()
