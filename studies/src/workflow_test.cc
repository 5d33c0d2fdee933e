#include "regard/studies/workflow.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "regard/testing/support.h"

namespace regard::studies {
namespace {

TEST(Workflow, OneRulePerStageInputsPerParticipantAndTheResourcesGiven) {
  const std::filesystem::path dir = regard::testing::TempDir();
  for (const char* f : {"shelf.glb", "p01/gazedata.gz", "p01/head.csv", "p02/gazedata.gz"}) {
    std::filesystem::create_directories((dir / f).parent_path());
    regard::testing::WriteFile(dir / f, "x");
  }
  const std::string d = dir.string();
  auto study = ParseStudy(R"(study: shop
scene: {file: shelf.glb}
participants:
  - {id: p01, recording: p01/gazedata.gz, head_poses: p01/head.csv}
  - {id: "p.02", recording: p02/gazedata.gz, head_fixed: true}
)",
                          d + "/study.yaml");
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  WorkflowOptions o;
  o.regard = "/opt/regard/bin/regard";
  o.out = "/shared/results";
  o.bake_jobs = 4;
  o.resources["events"] = {1, 700, 6};
  const std::string t = SnakefileText(*study, d + "/study.yaml", o);
  for (const char* rule :
       {"rule all:", "rule events:", "rule gaze:", "rule bake:", "rule report:", "rule summary:"})
    EXPECT_NE(t.find(rule), std::string::npos) << rule;
  EXPECT_NE(t.find("REGARD = \"/opt/regard/bin/regard\""), std::string::npos);
  EXPECT_NE(t.find("\"p01\": [\"" + d + "/p01/gazedata.gz\", \"" + d + "/p01/head.csv\"]"), std::string::npos)
      << t;
  EXPECT_NE(t.find("\"p.02\": [\"" + d + "/p02/gazedata.gz\"]"), std::string::npos) << t;
  EXPECT_NE(t.find("mem_mb=700,\n        runtime=6"), std::string::npos) << t;
  EXPECT_NE(t.find("--stage bake --jobs 1 --bake-jobs {BAKE_JOBS}"), std::string::npos);
  EXPECT_NE(t.find("BAKE_JOBS = 4"), std::string::npos);
  // The bake takes the bake's threads; the summary every core Snakemake has, as its --jobs.
  const std::size_t bake = t.find("rule bake:"), summary = t.find("rule summary:");
  EXPECT_NE(t.find("threads: 4", bake), std::string::npos);
  EXPECT_NE(t.find("threads: workflow.cores", summary), std::string::npos);
  // The report follows the bake; the summary waits for every participant's report.
  const std::size_t report = t.find("rule report:");
  EXPECT_NE(t.find("outcome(\"bake\")", report), std::string::npos);
  EXPECT_NE(t.find("expand(outcome(\"report\"), p=PARTICIPANTS)", summary), std::string::npos) << t;
  EXPECT_NE(t.find("--summary-only --jobs {threads}"), std::string::npos);
  const std::string profile = SlurmProfileText(o);
  EXPECT_NE(profile.find("slurm: true"), std::string::npos);
}

}  // namespace
}  // namespace regard::studies
