// regard — 3D eye-tracking studies and Attention Textures. `regard --help` lists the subcommands.
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif
#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "commands.h"
#include "progress.h"
#include "regard/core/files.h"
#include "regard/core/suggest.h"

namespace regard::app {
int g_exit_code = 0;

int Fail(const char* cmd, const Status& s) {
  ProgressLine::EndCurrent();
  std::cerr << "regard " << cmd << ": " << s.ToString() << "\n";
  return 1;
}

std::string FileName(std::string name) { return SafeFileName(std::move(name)); }

void AddResourceFolders(CLI::App* cmd, scene::LoadOptions* options) {
  cmd->add_option("--resource-folder", options->resource_folders,
                  "a folder where the scene's external buffers and images may also lie, besides its own "
                  "(repeatable)")
      ->check(CLI::ExistingDirectory)
      ->type_name("DIR");
}

void AddRegistration(CLI::App* cmd, std::string* file) {
  cmd->add_option("--registration", *file,
                  "the pose files are in a tracker's frame: its transform into the scene's (regard register --out)")
      ->type_name("FILE");
}

Status ReadRegistration(const std::string& file, scene::PoseFileOptions* options) {
  if (file.empty()) return OkStatus();
  REGARD_ASSIGN_OR_RETURN(scene::WorldFromTracker w, scene::ReadWorldFromTracker(file));
  options->world_from_tracker = w;
  return OkStatus();
}

Result<SceneTargets> LoadSceneTargets(const std::string& path, const scene::LoadOptions& load,
                                      const std::vector<std::string>& patterns, bool share_instances,
                                      const std::string& what) {
  SceneTargets st;
  REGARD_ASSIGN_OR_RETURN(st.scene, scene::LoadScene(path, load));
  scene::TargetOptions to;
  to.patterns = patterns;
  to.share_instances = share_instances;
  REGARD_ASSIGN_OR_RETURN(st.targets, scene::SelectTargets(st.scene, to));
  PrintSceneWarnings(st.scene, st.targets);
  if (st.targets.targets.empty()) return InvalidArgument(path + ": no target has UVs " + what);
  return st;
}

void PrintSceneWarnings(const scene::Scene& scene, const scene::TargetSet& targets) {
  ProgressLine::EndCurrent();
  for (const std::string& w : scene.warnings) std::fprintf(stderr, "warning     %s: %s\n", scene.source_file.c_str(), w.c_str());
  for (const std::string& w : targets.warnings)
    std::fprintf(stderr, "warning     %s: %s\n", scene.source_file.c_str(), w.c_str());
}

}  // namespace regard::app

namespace {

// regard writes large arrays (sample columns, gaze angles, labels) once, right after allocating
// them; faulting them in 2 MiB transparent huge pages instead of 4 KiB pages makes the readers and
// detectors up to 2-3x faster on large recordings (docs/performance.md). glibc enables this for
// malloc with the tunable glibc.malloc.hugetlb=1, which it reads only at process start, so regard
// re-executes itself once with it set — unless GLIBC_TUNABLES is already set or REGARD_HUGEPAGES=0.
// If the re-execution fails, regard simply goes on without it. Only the subcommands that read whole
// recordings do this: the others would pay for the start (~15 ms; the heavy libraries are modules
// loaded on first use, regard/core/module.h) twice for nothing.
void ReexecWithHugePages(int argc, char** argv) {
  static const char* const kHeavy[] = {"inspect", "samples", "events", "agreement", "gaze", "calibrate"};
  if (argc < 2 || std::none_of(std::begin(kHeavy), std::end(kHeavy),
                               [&](const char* c) { return std::strcmp(argv[1], c) == 0; }))
    return;
  const char* off = std::getenv("REGARD_HUGEPAGES");
  if ((off && std::strcmp(off, "0") == 0) || std::getenv("GLIBC_TUNABLES")) return;
  if (setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1) != 0) return;
  execv("/proc/self/exe", argv);
  unsetenv("GLIBC_TUNABLES");  // execv returned: it failed; carry on as we are
}

