// regard's own plug-in modules: shared libraries that hold the code of a heavy third-party library
// (OpenImageIO, OpenCV's videoio with FFmpeg), loaded on first use so that those libraries' hundreds
// of dependencies load only in a process that needs them, not with every start of `regard` (each
// of those costs ~0.2 s: a workflow starts the program once per participant and stage).
#pragma once

#include <string>

#include "regard/core/status.h"

namespace regard {

struct ModuleSpec {
  std::string file;        // the module's file name: "libregard_image_io.so"
  std::string env;         // the environment variable that may name its path: "REGARD_IMAGE_IO"
  std::string build_path;  // where the build put it (the last place looked)
  std::string entry;       // its one extern "C" function, taking nothing
  std::string what;        // what it is for, in errors: "image exports"
};

// The module's entry point, looked for where `env` says, next to the running program, then at
// build_path; loaded once per process (per file name; thread-safe), and kept loaded. The same
// error every time where it cannot be found or loaded, naming the places looked in.
Result<void*> LoadModuleEntry(const ModuleSpec& spec);

}  // namespace regard
