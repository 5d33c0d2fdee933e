// regard workflow: a study as a Snakemake workflow (studies/workflow.h), with each stage's
// resources measured on the study's largest recording.
#include "regard/studies/workflow.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "regard/core/files.h"
#include "regard/ingest/ingest.h"
#include "regard/studies/run.h"

namespace regard::app {
namespace {

namespace fs = std::filesystem;

struct Measured {
  double peak_mb = 0, seconds = 0;
};

// Runs this program with `args` in a child process; its peak resident memory and wall time.
Result<Measured> MeasureChild(const std::vector<std::string>& args) {
  const auto start = std::chrono::steady_clock::now();
  std::fflush(stdout);  // else the child's copy of the buffer is written again
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) return IoError("cannot start a process to measure a stage");
  if (pid == 0) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (std::freopen("/dev/null", "w", stdout) == nullptr ||
        std::freopen("/dev/null", "w", stderr) == nullptr)
      _exit(127);
    ::setenv("REGARD_HUGEPAGES", "0", 1);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) < 0) return IoError("lost the process measuring a stage");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return Internal("measuring: `regard " + args[1] + " ...` failed (exit " +
                    std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                    "); run it by hand to see why");
  Measured m;
  m.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return m;
}

// The participant whose recording is the largest (a folder: the gaze file inside it).
std::size_t LargestRecording(const studies::Study& study) {
  std::size_t best = 0;
  std::uintmax_t most = 0;
  for (std::size_t i = 0; i < study.participants.size(); ++i) {
    auto path = ingest::ResolveRecordingPath(study.participants[i].recording);
    std::error_code ec;
    const std::uintmax_t size = path.ok() ? fs::file_size(*path, ec) : 0;
    if (!ec && size > most) most = size, best = i;
  }
  return best;
}

// Each stage's resources from one participant's stages run in a scratch folder: twice the peak
// memory (at least 256 MB), and ten times the wall time (at least 5 minutes) for recordings up to
// ten times longer than the measured one; the summary from the bake's with room for the sums.
Result<std::map<std::string, studies::StageResources>> MeasureStages(const std::string& study_path,
                                                                     const studies::Study& study,
                                                                     int bake_jobs) {
  const std::string id = study.participants[LargestRecording(study)].id;
  const fs::path scratch = fs::temp_directory_path() / ("regard-workflow-" + std::to_string(getpid()));
  std::map<std::string, studies::StageResources> out;
  double bake_mb = 0;
  for (const char* stage : studies::kParticipantStages) {
    REGARD_ASSIGN_OR_RETURN(
        const Measured m,
        MeasureChild({"regard", "run", study_path, "--out", scratch.string(), "--participant", id, "--stage",
                      stage, "--bake-jobs", std::to_string(bake_jobs)}));
    studies::StageResources r;
    r.mem_mb = std::max(256, static_cast<int>(std::ceil(2 * m.peak_mb)));
    r.runtime_min = std::max(5, static_cast<int>(std::ceil(10 * m.seconds / 60)));
    out[stage] = r;
    if (std::string(stage) == "bake") bake_mb = m.peak_mb;
    std::printf("measured    %-7s %s: %.0f MB peak, %.1f s -> mem_mb=%d, runtime=%d min\n", stage, id.c_str(),
                m.peak_mb, m.seconds, r.mem_mb, r.runtime_min);
  }
  std::error_code ec;
  fs::remove_all(scratch, ec);
  studies::StageResources summary;
  summary.mem_mb = std::max(1024, static_cast<int>(std::ceil(3 * bake_mb)));
  summary.runtime_min = std::max(10, static_cast<int>(study.participants.size()));
  out["summary"] = summary;
  return out;
}

}  // namespace

void AddWorkflow(CLI::App& app) {
  struct Args {
    std::string study, out, results, partition;
    int bake_jobs = 1;
    bool measure = true;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "workflow",
      "Write a study as a Snakemake workflow: one job per participant and stage, the summary last, "
      "for snakemake --cores N or a Slurm cluster (docs/cluster.md)");
  cmd->add_option("STUDY", args->study, "the study file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "the folder for the Snakefile and the Slurm profile (slurm/)")
      ->required();
  cmd->add_option("--results", args->results,
                  "the results folder the jobs share (default: the study's outputs.dir)");
  cmd->add_option("--bake-jobs", args->bake_jobs,
                  "threads of each bake, the same in every job (so textures are the same to the last bit "
                  "as regard run --bake-jobs N's)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag(
      "!--no-measure", args->measure,
      "do not measure the stages' memory and time on the largest recording (defaults go into the rules)");
  cmd->add_option("--partition", args->partition, "the Slurm partition the profile submits to");
  cmd->callback([args] {
    auto study = studies::LoadStudy(args->study);
    if (!study.ok()) return void(g_exit_code = Fail("workflow", study.status()));
    if (study->participants.empty())
      return void(g_exit_code = Fail("workflow", InvalidArgument(args->study + ": no participants")));
    studies::WorkflowOptions o;
    std::error_code ec;
    o.regard = fs::canonical("/proc/self/exe", ec).string();
    o.out = fs::absolute(args->results.empty() ? study->out : args->results).lexically_normal().string();
    o.bake_jobs = args->bake_jobs;
    o.slurm_partition = args->partition;
    const std::string study_path = fs::absolute(args->study).lexically_normal().string();
    if (args->measure) {
      auto measured = MeasureStages(study_path, *study, args->bake_jobs);
      if (!measured.ok()) return void(g_exit_code = Fail("workflow", measured.status()));
      o.resources = *measured;
    }
    const fs::path dir(args->out);
    fs::create_directories(dir / "slurm", ec);
    if (ec)
      return void(g_exit_code =
                      Fail("workflow", IoError(args->out + ": cannot create the folder: " + ec.message())));
    if (Status s = WriteFileAtomically(dir / "Snakefile", studies::SnakefileText(*study, study_path, o));
        !s.ok())
      return void(g_exit_code = Fail("workflow", s));
    if (Status s = WriteFileAtomically(dir / "slurm" / "config.yaml", studies::SlurmProfileText(o)); !s.ok())
      return void(g_exit_code = Fail("workflow", s));
    std::printf("wrote       %s/Snakefile: %zu participants x 3 stages + the summary -> %s\n",
                args->out.c_str(), study->participants.size(), o.out.c_str());
    std::printf(
        "run         snakemake -s %s/Snakefile --cores N --scheduler greedy   (or --profile %s/slurm on "
        "Slurm)\n",
        args->out.c_str(), args->out.c_str());
  });
}

}  // namespace regard::app
