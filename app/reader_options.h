// The reader options shared by every subcommand that reads a recording.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "progress.h"
#include "regard/ingest/ingest.h"

namespace regard::app {

struct ReaderArgs {
  std::string file;
  std::string mapping;
  std::vector<double> screen;
  ingest::IngestOptions options;

  // The IngestOptions with the mapping and screen filled in.
  ingest::IngestOptions Build() const;
  // Reads `path` (`file`, or one of several) with these options, as a step of `progress` (may be
  // null) counted in bytes.
  Result<Recording> Read(const std::string& path, ProgressLine* progress) const;
};

// Adds FILE and the reader options (--format, --mapping, --screen, policies) to `cmd`.
void AddReaderOptions(CLI::App* cmd, ReaderArgs* args);

}  // namespace regard::app
