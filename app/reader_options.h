// The reader options shared by every subcommand that reads a recording.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "regard/ingest/ingest.h"

namespace regard::app {

struct ReaderArgs {
  std::string file;
  std::string mapping;
  std::vector<double> screen;
  ingest::IngestOptions options;

  // The IngestOptions with the mapping and screen filled in.
  ingest::IngestOptions Build() const;
};

// A progress callback for reading `file` (IngestOptions::progress): a line on stderr once reading
// takes longer than two seconds.
std::function<void(std::int64_t, std::int64_t)> ReadingProgress(const std::string& file);

// Adds FILE and the reader options (--format, --mapping, --screen, policies) to `cmd`.
void AddReaderOptions(CLI::App* cmd, ReaderArgs* args);

}  // namespace regard::app
