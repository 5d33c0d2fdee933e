# The Python module: `import regard` (python/regard/, a package around the compiled _regard).
# Built into ${PROJECT_BINARY_DIR}/python/regard, so that PYTHONPATH=build/python imports it from the
# build tree; `cmake --install` puts the package into the interpreter's site-packages (or
# REGARD_PYTHON_INSTALL_DIR).
set(_pkg ${PROJECT_BINARY_DIR}/python/regard)
pybind11_add_module(regard_python MODULE src/module.cc src/convert.cc src/recording.cc src/events.cc
                    src/scene.cc src/study.cc)
set_target_properties(regard_python PROPERTIES OUTPUT_NAME _regard LIBRARY_OUTPUT_DIRECTORY ${_pkg})
target_link_libraries(regard_python PRIVATE regard_ingest regard_fixations regard_scene regard_gaze
                      regard_heatmap regard_studies)
target_compile_definitions(regard_python PRIVATE REGARD_VERSION="${PROJECT_VERSION}")
regard_apply_flags(regard_python)

# The package's Python files and stubs, copied beside the module when they change.
set(_py_files __init__.py _frames.py _pymovements.py _regard.pyi py.typed)
set(_copied)
foreach(f IN LISTS _py_files)
  add_custom_command(OUTPUT ${_pkg}/${f} COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/regard/${f} ${_pkg}/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regard/${f} VERBATIM)
  list(APPEND _copied ${_pkg}/${f})
endforeach()
add_custom_target(regard_python_files ALL DEPENDS ${_copied})
add_dependencies(regard_python regard_python_files)

# Under the install prefix, where Debian's python3 looks (/usr/local/lib/python3.11/dist-packages
# for the default prefix); REGARD_PYTHON_INSTALL_DIR names another folder.
if(NOT DEFINED REGARD_PYTHON_INSTALL_DIR)
  set(REGARD_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
endif()
install(TARGETS regard_python LIBRARY DESTINATION ${REGARD_PYTHON_INSTALL_DIR}/regard)
install(TARGETS regard_image_io regard_video_io LIBRARY DESTINATION ${REGARD_PYTHON_INSTALL_DIR}/regard)
install(FILES ${_copied} DESTINATION ${REGARD_PYTHON_INSTALL_DIR}/regard)

# pytest, one ctest per file (label python), against the command line built beside it.
if(REGARD_BUILD_TESTS)
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t IN LISTS _tests)
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python.${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
    set_tests_properties(python.${name} PROPERTIES LABELS python ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;REGARD_CLI=$<TARGET_FILE:regard>;REGARD_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1;REGARD_BUILD_DIR=${PROJECT_BINARY_DIR};REGARD_CMAKE=${CMAKE_COMMAND}")
  endforeach()
endif()
