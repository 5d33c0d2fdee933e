// The regard command's subcommands: each registers its options and a handler that only parses
// options and calls library functions.
#pragma once

#include <CLI/CLI.hpp>

namespace regard::app {

// Set by a handler: the process exit status (0 ok, 1 bad input or failed work).
extern int g_exit_code;

void AddInspect(CLI::App& app);
void AddSimulate(CLI::App& app);
void AddFormats(CLI::App& app);
void AddEvents(CLI::App& app);
void AddAgreement(CLI::App& app);
void AddScene(CLI::App& app);
void AddGaze(CLI::App& app);
void AddCalibrate(CLI::App& app);
void AddBake(CLI::App& app);

}  // namespace regard::app
