// Every reader on damaged copies of real files: cut at many offsets, or with bytes overwritten.
// Each read must return (an error that names the file, or a recording) — never crash or hang; the
// sanitizer build runs the same cases.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include <random>

#include "regard/ingest/ingest.h"
#include "regard/testing/support.h"

namespace regard::ingest {
namespace {

struct Source {
  const char* path;
  const char* format;
};

const Source kSources[] = {
    {"pupil-core-tutorials/tutorial10_export/gaze_positions.csv", "pupil-core"},
    {"eyedentify3d/Pupil_Invisible/trampoline_01/gaze.csv", "pupil-cloud"},
    {"tobii-glasses2-glassesviewer-demo/demo_data/projects/raoscyb/recordings/gzz7stc/segments/1/"
     "livedata.json.gz",
     "tobii-g2"},
    {"eyedentify3d/Tobii_Pro_Glasses_3/calibration_1/gazedata.gz", "tobii-g3"},
    {"eyedentify3d/HTC_Vive_Pro/TESTNA05_2D_Spread7.csv", "sranipal"},
    {"eyedentify3d/Pico_Neo_3_Pro/boxing_VR.csv", "pico"},
    {"eyelink/mono500.asc.gz", "eyelink-asc"},
    {"pymovements-test-files/eyelink_binocular_example.asc", "eyelink-asc"},
};

void PrintTo(const Source& s, std::ostream* os) { *os << s.path; }

class DamagedInput : public ::testing::TestWithParam<Source> {};

TEST_P(DamagedInput, EveryCutAndCorruptionEndsInARecordingOrANamedError) {
  REGARD_DATA_OR_SKIP(path, GetParam().path);
  const std::string text = testing::ReadGunzip(path);
  ASSERT_GT(text.size(), 1000u);
  IngestOptions strict;
  strict.format = GetParam().format;
  IngestOptions lenient = strict;
  lenient.on_malformed = MalformedRowPolicy::kSkip;
  std::mt19937 rng(11);
  int recordings = 0, errors = 0;
  auto check = [&](const std::string& data) {
    for (const IngestOptions* o : {&strict, &lenient}) {
      auto r = ReadRecordingFromMemory(data, "damaged", *o);
      if (r.ok()) {
        ++recordings;
        EXPECT_EQ(r->samples.time().size(), r->samples.size());
      } else {
        ++errors;
        EXPECT_NE(r.status().message().find("damaged"), std::string::npos) << r.status().message();
      }
    }
  };
  for (int k = 1; k <= 24; ++k) check(text.substr(0, text.size() * static_cast<std::size_t>(k) / 25));
  for (int k = 0; k < 24; ++k) {
    std::string d = text;
    std::uniform_int_distribution<std::size_t> pos(0, d.size() - 1);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int j = 0; j < 8; ++j) d[pos(rng)] = static_cast<char>(byte(rng));
    check(d);
  }
  // The lenient policy keeps most cut files readable; the strict one reports the cut line.
  EXPECT_GT(recordings, 0);
  EXPECT_GT(errors, 0);
}

INSTANTIATE_TEST_SUITE_P(RealFiles, DamagedInput, ::testing::ValuesIn(kSources),
                         [](const ::testing::TestParamInfo<Source>& i) {
                           std::string n = std::string(i.param.format) + "_" + std::to_string(i.index);
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

// A recording that is a FIFO would block in open(); one that leads to /dev/zero would be read for
// ever. Both are refused with the path, and so is a folder without a recording in it.
TEST(NotARegularFile, IsRefusedWithThePathNeverWaitedOnOrReadForEver) {
  const std::filesystem::path dir = testing::TempDir() / "special";
  std::filesystem::create_directories(dir);
  ASSERT_EQ(::mkfifo((dir / "gazedata").c_str(), 0600), 0);
  std::filesystem::create_symlink("/dev/zero", dir / "zero.csv");
  for (const char* name : {"gazedata", "zero.csv"}) {
    const std::filesystem::path p = dir / name;
    auto r = ReadRecording(p, {});
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_EQ(r.status().message().rfind(p.string() + ": is a ", 0), 0u) << r.status().message();
    EXPECT_NE(r.status().message().find("expected a regular file"), std::string::npos) << r.status().message();
    EXPECT_FALSE(DetectFormat(p).ok());
  }
  // The folder's own recording name is a FIFO: refused, not waited on.
  auto in_folder = ReadRecording(dir, {});
  ASSERT_FALSE(in_folder.ok());
}

}  // namespace
}  // namespace regard::ingest
