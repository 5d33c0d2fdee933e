// EyeLink ASC reader on real recordings (../shared/data/eyelink, pymovements-test-files) and on
// crafted layouts (remote mode, velocity and resolution columns).
#include <gtest/gtest.h>

#include "regard/core/segments.h"

#include "regard/ingest/ingest.h"
#include "regard/testing/support.h"

namespace regard::ingest {
namespace {

struct Counts {
  std::int64_t fix = 0, sacc = 0, blink = 0, msg = 0, blocks = 0;
};
Counts Count(const Recording& r) {
  Counts c;
  for (const VendorEvent& e : r.events) {
    c.fix += e.kind == EventKind::kFixation;
    c.sacc += e.kind == EventKind::kSaccade;
    c.blink += e.kind == EventKind::kBlink;
  }
  for (const Marker& m : r.markers) {
    c.msg += m.kind == "message";
    c.blocks += m.kind == "block_start";
  }
  return c;
}

// The trials of an EyeLink recording from its own messages: TRIALID <n> ... TRIAL_RESULT <r>.
TEST(EyeLinkReader, Mono500TrialsFromItsMessages) {
  REGARD_DATA_OR_SKIP(path, "eyelink/mono500.asc.gz");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  std::vector<std::string> warnings;
  auto trials = SegmentsFromMarkers(rec->markers, {"^TRIALID (\\S+)", "^TRIAL_RESULT", "", "message"},
                                    rec->samples.time().back(), &warnings);
  ASSERT_TRUE(trials.ok()) << trials.status().ToString();
  ASSERT_EQ(trials->size(), 4u);
  EXPECT_TRUE(warnings.empty());
  const Timestamp ms = kNanosecondsPerMillisecond;
  // MSG 7196664 TRIALID 0 ... MSG 7197861 TRIAL_RESULT 0; MSG 7204481 TRIALID 3 ... 7205442.
  EXPECT_EQ((*trials)[0].trial, "0");
  EXPECT_EQ((*trials)[0].start, 7196664 * ms);
  EXPECT_EQ((*trials)[0].end, 7197861 * ms);
  EXPECT_EQ((*trials)[3].trial, "3");
  EXPECT_EQ((*trials)[3].start, 7204481 * ms);
  EXPECT_EQ((*trials)[3].end, 7205442 * ms);
  EXPECT_EQ(CheckSegments(*trials), "");
  // Every sample lies in a trial (the recording blocks sit inside them).
  for (Timestamp t : rec->samples.time()) ASSERT_GE(SegmentAt(*trials, t), 0) << t;
}

TEST(EyeLinkReader, Mono500EventsReproducedExactly) {
  REGARD_DATA_OR_SKIP(path, "eyelink/mono500.asc.gz");
  ASSERT_EQ(DetectFormat(path).value(), "eyelink-asc");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->samples.size(), 1834u);
  Counts c = Count(*rec);
  EXPECT_EQ(c.fix, 12);
  EXPECT_EQ(c.sacc, 8);
  EXPECT_EQ(c.msg, 151);
  EXPECT_EQ(c.blocks, 4);
  EXPECT_EQ(rec->info.declared_rate_hz, 500.0);
  EXPECT_TRUE(rec->samples.has(Eye::kLeft));
  EXPECT_FALSE(rec->samples.has(Eye::kRight));
  // Monocular screen samples keep time, status, 2D position, pupil — and a direction, here from the
  // tracker's own angular resolution (RES on the END lines).
  EXPECT_EQ(rec->samples.eye(Eye::kLeft).fields, field::kPlane | field::kPupil | field::kDirection);
  EXPECT_EQ(rec->info.pupil_unit, "area (arbitrary units)");
  // EFIX L   7196724	7197122	400	  515.1	  396.3	   1050
  const VendorEvent& f = rec->events[0];
  EXPECT_EQ(f.kind, EventKind::kFixation);
  EXPECT_EQ(f.eye, Eye::kLeft);
  EXPECT_EQ(f.start, 7196724 * kNanosecondsPerMillisecond);
  EXPECT_EQ(f.end, 7197122 * kNanosecondsPerMillisecond);
  EXPECT_EQ(f.duration_ms, 400);
  EXPECT_EQ(f.position.x, 515.1);
  EXPECT_EQ(f.position.y, 396.3);
  EXPECT_EQ(f.pupil, 1050);
  // ESACC L  7197124	7197134	12	  513.8	  395.9	  509.2	  380.4	   0.46	     57
  const VendorEvent& s = rec->events[1];
  EXPECT_EQ(s.kind, EventKind::kSaccade);
  EXPECT_EQ(s.end_position.y, 380.4);
  EXPECT_EQ(s.amplitude_deg, 0.46);
  EXPECT_EQ(s.peak_velocity_deg_s, 57);
  // First sample: 7196720  512.8  394.5  1063.0
  const GazeSample& g = rec->samples.front();
  EXPECT_EQ(g.time, 7196720 * kNanosecondsPerMillisecond);
  EXPECT_FLOAT_EQ(g.eye(Eye::kLeft).plane.x, 512.8f);
  EXPECT_FLOAT_EQ(g.eye(Eye::kLeft).pupil, 1063.0f);
  // RES x over the four blocks: 35.24, 35.20, 35.19, 35.19 px/deg; 0.8 px right of the centre
  // (DISPLAY_COORDS 0 0 1023 767: centre x = 512) is 0.8 / 35.205 degrees; 10.5 px below it, down.
  const Vec3f d = g.eye(Eye::kLeft).direction;
  EXPECT_NEAR(RadToDeg(std::atan2(d.x, -d.z)), 0.8 / ((35.24 + 35.20 + 35.19 + 35.19) / 4), 1e-5);
  EXPECT_NEAR(RadToDeg(std::atan2(d.y, -d.z)), -10.5 / ((35.17 + 35.15 + 35.15 + 35.14) / 4), 1e-4);
  EXPECT_EQ(rec->info.warnings.size(), 0u);  // pauses between blocks are no clock jumps
}

TEST(EyeLinkReader, Bino1000AndTheFullSession) {
  REGARD_DATA_OR_SKIP(bino, "eyelink/bino1000.asc.gz");
  auto rec = ReadRecording(bino);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->samples.size(), 3467u);
  Counts c = Count(*rec);
  EXPECT_EQ(c.fix, 24);
  EXPECT_EQ(c.sacc, 16);
  EXPECT_EQ(c.msg, 196);
  EXPECT_TRUE(rec->samples.has(Eye::kLeft) && rec->samples.has(Eye::kRight));
  const GazeSample& g = rec->samples.front();  // 7427362  502.3 411.1 1103.0  512.8 395.9 1094.0
  EXPECT_FLOAT_EQ(g.eye(Eye::kRight).plane.x, 512.8f);
  EXPECT_FLOAT_EQ(g.eye(Eye::kRight).pupil, 1094.0f);
  std::int64_t right_fix = 0;
  for (const VendorEvent& e : rec->events)
    right_fix += e.kind == EventKind::kFixation && e.eye == Eye::kRight;
  EXPECT_EQ(right_fix, 12);

