#include "regard/studies/workflow.h"

#include <nlohmann/json.hpp>

#include "regard/studies/run.h"

namespace regard::studies {
namespace {

// A Python string literal (JSON's escaping is Python's for these).
std::string Py(const std::string& s) { return nlohmann::json(s).dump(); }

StageResources ResourcesOf(const WorkflowOptions& o, const std::string& stage) {
  auto it = o.resources.find(stage);
  StageResources r = it == o.resources.end() ? StageResources{} : it->second;
  if (stage == "bake") r.threads = std::max(1, o.bake_jobs);
  if (stage == "summary") r.threads = 0;  // every core Snakemake has (Resources)
  return r;
}

// threads 0: every core Snakemake was given (the summary writes its pages side by side).
std::string Resources(const StageResources& r) {
  const std::string threads = r.threads > 0 ? std::to_string(r.threads) : "workflow.cores";
  return "    threads: " + threads + "\n    resources:\n        mem_mb=" + std::to_string(r.mem_mb) +
         ",\n        runtime=" + std::to_string(r.runtime_min) + "\n";
}

// The input files of participant i's first stage: what its events stage reads (without roles).
std::vector<std::string> InputsOf(const Study& study, std::size_t i) {
  const Participant& p = study.participants[i];
  std::vector<std::string> files = {p.recording};
  const StageSettings s = SettingsOf(study, i);
  for (const auto* list : {&s.markers_files, &s.events_files, &s.gaze_files})
    for (const std::string& f : *list) {
      const std::size_t eq = f.find('=');
      files.push_back(eq == std::string::npos ? f : f.substr(eq + 1));
    }
  return files;
}

}  // namespace

std::string SnakefileText(const Study& study, const std::string& study_path, const WorkflowOptions& o) {
  std::string t;
  t += "# The study " + study.name + " (" + study_path +
       ") as a Snakemake workflow, written by `regard workflow`.\n";
  t += "#   snakemake -s THIS_FILE --cores N --scheduler greedy   # on one machine\n";
  t += "#   snakemake -s THIS_FILE --profile PROFILE_FOLDER   # on Slurm (the profile beside this file)\n";
  t += "# Every job is `regard run` on one participant's stage; the summary is the last rule. Each job\n";
  t += "# writes only its participant's folder; all of them share OUT (a shared filesystem on a cluster).\n";
  t += "# See docs/cluster.md. Rewrite this file with `regard workflow` when the study's participants "
       "change.\n\n";
  t += "import re\n\n";
  t += "REGARD = " + Py(o.regard) + "\n";
  t += "STUDY = " + Py(study_path) + "\n";
  t += "OUT = " + Py(o.out) + "\n";
  t += "BAKE_JOBS = " + std::to_string(std::max(1, o.bake_jobs)) + "\n";
  t += "# Each participant's input files: its recording, head poses, calibration, object poses.\n";
  t += "INPUTS = {\n";
  for (std::size_t i = 0; i < study.participants.size(); ++i) {
    t += "    " + Py(study.participants[i].id) + ": [";
    const std::vector<std::string> files = InputsOf(study, i);
    for (std::size_t k = 0; k < files.size(); ++k) t += (k ? ", " : "") + Py(files[k]);
    t += "],\n";
  }
  t += "}\nPARTICIPANTS = list(INPUTS)\n\n";
  t += "localrules: all\n\n";
  t += "wildcard_constraints:\n    p=\"|\".join(re.escape(p) for p in PARTICIPANTS)\n\n";
  t += "def outcome(stage):\n    return OUT + \"/participants/{p}/\" + stage + \".outcome.json\"\n\n";
  t += "rule all:\n    input:\n        OUT + \"/run.json\",\n        OUT + \"/index.html\"\n\n";
  // A participant's failure is recorded in its outcome files and the job succeeds, so that the
  // summary runs and marks it failed (as `regard run` does); what fails a job is the job's own
  // trouble (a lock, the file system), which Snakemake retries.
  const char* previous = nullptr;
  for (const char* stage : kParticipantStages) {
    const std::string s = stage;
    t += "rule " + s + ":\n    input:\n        STUDY,\n";
    if (previous) {
      t += "        outcome(\"" + std::string(previous) + "\"),\n";
    } else {
      t += "        lambda w: INPUTS[w.p],\n";
    }
    t += "    output:\n        outcome(\"" + s + "\")\n";
    t += Resources(ResourcesOf(o, s));
    t += "    shell:\n        \"{REGARD:q} run {STUDY:q} --out {OUT:q} --participant {wildcards.p:q} "
         "--stage " +
         s + " --jobs 1 --bake-jobs {BAKE_JOBS}\"\n\n";
    previous = stage;
  }
  t += "rule summary:\n    input:\n        STUDY,\n        expand(outcome(\"" + std::string(previous) +
       "\"), p=PARTICIPANTS)\n";
  t += "    output:\n        OUT + \"/run.json\",\n        OUT + \"/index.html\"\n";
  t += Resources(ResourcesOf(o, "summary"));
  t += "    shell:\n        \"{REGARD:q} run {STUDY:q} --out {OUT:q} --summary-only --jobs {threads} "
       "--bake-jobs {BAKE_JOBS}\"\n";
  return t;
}

std::string SlurmProfileText(const WorkflowOptions& o) {
  std::string t;
  t += "# A Snakemake 7 profile: every job submitted to Slurm by Snakemake's own Slurm support.\n";
  t += "#   snakemake -s Snakefile --profile slurm\n";
  t += "# Each rule's threads, mem_mb and runtime (minutes) come from the Snakefile (measured by\n";
  t += "# `regard workflow`); set the partition and account here or with --default-resources.\n";
  t += "slurm: true\n";
  t += "jobs: 100\n";
  t += "rerun-incomplete: true\n";
  t += "scheduler: greedy\n";  // the ILP scheduler's rounds cost more than a study's small jobs
  t += "restart-times: 2\n";
  t += "latency-wait: 60\n";
  t += "printshellcmds: true\n";
  t += "default-resources:\n";
  if (!o.slurm_partition.empty()) t += "  - slurm_partition=" + Py(o.slurm_partition) + "\n";
  t += "  - mem_mb=1024\n  - runtime=10\n";
  return t;
}

}  // namespace regard::studies
