# The web viewer: three.js and esbuild from the npm registry at the versions of package-lock.json
# (npm ci, into the build folder), bundled into one classic script next to the regard program.
# Without npm the viewer is left out and regard run says so in its reports.
set(REGARD_VIEWER_JS "")
if(REGARD_WITH_VIEWER)
  find_program(REGARD_NPM npm)
  if(NOT REGARD_NPM)
    message(WARNING "npm not found: the web viewer is left out (install npm, or -DREGARD_WITH_VIEWER=OFF)")
  else()
    set(dir ${PROJECT_BINARY_DIR}/viewer)
    set(REGARD_VIEWER_JS ${PROJECT_BINARY_DIR}/app/regard-viewer.js)
    set(REGARD_VIEWER_NODE_MODULES ${dir}/node_modules PARENT_SCOPE)
    add_custom_command(
      OUTPUT ${dir}/node_modules/.package-lock.json
      COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}
      COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json
              ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${dir}
      COMMAND ${REGARD_NPM} ci --no-audit --no-fund --loglevel=error
      WORKING_DIRECTORY ${dir}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
      COMMENT "viewer: npm ci (three.js, esbuild, playwright-core at the lock file's versions)")
    add_custom_command(
      OUTPUT ${REGARD_VIEWER_JS}
      COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/src ${dir}/src
      COMMAND ${dir}/node_modules/.bin/esbuild src/main.js --bundle --minify --format=iife --target=es2020
              --legal-comments=eof --log-level=warning --outfile=${REGARD_VIEWER_JS}
      WORKING_DIRECTORY ${dir}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.js ${dir}/node_modules/.package-lock.json
      COMMENT "viewer: bundling regard-viewer.js")
    add_custom_target(regard_viewer ALL DEPENDS ${REGARD_VIEWER_JS})
    # The browser test runs beside node_modules (ES modules resolve from the script's folder).
    configure_file(test/browser_test.mjs ${dir}/test/browser_test.mjs COPYONLY)
  endif()
endif()
set(REGARD_VIEWER_JS ${REGARD_VIEWER_JS} PARENT_SCOPE)
