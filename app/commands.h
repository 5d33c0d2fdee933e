// The regard command's subcommands: each registers its options and a handler that only parses
// options and calls library functions.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "regard/core/status.h"
#include "regard/heatmap/export.h"
#include "regard/scene/poses.h"
#include "regard/scene/targets.h"

namespace regard::app {

// Set by a handler: the process exit status (0 ok, 1 bad input or failed work).
extern int g_exit_code;

// Prints "regard CMD: <status>" to stderr and returns 1, the exit status of failed work.
int Fail(const char* cmd, const Status& status);
// A name safe as a file name: every character but letters, digits, '-', '_' and '.' becomes '_'.
std::string FileName(std::string name);

// The scene and its targets, as regard bake and regard render select them. `what` ends the error
// where no target has UVs ("to bake into").
struct SceneTargets {
  scene::Scene scene;
  scene::TargetSet targets;
};
Result<SceneTargets> LoadSceneTargets(const std::string& path, const scene::LoadOptions& load,
                                      const std::vector<std::string>& patterns, bool share_instances,
                                      const std::string& what);
// --resource-folder DIR (repeatable): scene::LoadOptions::resource_folders.
void AddResourceFolders(CLI::App* cmd, scene::LoadOptions* options);
// What the scene loader and the target selection left out or repaired, one line each on stderr, so
// that every command that reads a scene says the same of it as `regard scene`.
void PrintSceneWarnings(const scene::Scene& scene, const scene::TargetSet& targets);

void AddInspect(CLI::App& app);
void AddSamples(CLI::App& app);
void AddSimulate(CLI::App& app);
void AddFormats(CLI::App& app);
void AddEvents(CLI::App& app);
void AddAgreement(CLI::App& app);
void AddScene(CLI::App& app);
void AddRegister(CLI::App& app);
// --registration FILE: the pose files' frame into the scene's (regard register); read into `options`
// before the poses are.
void AddRegistration(CLI::App* cmd, std::string* file);
Status ReadRegistration(const std::string& file, scene::PoseFileOptions* options);
void AddGaze(CLI::App& app);
void AddCalibrate(CLI::App& app);
void AddBake(CLI::App& app);
void AddRender(CLI::App& app);
void AddSynthScene(CLI::App& app);
void AddRun(CLI::App& app);
void AddBenchCommand(CLI::App& app);
void AddView(CLI::App& app);
void AddWorkflow(CLI::App& app);
void AddSimulateStudy(CLI::App& app);
void AddTrackMarkers(CLI::App& app);
void AddCalibrateCamera(CLI::App& app);
void AddMapMarkers(CLI::App& app);

}  // namespace regard::app