  REGARD_DATA_OR_SKIP(session, "eyelink/data1.asc.gz");
  auto full = ReadRecording(session);
  ASSERT_TRUE(full.ok()) << full.status().ToString();
  EXPECT_EQ(full->samples.size(), 92740u);
  Counts d = Count(*full);
  EXPECT_EQ(d.fix, 76);
  EXPECT_EQ(d.sacc, 58);
  EXPECT_EQ(d.blink, 1);
  EXPECT_EQ(d.msg, 3324);
  EXPECT_EQ(d.blocks, 20);
  // No DISPLAY_COORDS here, only "GAZE_COORDS 0.00 0.00 1024.00 768.00", and RES on 20 END lines.
  ASSERT_TRUE(full->info.screen.has_value());
  EXPECT_EQ(full->info.screen->width_px, 1024);
  EXPECT_NE(full->info.conversions.back().find("RES (36.67 x"), std::string::npos)
      << full->info.conversions.back();
  // EBLINK R 1073052 1073096 45: right-eye samples inside it are blinks, not mere loss.
  std::int64_t blink = 0;
  for (const GazeSample& s : full->samples) blink += s.eye(Eye::kRight).status == SampleStatus::kBlink;
  EXPECT_GT(blink, 0);
  EXPECT_LE(blink, 45);
}

TEST(EyeLinkReader, TwoKilohertzFractionalTimesAndInputColumn) {
  REGARD_DATA_OR_SKIP(path, "pymovements-test-files/eyelink_monocular_2khz_example.asc");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->samples.size(), 16u);
  EXPECT_EQ(rec->info.declared_rate_hz, 2000.0);
  EXPECT_EQ(rec->samples[0].time, 2154556500000);                  // 2154556.5 ms
  EXPECT_FLOAT_EQ(rec->samples[0].eye(Eye::kLeft).pupil, 778.0f);  // the INPUT column is not the pupil
}

TEST(EyeLinkReader, BlinksMarkTheirMissingSamples) {
  REGARD_DATA_OR_SKIP(path, "pymovements-test-files/eyelink_monocular_no_dummy_example.asc");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->samples.size(), 297u);
  EXPECT_EQ(Count(*rec).blink, 2);
  std::int64_t blink = 0, loss = 0;
  for (const GazeSample& s : rec->samples) {
    blink += s.eye(Eye::kLeft).status == SampleStatus::kBlink;
    loss += s.eye(Eye::kLeft).status == SampleStatus::kLoss;
  }
  // Every '.' sample of this file lies inside one of its two EBLINKs (e.g. 643199..647801).
  EXPECT_GT(blink, 0);
  EXPECT_EQ(loss, 1);  // 643197 precedes the first SBLINK
}

