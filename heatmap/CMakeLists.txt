# The image exports' OpenImageIO code is a module loaded on first use (src/image_io.h), so that
# OpenImageIO's shared libraries do not load with every start of the regard command.
add_library(regard_image_io MODULE src/image_io_oiio.cc)
target_link_libraries(regard_image_io PRIVATE OpenImageIO::OpenImageIO)
set_target_properties(regard_image_io PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/app)
regard_apply_flags(regard_image_io)

regard_add_library(NAME heatmap
  SOURCES src/texture.cc src/bake.cc src/texel_surface.cc src/cpu_baker.cc src/block_sight.cc src/block_kernel.cc src/export.cc src/seams.cc src/render.cc
  PUBLIC_DEPS regard_core regard_scene
  PRIVATE_DEPS ${CMAKE_DL_LIBS} regard_opencv)
if(REGARD_FUZZ)
  # clang checks the vector ABI of block_kernel.cc's AVX-512 helpers file-wide (GCC per function):
  # the fuzz build, which never bakes, compiles the file for AVX-512 so that clang accepts it.
  set_source_files_properties(src/block_kernel.cc PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512vl;-mavx512dq;-mavx2;-mfma")
endif()
# The module's absolute path only where it is loaded (export.cc): in every file's compile line it
# would make each checkout's compiles differ, and ccache could not share them between clones.
set_property(SOURCE src/export.cc APPEND PROPERTY COMPILE_DEFINITIONS REGARD_IMAGE_IO_PATH="$<TARGET_FILE:regard_image_io>")
add_dependencies(regard_heatmap regard_image_io)

regard_add_test(NAME regard_heatmap_tests LABEL heatmap
  SOURCES src/bake_test.cc src/block_sight_test.cc src/block_kernel_test.cc src/depth_map_test.cc src/export_test.cc src/seams_test.cc src/render_test.cc
  DEPS regard_heatmap OpenImageIO::OpenImageIO)

# The OpenGL side (headless EGL): built unless REGARD_WITH_GL is off.
if(REGARD_WITH_GL)
  target_sources(regard_heatmap PRIVATE src/gl/context.cc src/gl/baker.cc src/gl/renderer.cc)
  target_link_libraries(regard_heatmap PRIVATE regard_glad)
  target_compile_definitions(regard_heatmap PUBLIC REGARD_WITH_GL=1)
  target_sources(regard_heatmap_tests PRIVATE src/gl/context_test.cc src/gl/baker_test.cc src/gl/renderer_test.cc)
  target_link_libraries(regard_heatmap_tests PRIVATE regard_glad)
endif()
