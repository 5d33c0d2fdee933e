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
#include "progress.h"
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
                    {"bake", p.bake_cached},
                    {"report", p.report_cached}}}});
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
  cmd->add_option("--bake-jobs", args->options.bake_jobs,
                  "threads of each participant's bake (0: the cores shared among the participants side "
                  "by side); the same count gives the same textures to the last bit on any machine")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--strict", args->options.strict, "stop at the first participant that fails");
  cmd->add_option("--participant", args->options.participants,
                  "only this participant's stages (repeatable; a cluster job: no summary, only the "
                  "participant's own folder is locked and written; docs/cluster.md)")
      ->type_name("ID");
  cmd->add_option("--stage", args->options.stage,
                  "the participants' stages up to this one: events, gaze, bake or report (earlier ones "
                  "reused where unchanged); no summary")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(studies::kParticipantStages),
                                                     std::end(studies::kParticipantStages))));
  cmd->add_flag("--summary-only", args->options.summary_only,
                "no participant's stage runs: subgroups, comparisons, tables, the index and the viewer "
                "from what the stage runs left (a participant they failed is failed here too)");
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
    auto count = [](std::size_t k, const char* one, const char* many) {
      return std::to_string(k) + " " + (k == 1 ? one : many);
    };
    std::fprintf(say, "study       %s: %s, %s, %s -> %s\n", study->name.c_str(),
                 count(study->participants.size(), "participant", "participants").c_str(),
                 count(study->subgroups.size(), "subgroup", "subgroups").c_str(),
                 count(study->comparisons.size(), "comparison", "comparisons").c_str(),
                 (args->options.out.empty() ? study->out : args->options.out).c_str());
    std::fflush(say);
    // Progress on stderr (stdout holds the results): on a terminal (or with REGARD_PROGRESS=tty) one
    // line, redrawn, cut to the terminal's width, with a bar, the time so far and an estimate of
    // what is left; otherwise a line per stage done.
    const char* mode = std::getenv("REGARD_PROGRESS");
    const bool tty = mode && std::string(mode) == "tty" ? true : ::isatty(2) != 0;
    const std::size_t n = study->participants.size();
    std::vector<StageCount> stages = {{"events", 0, n}, {"gaze", 0, n},      {"bake", 0, n},
                                      {"report", 0, n}, {"subgroups", 0, 0}, {"comparisons", 0, 0}};
    const auto start = std::chrono::steady_clock::now();
    const int width = TerminalColumns(2);
    args->options.progress = [&, tty](const std::string& stage, const std::string& who, std::size_t done,
                                      std::size_t total, bool cached) {
      for (StageCount& s : stages) {
        if (s.name != stage) continue;
        if (s.name == "subgroups" || s.name == "comparisons")
          s.done = done, s.total = total;  // the summary's steps count themselves
        else
          ++s.done;
        if (!tty)
          std::fprintf(stderr, "%-11s %2zu/%zu %s%s\n", stage.c_str(), s.done, s.total, who.c_str(),
                       cached ? " (unchanged)" : "");
      }
      if (tty) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr, "\r%s\033[K", StagesLine(stages, elapsed, width).c_str());
      }
      std::fflush(stderr);
    };
    auto summary = studies::RunStudy(*study, args->options);
    if (tty) std::fprintf(stderr, "\n");
    if (!summary.ok()) {
      g_exit_code = Fail("run", summary.status());
      return;
    }
    const studies::RunOptions& o = args->options;
    const bool staged = !o.participants.empty() || !o.stage.empty();
    if (args->json) {
      std::printf("%s\n", RunJson(*study, *summary).dump(2).c_str());
    } else {
      std::printf("%s\n", summary->BriefReport().c_str());
      if (!staged)
        std::printf("report      %s/index.html%s\n", summary->out.c_str(),
                    summary->summary_cached ? " (unchanged)" : "");
    }
    // A whole run fails where a participant failed. A stage job or the summary alone records a
    // participant's failure (its outcome files, the results' tables) and succeeds, so that a workflow
    // goes on to the summary that marks it; --strict fails them too.
    if (summary->failed > 0 && (!(staged || o.summary_only) || o.strict)) g_exit_code = 1;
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
