// A study as a Snakemake workflow (`regard workflow`, docs/cluster.md): one rule per participant
// stage — events, gaze, bake, report, each a `regard run STUDY --participant ID --stage S` job reading and
// writing what `regard run` does — and the summary (`regard run --summary-only`) as the last rule,
// so that Snakemake's own DAG, retries, --rerun-incomplete and resumption schedule the study on one
// machine (`snakemake --cores N`) or a Slurm cluster (`--slurm`, or the profile written beside).
#pragma once

#include <map>
#include <string>

#include "regard/studies/study.h"

namespace regard::studies {

// What one stage's job asks of a machine (Snakemake's threads and resources).
struct StageResources {
  int threads = 1;
  int mem_mb = 1024;     // resident memory
  int runtime_min = 10;  // wall time (Slurm's --time)
};

struct WorkflowOptions {
  std::string regard;  // the regard command the jobs run (an absolute path, on the shared filesystem)
  std::string out;     // the results folder (absolute; shared by every job)
  // Threads of each bake, the same in every job (so that textures are the same to the last bit as
  // `regard run --bake-jobs N`'s on any machine); also the bake rule's threads.
  int bake_jobs = 1;
  // By stage: "events", "gaze", "bake", "report", "summary". Missing: StageResources' defaults.
  std::map<std::string, StageResources> resources;
  std::string slurm_partition;  // the profile's default partition; "": the cluster's default
};

// The Snakefile: the study's participants and their input files (the recording, head poses,
// calibration and object poses, and the study file itself, so that a changed input reruns its
// jobs; regard's own records then decide what is recomputed).
std::string SnakefileText(const Study& study, const std::string& study_path, const WorkflowOptions& options);

// A Snakemake profile (profile/config.yaml) that submits every job to Slurm through Snakemake's
// own Slurm support (--slurm), with each rule's resources.
std::string SlurmProfileText(const WorkflowOptions& options);

}  // namespace regard::studies