// A command line regard cannot run: what is wrong (an unknown command or option with the closest
// one, or CLI11's own message), where the help is, and exit status 2 as other tools use.
int UsageError(CLI::App& app, int argc, char** argv, const CLI::ParseError& e) {
  std::vector<std::string> commands;
  CLI::App* sub = nullptr;
  for (CLI::App* c : app.get_subcommands([](CLI::App*) { return true; })) {
    commands.push_back(c->get_name());
    if (argc > 1 && c->get_name() == argv[1]) sub = c;
  }
  const bool no_command = std::string(e.what()).find("subcommand is required") != std::string::npos;
  if (argc < 2) {
    std::fprintf(stderr, "regard: a command is required (regard --help lists them)\n");
    return 2;
  }
  if (argv[1][0] != '-' && !sub) {
    std::fprintf(stderr, "regard: unknown command '%s'%s (regard --help lists them)\n", argv[1],
                 regard::DidYouMean(argv[1], commands).c_str());
    return 2;
  }
  const std::string who = sub ? "regard " + sub->get_name() : std::string("regard");
  // An option the command does not have, wherever CLI11 stopped (it names a missing required
  // option before an unknown one).
  const CLI::App* owner = sub ? sub : &app;
  std::vector<std::string> options;
  for (const CLI::Option* o : owner->get_options())
    for (const std::string& n : o->get_lnames()) options.push_back("--" + n);
  for (int i = sub ? 2 : 1; i < argc; ++i) {
    std::string word = argv[i];
    if (word == "--") break;
    if (word.rfind("--", 0) != 0) continue;
    word = word.substr(0, word.find('='));
    if (std::find(options.begin(), options.end(), word) != options.end()) continue;
    std::fprintf(stderr, "%s: unknown option '%s'%s (%s --help lists them)\n", who.c_str(), word.c_str(),
                 regard::DidYouMean(word, options).c_str(), who.c_str());
    return 2;
  }
  if (no_command)
    std::fprintf(stderr, "regard: a command is required (regard --help lists them)\n");
  else
    std::fprintf(stderr, "%s: %s (%s --help)\n", who.c_str(), e.what(), who.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  ReexecWithHugePages(argc, argv);
  // Image exports allocate and free buffers of a few MB per file; left to mmap, each one is
  // returned to the system on free and faulted in page by page again for the next file (a third
  // of regard bake's writing time). Keep them in the heap instead.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  CLI::App app{
      "regard: eye-tracking studies in 3D — read tracker logs, check their quality, detect fixations, "
      "saccades, pursuit and blinks, place each look in a 3D scene, and bake per-object Attention Textures.",
      "regard"};
  app.set_version_flag("-V,--version", std::string("regard ") + REGARD_VERSION);
  app.require_subcommand(1);
  regard::app::AddRun(app);
  regard::app::AddView(app);
  regard::app::AddWorkflow(app);
  regard::app::AddBenchCommand(app);
  regard::app::AddSimulateStudy(app);
  regard::app::AddInspect(app);
  regard::app::AddSamples(app);
  regard::app::AddScene(app);
  regard::app::AddRegister(app);
  regard::app::AddTrackMarkers(app);
  regard::app::AddCalibrateCamera(app);
  regard::app::AddMapMarkers(app);
  regard::app::AddGaze(app);
  regard::app::AddCalibrate(app);
  regard::app::AddBake(app);
  regard::app::AddRender(app);
  regard::app::AddSynthScene(app);
  regard::app::AddSimulate(app);
  regard::app::AddFormats(app);
  regard::app::AddEvents(app);
  regard::app::AddAgreement(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    return UsageError(app, argc, argv, e);
  } catch (const std::bad_alloc&) {
    // Out of memory at any depth of any command: said plainly, with what there was, not an abort.
    std::string command = "regard";
    for (const CLI::App* sub : app.get_subcommands()) command += " " + sub->get_name();
    struct rusage usage {};
    ::getrusage(RUSAGE_SELF, &usage);
    std::fprintf(stderr,
                 "%s: out of memory: an allocation failed after the process had used %.0f MB, of the %.0f MB it "
                 "may use (physical memory, or the limit of ulimit -v); give it less to hold at once (a "
                 "shorter recording, a lower texture resolution, fewer jobs) or more memory\n",
                 command.c_str(), static_cast<double>(usage.ru_maxrss) / 1024.0,
                 static_cast<double>(regard::heatmap::AvailableMemoryBytes()) / 1e6);
    return 1;
  }
#if defined(__SANITIZE_ADDRESS__)
  // The sanitizer build's leak check now, while every thread is alive and idle: at the process's
  // exit, worker pools (TBB's, under OpenCV) shut down while LeakSanitizer stops the world to scan
  // them, and its tracer now and then crashes there (google/sanitizers#1353). No check runs at exit
  // after this one.
  __lsan_do_leak_check();
#endif
  return regard::app::g_exit_code;
}
