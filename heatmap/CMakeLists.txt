regard_add_library(NAME heatmap
  SOURCES src/texture.cc src/bake.cc
  PUBLIC_DEPS regard_core regard_scene)

regard_add_test(NAME regard_heatmap_tests LABEL heatmap
  SOURCES src/bake_test.cc
  DEPS regard_heatmap)
