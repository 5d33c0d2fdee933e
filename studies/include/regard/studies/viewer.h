// The web viewer of a study's results: static pages that show the heat-mapped scenes (each
// subgroup's mean, each comparison's difference, each participant) in a WebGL viewer (three.js,
// bundled at build time into one script, regard-viewer.js) — orbit and zoom, the heat map on and
// off, the colour scale with its units, a switch between the views, an object's figures on a
// click. Everything is in the results folder, so the pages work offline from the file system
// (file://) or any static web server: the GLBs travel as scripts (viewer/data/<n>.js) since
// browsers do not let a page opened from a file fetch another file.
//
// What is shown comes from the "viewer" section of run.json (written by regard run's summary):
//   {"colormap": [css colours], "diverging": [css colours],
//    "views": [{"key", "kind" (subgroup, difference, participant), "label", "glb" (relative to the
//               results), "page" (relative), "top" (the attention at full colour), "units",
//               "units_short", "signed", "stats": {object: [[label, value, digits, unit], ...]},
//               "stats_from": [keys whose stats a click shows; default the view's own]}]}
#pragma once

#include <filesystem>
#include <string>

#include "regard/core/status.h"

namespace regard::studies {

// The bundled viewer script: $REGARD_VIEWER_JS, regard-viewer.js next to the running program, or
// where the build put it. Errors say where it looked (the build leaves it out without npm).
Result<std::string> FindViewerScript();

// Writes <results>/viewer/ (the script, views.js, data/<n>.js per view), <results>/viewer.html and
// each view's own page (its "page": the same viewer, opening on that view). Errors: no run.json or
// no viewer section in it (naming the file), a view's GLB missing, the script not found.
Status WriteViewer(const std::filesystem::path& results);

}  // namespace regard::studies