TEST(EyeLinkReader, BlinksAreMarkedAlsoWhenTimeStepsBack) {
  const std::string head =
      "** CONVERTED FROM x.edf\nSTART\t10 \tLEFT\tSAMPLES\tEVENTS\nSAMPLES\tGAZE\tLEFT\tRATE\t500.00\n";
  const std::string body =
      "10\t1.0\t2.0\t900.0\t...\n12\t.\t.\t0.0\t...\n14\t.\t.\t0.0\t...\n"
      "13\t.\t.\t0.0\t...\n16\t.\t.\t0.0\t...\nEBLINK L 12\t14\t4\n";
  for (bool backwards : {false, true}) {
    std::string b = body;
    if (!backwards) b.replace(b.find("13\t"), 2, "15");
    auto rec = ReadRecordingFromMemory(head + b, "s.asc");
    ASSERT_TRUE(rec.ok()) << rec.status().ToString();
    std::vector<SampleStatus> st = rec->samples.eye(Eye::kLeft).status;
    EXPECT_EQ(st[0], SampleStatus::kValid);
    EXPECT_EQ(st[1], SampleStatus::kBlink);
    EXPECT_EQ(st[2], SampleStatus::kBlink);
    EXPECT_EQ(st[3], backwards ? SampleStatus::kBlink : SampleStatus::kLoss);  // 13 is inside, 15 is not
    EXPECT_EQ(st[4], SampleStatus::kLoss);
  }
}

TEST(EyeLinkReader, ScreenGeometryGivesDirections) {
  REGARD_DATA_OR_SKIP(path, "eyelink/mono500.asc.gz");
  IngestOptions o;
  o.screen = ScreenGeometry{0.38, 0.30, 1024, 768, 0.67};
  auto rec = ReadRecording(path, o);
  ASSERT_TRUE(rec.ok());
  const EyeSample e = rec->samples.front().eye(Eye::kLeft);
  const Vec3f expect = ScreenPixelToDirection(*o.screen, Vec2f(512.8f, 394.5f));
  EXPECT_FLOAT_EQ(e.direction.x, expect.x);
  EXPECT_FLOAT_EQ(e.direction.y, expect.y);
}

TEST(EyeLinkReader, VelocityResolutionAndRemoteColumns) {
  const std::string asc =
      "** CONVERTED FROM test.edf\n"
      "START\t100 \tLEFT\tRIGHT\tSAMPLES\tEVENTS\n"
      "SAMPLES\tGAZE\tLEFT\tRIGHT\tVEL\tRES\tRATE\t 500.00\tTRACKING\tCR\tFILTER\t2\n"
      "100\t 10.0\t 20.0\t 900.0\t 11.0\t 21.0\t 950.0\t 1.0\t 2.0\t 3.0\t 4.0\t 35.1\t 35.2\t.....\n"
      "102\t   .\t   .\t    0.0\t 12.0\t 22.0\t 951.0\t 1.0\t 2.0\t 3.0\t 4.0\t 35.1\t 35.2\tI....\n"
      "END\t104 \tSAMPLES\tEVENTS\tRES\t 35.2\t 35.1\n"
      "START\t200 \tLEFT\tSAMPLES\tEVENTS\n"
      "SAMPLES\tGAZE\tLEFT\tHTARGET\tRATE\t 500.00\tTRACKING\tCR\tFILTER\t2\n"
      "200\t 30.0\t 40.0\t 800.0\t.....\t 5429\t 4758\t 632.7\t.............\n";
  auto rec = ReadRecordingFromMemory(asc, "crafted.asc");
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  ASSERT_EQ(rec->samples.size(), 3u);
  EXPECT_FLOAT_EQ(rec->samples[0].eye(Eye::kRight).plane.x, 11.0f);
  EXPECT_FLOAT_EQ(rec->samples[0].eye(Eye::kRight).pupil, 950.0f);
  EXPECT_EQ(rec->samples[1].eye(Eye::kLeft).status, SampleStatus::kLoss);
  EXPECT_TRUE(rec->samples[1].eye(Eye::kRight).valid());
  EXPECT_FLOAT_EQ(rec->samples[2].eye(Eye::kLeft).plane.y, 40.0f);
  EXPECT_EQ(rec->samples[2].eye(Eye::kRight).status, SampleStatus::kNotRecorded);
}

}  // namespace
}  // namespace regard::ingest
