// Bad input for every reader: each gets a clear error naming the file, the line (or JSON line and
// key) and what was expected — and under --on-malformed skip, the rows around it are kept.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>

#include "regard/ingest/ingest.h"
#include "regard/testing/support.h"

namespace regard::ingest {
namespace {

const char* kPupilHeader =
    "gaze_timestamp,world_index,confidence,norm_pos_x,norm_pos_y,base_data,gaze_point_3d_x,gaze_point_3d_y,"
    "gaze_point_3d_z,eye_center0_3d_x,eye_center0_3d_y,eye_center0_3d_z,gaze_normal0_x,gaze_normal0_y,gaze_"
    "normal0_z,"
    "eye_center1_3d_x,eye_center1_3d_y,eye_center1_3d_z,gaze_normal1_x,gaze_normal1_y,gaze_normal1_z\n";
std::string PupilRow(double t, const char* normal_x = "0.1") {
  return std::to_string(t) + ",1,0.99,0.5,0.5," + std::to_string(t) + "-0 " + std::to_string(t) +
         "-1,0,0,500,30,0,-20," + normal_x + ",0,0.99,-30,0,-20,-0.1,0,0.99\n";
}

IngestOptions Format(const char* name) {
  IngestOptions o;
  o.format = name;
  return o;
}

std::string Error(const Result<Recording>& r) { return r.ok() ? "(no error)" : r.status().message(); }

TEST(Malformed, NonNumberNamesFileLineAndColumn) {
  const std::string csv = kPupilHeader + PupilRow(1.0) + PupilRow(1.01, "abc") + PupilRow(1.02);
  auto r = ReadRecordingFromMemory(csv, "gaze_positions.csv");
  EXPECT_EQ(Error(r),
            "gaze_positions.csv:3: column 'gaze_normal0_x': expected a number, got 'abc' "
            "(use --on-malformed skip to drop such rows and keep the rest)");
  IngestOptions skip;
  skip.on_malformed = MalformedRowPolicy::kSkip;
  auto kept = ReadRecordingFromMemory(csv, "gaze_positions.csv", skip);
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(kept->samples.size(), 2u);  // the rows before and after survive
  ASSERT_EQ(kept->info.warnings.size(), 1u);
  EXPECT_NE(kept->info.warnings[0].find("skipped 1 malformed row(s); first: gaze_positions.csv:3:"),
            std::string::npos);
}

TEST(Malformed, MissingColumnNamesIt) {
  std::string header = kPupilHeader;
  header.replace(header.find("confidence"), 10, "confidance");
  auto r = ReadRecordingFromMemory(header + PupilRow(1.0), "gaze_positions.csv", Format("pupil-core"));
  EXPECT_EQ(Error(r),
            "gaze_positions.csv:1: missing column 'confidence' (expected the header of Pupil Player "
            "gaze_positions.csv)");
}

TEST(Malformed, HeaderOnlyAndEmptyFiles) {
  EXPECT_EQ(Error(ReadRecordingFromMemory(kPupilHeader, "g.csv")),
            "g.csv: the file has a header but no data rows (expected Pupil Player gaze_positions.csv)");
  EXPECT_EQ(Error(ReadRecordingFromMemory("", "g.csv")), "g.csv: the file is empty");
  EXPECT_EQ(Error(ReadRecordingFromMemory("", "g.csv", Format("pupil-core"))),
            "g.csv: the file is empty (expected Pupil Player gaze_positions.csv)");
}

TEST(Malformed, CutOffLastLineIsReportedAndSkippable) {
  std::string row = PupilRow(1.01);
  const std::string csv = kPupilHeader + PupilRow(1.0) + row.substr(0, row.size() / 2);
  auto r = ReadRecordingFromMemory(csv, "g.csv");
  EXPECT_NE(Error(r).find("g.csv:3: the last line is cut off: expected 21 fields as in the header, got"),
            std::string::npos)
      << Error(r);
  IngestOptions skip;
  skip.on_malformed = MalformedRowPolicy::kSkip;
  auto kept = ReadRecordingFromMemory(csv, "g.csv", skip);
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(kept->samples.size(), 1u);
}

TEST(Malformed, UnknownContentSaysHowToName) {
  auto r = ReadRecordingFromMemory("foo;bar\n1;2\n", "mystery.txt");
  EXPECT_EQ(r.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(Error(r).find("mystery.txt: format not recognized from its content (first line: 'foo;bar')"),
            std::string::npos);
  auto bad_name = ReadRecordingFromMemory("x", "m", Format("tobii-g4"));
  EXPECT_NE(Error(bad_name).find("format: unknown format 'tobii-g4' (expected one of: pupil-core"),
            std::string::npos);
}

TEST(Malformed, TobiiG3BadJsonAndWrongValueTypes) {
  const std::string good = "{\"type\":\"gaze\",\"timestamp\":0.01,\"data\":{}}\n";
  auto r = ReadRecordingFromMemory(
      good + "{\"type\":\"gaze\",\"timestamp\":0.02,\"data\":{\"eyeleft\":{\"gazedirection\":[1,2]}}}\n",
      "gazedata", Format("tobii-g3"));
  EXPECT_NE(
      Error(r).find("gazedata:2: key 'data.eyeleft': key 'gazedirection': unexpected value type or length"),
      std::string::npos)
      << Error(r);
  auto not_json =
      ReadRecordingFromMemory(good + "{\"type\":\"gaze\",\"timest\n" + good, "gazedata", Format("tobii-g3"));
  EXPECT_NE(Error(not_json).find("gazedata:2: expected a JSON object"), std::string::npos) << Error(not_json);
  auto no_ts = ReadRecordingFromMemory("{\"type\":\"gaze\",\"data\":{}}\n", "gazedata", Format("tobii-g3"));
  EXPECT_NE(Error(no_ts).find("gazedata:1: key 'timestamp': must come before 'data'"), std::string::npos)
      << Error(no_ts);
}

TEST(Malformed, TobiiG2MissingEyeAndTimestamp) {
  auto r = ReadRecordingFromMemory("{\"ts\":1,\"s\":0,\"gidx\":5,\"gd\":[0,0,1]}\n", "livedata.json",
                                   Format("tobii-g2"));
  EXPECT_NE(Error(r).find("livedata.json:1: key 'eye': missing"), std::string::npos) << Error(r);
  auto no_ts =
      ReadRecordingFromMemory("{\"s\":0,\"gidx\":5,\"gp\":[0.5,0.5]}\n", "livedata.json", Format("tobii-g2"));
  EXPECT_NE(Error(no_ts).find("livedata.json:1: key 'ts': missing"), std::string::npos) << Error(no_ts);
}

TEST(Malformed, EyeLinkBadSampleAndSampleBeforeLayout) {
  const std::string head =
      "** CONVERTED FROM x.edf\nSTART\t10 \tLEFT\tSAMPLES\tEVENTS\nSAMPLES\tGAZE\tLEFT\tRATE\t500.00\n";
  auto r = ReadRecordingFromMemory(head + "10\t1.0\t2.0\t900.0\t...\n12\t1.0\tx.5\t900.0\t...\n", "s.asc");
  EXPECT_NE(Error(r).find("s.asc:5: field 3: expected a number or '.', got 'x.5'"), std::string::npos)
      << Error(r);
  auto early = ReadRecordingFromMemory("** CONVERTED\n10\t1.0\t2.0\t900.0\t...\n", "s.asc");
  EXPECT_NE(Error(early).find("s.asc:2: a sample line before any SAMPLES line"), std::string::npos)
      << Error(early);
  auto short_efix = ReadRecordingFromMemory(head + "10\t1.0\t2.0\t900.0\t...\nEFIX L 10 12\n", "s.asc");
  EXPECT_NE(Error(short_efix).find("s.asc:5: EFIX: expected an eye (L or R) and 6 values"), std::string::npos)
      << Error(short_efix);
  auto events_only = ReadRecordingFromMemory("** CONVERTED FROM x.edf\nMSG\t10 hello\n", "s.asc");
  EXPECT_NE(Error(events_only).find("no sample lines"), std::string::npos);
}

TEST(Malformed, SranipalBadTicks) {
  const std::string header =
      "time(100ns);eye_valid_L;eye_valid_R;gaze_origin_L.x(mm);gaze_origin_L.y(mm);gaze_origin_L.z(mm);gaze_"
      "direct_L.x;"
      "gaze_direct_L.y;gaze_direct_L.z;gaze_origin_R.x(mm);gaze_origin_R.y(mm);gaze_origin_R.z(mm);gaze_"
      "direct_R.x;"
      "gaze_direct_R.y;gaze_direct_R.z\n";
  auto r = ReadRecordingFromMemory(header + "12.5;31;31;30;0;0;0;0;1;-30;0;0;0;0;1\n", "vive.csv");
  EXPECT_NE(Error(r).find("vive.csv:2: column 'time(100ns)': expected integer ticks, got '12.5'"),
            std::string::npos)
      << Error(r);
  auto ok =
      ReadRecordingFromMemory(header + "638342794000115346;31;25;30;0;0;0;0;1;-30;0;0;0;0;1\n", "vive.csv");
  ASSERT_TRUE(ok.ok()) << Error(ok);
  EXPECT_TRUE(ok->samples[0].eye(Eye::kLeft).valid());
  EXPECT_EQ(ok->samples[0].eye(Eye::kRight).status, SampleStatus::kLoss);  // direction bit not set
  EXPECT_TRUE(ok->head_poses.empty());                                     // no helmet columns: no head pose
}

TEST(Malformed, TruncatedGzipOfARealFileKeepsWhatWasReadUnderSkip) {
  REGARD_DATA_OR_SKIP(path, "eyedentify3d/Tobii_Pro_Glasses_3/calibration_1/gazedata.gz");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  std::string bytes(1 << 22, '\0');
  bytes.resize(std::fread(bytes.data(), 1, bytes.size(), f));
  std::fclose(f);
  auto dir = testing::TempDir();
  std::filesystem::create_directories(dir / "cut");
  testing::WriteFile(dir / "cut" / "gazedata.gz", std::string_view(bytes).substr(0, bytes.size() / 2));
  auto r = ReadRecording(dir / "cut" / "gazedata.gz");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(Error(r).find("gazedata.gz"), std::string::npos);
  EXPECT_NE(Error(r).find("--on-malformed skip"), std::string::npos) << Error(r);
  IngestOptions skip;
  skip.on_malformed = MalformedRowPolicy::kSkip;
  auto kept = ReadRecording(dir / "cut" / "gazedata.gz", skip);
  ASSERT_TRUE(kept.ok()) << Error(kept);
  EXPECT_GT(kept->samples.size(), 1000u);
  EXPECT_LT(kept->samples.size(), 6547u);
  EXPECT_FALSE(kept->info.warnings.empty());
}

TEST(Malformed, OptionsCheckNamesTheField) {
  IngestOptions o;
  o.min_confidence = 1.5;
  EXPECT_EQ(o.Check(), "min_confidence: must be in [0, 1]");
  auto r = ReadRecordingFromMemory("x", "m", o);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

// The first `lines` lines of a real file with field `field` of line `line` replaced by `value`.
std::string WithField(const std::string& text, int lines, int line, int field, char delim, const std::string& value) {
  std::string out;
  std::size_t at = 0;
  for (int l = 1; l <= lines && at < text.size(); ++l) {
    std::size_t end = text.find('\n', at);
    std::string row = text.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (l == line) {
      std::size_t b = 0;
      for (int f = 0; f < field; ++f) b = row.find(delim, b) + 1;
      const std::size_t e = row.find(delim, b);
      row = row.substr(0, b) + value + (e == std::string::npos ? "" : row.substr(e));
    }
    out += row + "\n";
    at = end == std::string::npos ? text.size() : end + 1;
  }
  return out;
}

// NaN, ±inf, 1e308 and 2^63 are no times: each is a malformed row naming the line, in every reader
// (not "399 samples over −9223370818.94 s").
TEST(Malformed, NonFiniteAndOutOfRangeTimesAreMalformedRows) {
  const std::vector<std::string> bad = {"nan", "inf", "-inf", "1e308", "9223372036854775808"};
  for (const std::string& v : bad) {
    const std::string csv = kPupilHeader + PupilRow(1.0) + PupilRow(1.01) + PupilRow(1.02);
    auto pupil = ReadRecordingFromMemory(WithField(csv, 4, 3, 0, ',', v), "gaze_positions.csv");
    EXPECT_NE(Error(pupil).find("gaze_positions.csv:3: column 'gaze_timestamp': '" + v + "' is not a time"),
              std::string::npos)
        << v << ": " << Error(pupil);
    const std::string head =
        "** CONVERTED FROM x.edf\nSTART\t10 \tLEFT\tSAMPLES\tEVENTS\nSAMPLES\tGAZE\tLEFT\tRATE\t500.00\n";
    auto asc = ReadRecordingFromMemory(head + "10\t1.0\t2.0\t900.0\t...\n" + v + "\t1.0\t2.0\t900.0\t...\n", "s.asc");
    // (A line that starts with a letter is no sample line in an ASC file: "nan" is another record.)
    if (std::isdigit(static_cast<unsigned char>(v[0]))) {
      EXPECT_NE(Error(asc).find("s.asc:5: field 1: expected a time in milliseconds, got '" + v + "'"),
              std::string::npos)
        << v << ": " << Error(asc);
    }
    const std::string g3 = "{\"type\":\"gaze\",\"timestamp\":0.01,\"data\":{}}\n";
    if (v != "nan" && v != "inf" && v != "-inf") {  // JSON has no NaN or infinity
      auto tobii = ReadRecordingFromMemory(g3 + "{\"type\":\"gaze\",\"timestamp\":" + v + ",\"data\":{}}\n",
                                           "gazedata", Format("tobii-g3"));
      EXPECT_NE(Error(tobii).find("gazedata:2: key 'timestamp': "), std::string::npos) << v << ": " << Error(tobii);
    }
  }
  // The generic reader, with the mapping of the Andersson et al. files (time in samples).
  IngestOptions mapped;
  mapped.format = "delimited";
  mapped.mapping_file = testing::SourceDir() / "bench/data/andersson2017.format.yaml";
  auto d = ReadRecordingFromMemory("sample\tx_px\ty_px\tpupil_col3_vertical_px\tlabel\n0\t1\t2\t3\t1\n1e308\t1\t2\t3\t1\n",
                                   "a.tsv", mapped);
  EXPECT_NE(Error(d).find("a.tsv:3: column 'sample': '1e308' is not a time"), std::string::npos) << Error(d);
  REGARD_DATA_OR_SKIP(pico, "eyedentify3d/Pico_Neo_3_Pro/boxing_VR.csv");
  const std::string text = testing::ReadGunzip(pico);
  auto p = ReadRecordingFromMemory(WithField(text, 5, 3, 3, '\t', "nan"), "boxing_VR.csv", Format("pico"));
  EXPECT_NE(Error(p).find("boxing_VR.csv:3: column 'Timeline': 'nan' is not a time"), std::string::npos) << Error(p);
}

// A UTF-8 byte-order mark (Windows tools write one) before the first JSON line is not JSON's.
TEST(Malformed, AByteOrderMarkBeforeTheFirstJsonLineIsDropped) {
  const std::string bom = "\xEF\xBB\xBF";
  auto g3 = ReadRecordingFromMemory(bom + "{\"type\":\"gaze\",\"timestamp\":0.01,\"data\":{}}\n"
                                          "{\"type\":\"gaze\",\"timestamp\":0.02,\"data\":{}}\n",
                                    "gazedata", Format("tobii-g3"));
  ASSERT_TRUE(g3.ok()) << Error(g3);
  EXPECT_EQ(g3->samples.size(), 2u);
  auto g2 = ReadRecordingFromMemory(bom + "{\"ts\":1,\"s\":0,\"gidx\":5,\"gp\":[0.5,0.5]}\n"
                                          "{\"ts\":20000,\"s\":0,\"gidx\":6,\"gp\":[0.5,0.5]}\n",
                                    "livedata.json", Format("tobii-g2"));
  ASSERT_TRUE(g2.ok()) << Error(g2);
  EXPECT_EQ(g2->samples.size(), 2u);
}

// A cut inside the last field of the last line leaves a row of the right shape: EyeLink's samples
// end with their flags, so one without them is cut; elsewhere the missing line end is named.
TEST(Malformed, ACutInsideTheLastFieldIsCaughtOrNamed) {
  const std::string head =
      "** CONVERTED FROM x.edf\nSTART\t10 \tLEFT\tSAMPLES\tEVENTS\nSAMPLES\tGAZE\tLEFT\tRATE\t500.00\n";
  auto asc = ReadRecordingFromMemory(head + "10\t1.0\t2.0\t1061.0\t...\n12\t1.0\t2.0\t106", "s.asc");
  EXPECT_NE(Error(asc).find("s.asc:5: the last line is cut off: its flags field is missing"), std::string::npos)
      << Error(asc);
  auto whole = ReadRecordingFromMemory(head + "10\t1.0\t2.0\t1061.0\t...\n12\t1.0\t2.0\t1061.0\t...", "s.asc");
  EXPECT_TRUE(whole.ok()) << Error(whole);
  const std::string csv = kPupilHeader + PupilRow(1.0) + PupilRow(1.01);
  auto cut = ReadRecordingFromMemory(csv.substr(0, csv.size() - 3), "g.csv");  // "0.9" of "0.99"
  ASSERT_TRUE(cut.ok()) << Error(cut);
  ASSERT_FALSE(cut->info.warnings.empty());
  EXPECT_EQ(cut->info.warnings.back(),
            "g.csv:3: the last line has no line end: the file may have been cut off there, so its last "
            "values may be short");
}

}  // namespace
}  // namespace regard::ingest
