// Small file helpers every layer's writers share: whole files written atomically (a temporary file
// beside the destination, then a rename, so an interrupted run never leaves half a file where a
// finished one is expected), and names safe for file systems.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "regard/core/status.h"

namespace regard {

// Writes `bytes` to `path` through "<path>.tmp-<pid>-<n>" and a rename; on failure the temporary
// file is removed and the error names `path`.
Status WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes);

// The whole file; an error names it.
Result<std::string> ReadWholeFile(const std::filesystem::path& path);

// A name safe as a file name: every character but letters, digits, '-', '_' and '.' becomes '_'.
std::string SafeFileName(std::string name);

}  // namespace regard
