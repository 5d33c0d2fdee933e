// regard run: a whole study from its study file — per participant ingest, fixations, points of
// regard and Attention Textures, then subgroup sums, comparisons, tables and reports; and regard
// simulate-study: a study with planted group differences to try it on.
#include "regard/studies/run.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "regard/core/files.h"
#include "regard/studies/simulate.h"
#include "regard/studies/study.h"
#include "regard/studies/viewer.h"

namespace regard::app {

namespace {

// regard run --json: the study, where its results are, and each participant's outcome and figures.
nlohmann::json RunJson(const studies::Study& study, const studies::RunSummary& summary) {
  nlohmann::json ps = nlohmann::json::array();
  for (const studies::ParticipantOutcome& p : summary.participants)
    ps.push_back({{"id", p.id},
                  {"status", p.status.ok() ? "ok" : "failed"},
                  {"error", p.status.ok() ? "" : p.status.message()},
                  {"samples", p.samples},
                  {"duration_s", p.duration_s},
                  {"fixations", p.fixations},
                  {"located", p.located},
                  {"on_object", p.on_object},
                  {"back_face", p.back_face},
                  {"video_frames", p.video_frames},
                  {"posed_frames", p.posed_frames},
                  {"unchanged",
                   {{"markers", p.markers_cached},
                    {"events", p.events_cached},
                    {"gaze", p.gaze_cached},
                    {"bake", p.bake_cached}}}});
  nlohmann::json subgroups = nlohmann::json::array();
  for (const studies::Subgroup& g : study.subgroups) subgroups.push_back(g.name);
  return {{"study", study.name},
          {"study_file", study.path},
          {"study_hash", summary.study_hash},
          {"out", summary.out},
          {"report", summary.out + "/index.html"},
          {"run_json", summary.out + "/run.json"},
          {"participants", ps},
          {"failed", summary.failed},
          {"subgroups", subgroups},
          {"summary_unchanged", summary.summary_cached}};
}

}  // namespace

void AddRun(CLI::App& app) {
  struct Args {
    std::string study;
    studies::RunOptions options;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run a study: every participant's recording to fixations, 3D gaze and Attention Textures, then "
      "subgroup sums, comparisons, tables and reports (docs/study-file.md)");
  cmd->add_option("STUDY", args->study, "the study file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->options.out, "the output folder (default: the study file's outputs.dir)");
  cmd->add_option("--jobs", args->options.jobs, "participants side by side (0: one per core)")
      ->capture_default_str();
  cmd->add_flag("--strict", args->options.strict, "stop at the first participant that fails");
  cmd->add_flag(
      "--json", args->json,
      "print the outcome as JSON on stdout (each participant's figures and status; progress goes to stderr)");
  cmd->callback([args] {
    auto study = studies::LoadStudy(args->study);
    if (!study.ok()) {
      std::fprintf(stderr, "regard run: %s\n", study.status().message().c_str());
      g_exit_code = 1;
      return;
    }
    // With --json, stdout holds the JSON alone: what is said on the way goes to stderr.
    FILE* say = args->json ? stderr : stdout;
    std::fprintf(say, "study       %s: %zu participants, %zu subgroups, %zu comparisons -> %s\n",
                 study->name.c_str(), study->participants.size(), study->subgroups.size(),
                 study->comparisons.size(),
                 (args->options.out.empty() ? study->out : args->options.out).c_str());
    std::fflush(say);
    // On a terminal, one line of counters per stage, redrawn; otherwise a line per stage done.
    const bool tty = ::isatty(fileno(say)) != 0;
    std::map<std::string, int> counts;
    const std::size_t n = study->participants.size();
    args->options.progress = [&, tty, n](const std::string& stage, const std::string& who, std::size_t,
                                         std::size_t, bool cached) {
      ++counts[stage];
      if (!tty) {
        std::fprintf(say, "%-11s %2d/%zu %s%s\n", stage.c_str(), counts[stage], n, who.c_str(),
                     cached ? " (unchanged)" : "");
        std::fflush(say);
        return;
      }
      std::string line = "\r";
      for (const char* s : {"events", "gaze", "bake", "report"}) {
        const int done = counts.count(s) ? counts[s] : 0;
        const int width = 12, fill = n ? static_cast<int>(width * done / static_cast<int>(n)) : 0;
        line += std::string(s) + " [" + std::string(static_cast<std::size_t>(fill), '#') +
                std::string(static_cast<std::size_t>(width - fill), ' ') + "] " + std::to_string(done) + "/" +
                std::to_string(n) + "  ";
      }
      std::fputs(line.c_str(), say);
      std::fflush(say);
    };
    auto summary = studies::RunStudy(*study, args->options);
    if (tty) std::fprintf(say, "\n");
    if (!summary.ok()) {
      g_exit_code = Fail("run", summary.status());
      return;
    }
    if (args->json) {
      std::printf("%s\n", RunJson(*study, *summary).dump(2).c_str());
    } else {
      std::printf("%s\n", summary->BriefReport().c_str());
      std::printf("report      %s/index.html%s\n", summary->out.c_str(),
                  summary->summary_cached ? " (unchanged)" : "");
    }
    if (summary->failed > 0) g_exit_code = 1;
  });
}

void AddView(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "view",
      "(Re)write the web viewer of a study's results: viewer.html and a page per subgroup, "
      "comparison and participant, for any browser, offline");
  cmd->add_option("RESULTS", *dir, "the results folder regard run wrote")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->callback([dir] {
    auto lock = FolderLock::Acquire(*dir, "regard view " + *dir);  // not while a run writes there
    if (!lock.ok()) return void(g_exit_code = Fail("view", lock.status()));
    if (Status s = studies::WriteViewer(*dir); !s.ok()) return void(g_exit_code = Fail("view", s));
    std::printf("viewer      %s/viewer.html (open it in a browser; the pages need no web server)\n",
                dir->c_str());
  });
}

void AddSimulateStudy(CLI::App& app) {
  struct Args {
    std::string scene, out;
    studies::StudySimulationOptions options;
    int per_group = 3;
    std::vector<std::string> conditions;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("simulate-study",
                         "Write a simulated study on a shelf scene (from synth-scene): per participant a "
                         "Tobii Glasses 3 recording "
                         "and head poses, two groups that prefer different products, and the study file");
  cmd->add_option("--scene", args->scene, "the shelf scene (.glb)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "the folder for the recordings and study.yaml")->required();
  cmd->add_option("--seed", args->options.seed, "random seed")->capture_default_str();
  cmd->add_option("--per-group", args->per_group, "participants per group")->capture_default_str();
  cmd->add_option("--duration", args->options.duration_s, "seconds per recording")->capture_default_str();
  cmd->add_option("--noise-deg", args->options.noise_deg, "per-axis angular noise per eye")
      ->capture_default_str();
  cmd->add_option(
         "--conditions", args->conditions,
         "a within-subject design: conditions NAME[:KIND[:PREFERENCE]] that trials take in turn; with "
         "a KIND, everyone prefers it in that condition (e.g. --conditions A B:jar:8)")
      ->type_name("CONDITION");
  cmd->add_option("--trial-s", args->options.trial_s, "the trials' length with --conditions")
      ->capture_default_str();
  cmd->callback([args] {
    for (studies::SimulatedGroup& g : args->options.groups) g.participants = args->per_group;
    for (const std::string& c : args->conditions) {
      studies::SimulatedCondition sc;
      const std::size_t a = c.find(':'), b = a == std::string::npos ? a : c.find(':', a + 1);
      sc.name = c.substr(0, a);
      if (a != std::string::npos) sc.preferred_kind = c.substr(a + 1, b == std::string::npos ? b : b - a - 1);
      if (b != std::string::npos) {
        char* end = nullptr;
        sc.preference = std::strtod(c.c_str() + b + 1, &end);
        if (end == c.c_str() + b + 1 || *end != '\0')
          return void(g_exit_code =
                          Fail("simulate-study", InvalidArgument("--conditions " + c +
                                                                 ": the preference after the second ':' "
                                                                 "is not a number")));
      }
      args->options.conditions.push_back(sc);
    }
    auto sim = studies::SimulateStudy(args->scene, args->out, args->options);
    if (!sim.ok()) {
      g_exit_code = Fail("simulate-study", sim.status());
      return;
    }
    for (const studies::SimulatedParticipant& p : sim->participants) {
      double total = 0, preferred = 0;
      const std::string kind = p.group == args->options.groups[0].name
                                   ? args->options.groups[0].preferred_kind
                                   : args->options.groups[1].preferred_kind;
      for (const auto& [node, s] : p.dwell_s) {
        total += s;
        if (node.size() > kind.size() && node.compare(node.size() - kind.size(), kind.size(), kind) == 0)
          preferred += s;
      }
      std::printf("participant %-10s %-7s %3zu fixations, %5.1f s on products, %4.1f %% on %s\n",
                  p.id.c_str(), p.group.c_str(), p.fixations, total,
                  total > 0 ? 100 * preferred / total : 0.0, kind.c_str());
    }
    std::printf("study       %s\n", sim->study_file.c_str());
  });
}

}  // namespace regard::app
