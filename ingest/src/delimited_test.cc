// The generic delimited reader: the shipped Andersson et al. (2017) mapping on the real benchmark
// files, 3D-ray mappings, and mapping-file errors that name the line and key.
#include <gtest/gtest.h>

#include "regard/ingest/ingest.h"
#include "regard/testing/support.h"

namespace regard::ingest {
namespace {

std::filesystem::path AnderssonMapping() {
  return testing::SourceDir() / "bench/data/andersson2017.format.yaml";
}

TEST(DelimitedReader, AnderssonMappingReadsSamplesLossLabelsAndDegrees) {
  REGARD_DATA_OR_SKIP(path, "andersson2017/dots/UL39_trial1_labelled_MN.tsv");
  IngestOptions o;
  o.mapping_file = AnderssonMapping();
  auto rec = ReadRecording(path, o);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  ASSERT_EQ(rec->samples.size(), 1327u);
  EXPECT_EQ(rec->info.format, "delimited");
  EXPECT_EQ(rec->samples[98].time, 98 * 2 * kNanosecondsPerMillisecond);
  std::int64_t loss = 0;
  for (const GazeSample& s : rec->samples) loss += s.eye(Eye::kCombined).status == SampleStatus::kLoss;
  EXPECT_EQ(loss, 67);  // rows with (0, 0)
  // Labels: 119 fixation (1), 32 saccade (2), 17 PSO (3), 991 pursuit (4), 168 blink (5).
  ASSERT_EQ(rec->labels.size(), 1u);
  const SampleLabels& l = rec->labels[0];
  std::map<std::string, int> counts;
  for (auto c : l.codes) ++counts[l.dictionary[c]];
  EXPECT_EQ(counts["1"], 119);
  EXPECT_EQ(counts["4"], 991);
  EXPECT_EQ(counts["5"], 168);
  // First sample (785.5534, 19.1669) px -> direction; horizontal angle as the benchmark computes it.
  const EyeSample e = rec->samples[0].eye(Eye::kCombined);
  const double expect_az = std::atan((785.5534 - 512) * (0.38 / 1024) / 0.67);
  EXPECT_NEAR(std::atan2(e.direction.x, -e.direction.z), expect_az, 1e-6);
  EXPECT_GT(e.direction.y, 0.0f);  // near the top of the screen: looking up
  EXPECT_FLOAT_EQ(e.pupil, 21.0f);
}

TEST(DelimitedReader, ThreeDimensionalRaysInMillimetresWithVendorAxes) {
  auto dir = testing::TempDir();
  testing::WriteFile(dir / "rays.yaml",
                     "time: {column: t, unit: ms}\n"
                     "axes: luf\n"
                     "length_unit: mm\n"
                     "eyes:\n"
                     "  left: {origin: [ox, oy, oz], direction: [dx, dy, dz]}\n");
  testing::WriteFile(dir / "rays.csv", "t,ox,oy,oz,dx,dy,dz\n0,30,0,-20,0,0,1\n10,30,0,-20,0,0,0\n");
  IngestOptions o;
  o.mapping_file = dir / "rays.yaml";
  auto rec = ReadRecording(dir / "rays.csv", o);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  ASSERT_EQ(rec->samples.size(), 2u);
  const EyeSample e = rec->samples[0].eye(Eye::kLeft);
  EXPECT_TRUE(e.valid());
  EXPECT_FLOAT_EQ(e.origin.x, -0.03f);  // x to the left -> -x
  EXPECT_FLOAT_EQ(e.origin.z, 0.02f);
  EXPECT_FLOAT_EQ(e.direction.z, -1.0f);
  EXPECT_EQ(rec->samples[1].eye(Eye::kLeft).status, SampleStatus::kLoss);  // zero direction
  EXPECT_EQ(rec->samples[1].time, 10 * kNanosecondsPerMillisecond);
}

struct MappingCase {
  const char* yaml;
  const char* expected;  // substring of the error
};

void PrintTo(const MappingCase& c, std::ostream* os) { *os << c.expected; }

class MappingErrors : public ::testing::TestWithParam<MappingCase> {};

TEST_P(MappingErrors, NameTheFileLineAndKey) {
  auto dir = testing::TempDir();
  testing::WriteFile(dir / "m.yaml", GetParam().yaml);
  testing::WriteFile(dir / "d.csv", "t,x,y\n0,1,2\n");
  IngestOptions o;
  o.mapping_file = dir / "m.yaml";
  auto rec = ReadRecording(dir / "d.csv", o);
  ASSERT_FALSE(rec.ok());
  EXPECT_NE(rec.status().message().find(GetParam().expected), std::string::npos) << rec.status().message();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MappingErrors,
    ::testing::Values(
        MappingCase{"time: {column: t}\nplane: degrees\neyes: {left: {x: x, y: y}}\ntiem: 3\n",
                    "m.yaml:4: unknown key 'tiem'"},
        MappingCase{"time: {column: t, unit: minutes}\nplane: degrees\neyes: {left: {x: x, y: y}}\n",
                    "m.yaml:1: time.unit: expected s, ms, us, ns or sample, got 'minutes'"},
        MappingCase{"plane: degrees\neyes: {left: {x: x, y: y}}\n", "missing key 'time'"},
        MappingCase{"time: {column: t}\nplane: degrees\neyes: {left: {x: x, y: nope}}\n",
                    "d.csv:1: missing column 'nope' named by"},
        MappingCase{"time: {column: t}\neyes: {left: {x: x, y: y}}\n", "x/y columns need 'plane'"},
        MappingCase{"time: {column: t}\nplane: degrees\neyes: {middle: {x: x, y: y}}\n",
                    "unknown key 'eyes.middle'"},
        MappingCase{"time: {column: t}\nrate_hz: fast\nplane: degrees\neyes: {left: {x: x, y: y}}\n",
                    "m.yaml:2: rate_hz: expected a number"},
        MappingCase{"time: [t\n", "not valid YAML"}));

TEST(DelimitedReader, WithoutMappingTheErrorSaysHowToGiveOne) {
  IngestOptions o;
  o.format = "delimited";
  auto rec = ReadRecordingFromMemory("t,x\n1,2\n", "d.csv", o);
  ASSERT_FALSE(rec.ok());
  EXPECT_NE(rec.status().message().find("--mapping"), std::string::npos);
}

}  // namespace
}  // namespace regard::ingest
