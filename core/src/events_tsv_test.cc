#include "regard/core/events_tsv.h"

#include <gtest/gtest.h>

#include <cmath>

#include "regard/testing/support.h"

namespace regard {
namespace {

// `n` events of every kind, as a detector leaves them: odd nanoseconds, blinks without a
// direction, one eye missing in every third, a head pose in every other.
std::vector<ViewingEvent> SomeEvents(int n) {
  std::vector<ViewingEvent> out;
  for (int i = 0; i < n; ++i) {
    ViewingEvent e;
    e.type = static_cast<EventKind>(i % kNumEventKinds);
    e.start = FromSeconds(0.137 * i) + 7 * i + 1;
    e.duration = FromSeconds(0.05 + 0.0013 * i) + 3;
    e.first_sample = 34 * i, e.last_sample = 34 * i + 12 + i % 5;
    if (e.type != EventKind::kBlink) {
      e.direction = glm::normalize(Vec3d(0.011 * i, -0.02 + 0.001 * i, -1));
      e.dispersion_deg = 0.3 + 0.0107 * i;
    }
    for (std::size_t eye = 0; eye < 2; ++eye)
      if (i % 3 != 0 || eye == 0) {
        e.eye_origin[eye] = Vec3d(eye ? 0.0315 : -0.0315, 0.001 * i, 0.0);
        e.eye_direction[eye] = glm::normalize(Vec3d(0.01 * i, 0.1, eye ? -1.01 : -1.0));
      }
    if (i % 2) e.world_from_head = Rigid3d{glm::angleAxis(0.3 + 0.01 * i, Vec3d(0, 1, 0)), Vec3d(1, 1.6, -2)};
    out.push_back(e);
  }
  return out;
}

TEST(EventsTsv, RoundTripIsLossless) {
  std::vector<ViewingEvent> events = SomeEvents(40);
  events[0].point_of_regard = Vec3d(0.1, 1.2, -3.0000000000000004);
  events[0].object = "shelf\twith tab";
  events[0].uv = Vec2d(0.25, 0.125);
  events[0].local_point = Vec3d(0.01, -0.02, 0.3);
  events[0].depth_m = 2.5;
  events[0].depth_sigma_m = 0.4;
  events[0].por_status = PorStatus::kHybrid;
  events[0].trial = "TRIAL 3";
  events[0].condition = "easy";
  auto path = testing::TempDir() / "events.tsv";
  ASSERT_TRUE(WriteEventsTsv(events, 0, path).ok());
  auto back = ReadEventsTsv(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->size(), events.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    const ViewingEvent &x = events[i], &y = (*back)[i];
    EXPECT_EQ(x.type, y.type);
    EXPECT_EQ(x.start, y.start);
    EXPECT_EQ(x.duration, y.duration);
    EXPECT_EQ(x.first_sample, y.first_sample);
    EXPECT_EQ(x.last_sample, y.last_sample);
    EXPECT_EQ(std::isfinite(x.direction.x), std::isfinite(y.direction.x));
    if (std::isfinite(x.direction.x)) {
      EXPECT_EQ(x.direction, y.direction);
      EXPECT_EQ(x.dispersion_deg, y.dispersion_deg);
    }
    EXPECT_EQ(std::isfinite(x.eye_origin[1].x), std::isfinite(y.eye_origin[1].x));
    if (std::isfinite(x.eye_origin[1].x)) {
      EXPECT_EQ(x.eye_origin[1], y.eye_origin[1]);
      EXPECT_EQ(x.eye_direction[1], y.eye_direction[1]);
    }
    EXPECT_EQ(x.eye_origin[0], y.eye_origin[0]);
    ASSERT_EQ(x.world_from_head.has_value(), y.world_from_head.has_value());
    if (x.world_from_head) {
      EXPECT_EQ(x.world_from_head->rotation, y.world_from_head->rotation);
      EXPECT_EQ(x.world_from_head->translation, y.world_from_head->translation);
    }
  }
  EXPECT_EQ((*back)[0].point_of_regard->z, -3.0000000000000004);
  EXPECT_EQ((*back)[0].object, "shelf with tab");
  EXPECT_EQ((*back)[0].uv, Vec2d(0.25, 0.125));
  EXPECT_EQ((*back)[0].local_point, Vec3d(0.01, -0.02, 0.3));
  EXPECT_EQ((*back)[0].depth_m, 2.5);
  EXPECT_EQ((*back)[0].depth_sigma_m, 0.4);
  EXPECT_EQ((*back)[0].por_status, PorStatus::kHybrid);
  EXPECT_TRUE(std::isnan((*back)[1].depth_m));
  EXPECT_EQ((*back)[1].por_status, PorStatus::kNone);
  EXPECT_EQ((*back)[0].trial, "TRIAL 3");
  EXPECT_EQ((*back)[0].condition, "easy");
  EXPECT_EQ((*back)[1].trial, "");
  // onset and duration columns are seconds from the first sample.
  const std::string text = testing::ReadGunzip(path);
  EXPECT_EQ(text.substr(0, text.find('\t')), "onset");
}

TEST(EventsTsv, FilesWithoutThePointOfRegardColumnsStillRead) {
  // Files written before the uv ... por_status columns existed end after head_qz.
  auto dir = testing::TempDir();
  ViewingEvent e;
  e.object = "sign";
  ASSERT_TRUE(WriteEventsTsv({e}, 0, dir / "new.tsv").ok());
  std::string text = testing::ReadGunzip(dir / "new.tsv"), old;
  for (std::size_t b = 0; b < text.size();) {
    const std::size_t nl = text.find('\n', b);
    std::string line = text.substr(b, nl - b);
    std::size_t cut = 0;
    for (int tabs = 0; tabs < 35 && cut != std::string::npos; ++tabs)
      cut = line.find('\t', cut + (tabs ? 1 : 0));
    old += line.substr(0, cut) + "\n";
    b = nl + 1;
  }
  testing::WriteFile(dir / "old.tsv", old);
  auto r = ReadEventsTsv(dir / "old.tsv");
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->size(), 1u);
  EXPECT_EQ((*r)[0].object, "sign");
  EXPECT_TRUE(std::isnan((*r)[0].uv.x));
  // Files written before the trial and condition columns end after por_status.
  e.trial = "t1";
  e.por_status = PorStatus::kRaycast;
  ASSERT_TRUE(WriteEventsTsv({e}, 0, dir / "v3.tsv").ok());
  text = testing::ReadGunzip(dir / "v3.tsv");
  std::string v2;
  for (std::size_t b = 0; b < text.size();) {
    const std::size_t nl = text.find('\n', b);
    std::string line = text.substr(b, nl - b);
    line = line.substr(0, line.rfind('\t'));
    v2 += line.substr(0, line.rfind('\t')) + "\n";
    b = nl + 1;
  }
  testing::WriteFile(dir / "v2.tsv", v2);
  auto r2 = ReadEventsTsv(dir / "v2.tsv");
  ASSERT_TRUE(r2.ok()) << r2.status().message();
  EXPECT_EQ((*r2)[0].por_status, PorStatus::kRaycast);
  EXPECT_EQ((*r2)[0].trial, "");
}

TEST(EventsTsv, BadFilesNameTheLineAndColumn) {
  auto dir = testing::TempDir();
  auto path = dir / "e.tsv";
  ASSERT_TRUE(WriteEventsTsv({ViewingEvent{}}, 0, path).ok());
  std::string text = testing::ReadGunzip(path);
  std::string bad = text;
  bad.replace(bad.find("fixation"), 8, "fixatoin");
  testing::WriteFile(dir / "bad.tsv", bad);
  auto r = ReadEventsTsv(dir / "bad.tsv");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("bad.tsv:2: column 'trial_type': expected fixation, saccade, pso, "
                                      "pursuit or blink, got 'fixatoin'"),
            std::string::npos)
      << r.status().message();
  // A point-of-regard status that is none of regard's names is refused by name, line and column.
  ViewingEvent located;
  located.por_status = PorStatus::kBackFace;
  ASSERT_TRUE(WriteEventsTsv({located}, 0, dir / "status.tsv").ok());
  std::string status = testing::ReadGunzip(dir / "status.tsv");
  ASSERT_NE(status.find("\tback face\t"), std::string::npos);
  status.replace(status.find("\tback face\t"), 11, "\tbackface\t");
  testing::WriteFile(dir / "status.tsv", status);
  r = ReadEventsTsv(dir / "status.tsv");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(
      r.status().message().find("status.tsv:2: column 'por_status': expected n/a or one of raycast, hybrid, "
                                "vergence, no hit, back face"),
      std::string::npos)
      << r.status().message();
  EXPECT_NE(r.status().message().find("got 'backface'"), std::string::npos) << r.status().message();
  testing::WriteFile(dir / "hdr.tsv", "onset\tduration\n");
  EXPECT_NE(ReadEventsTsv(dir / "hdr.tsv")
                .status()
                .message()
                .find("hdr.tsv:1: expected the 45 regard events.tsv columns"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "e.tsv.tmp"));
}

TEST(EventsTsv, CutFilesEndInEventsOrANamedError) {
  std::vector<ViewingEvent> events = SomeEvents(60);
  auto dir = testing::TempDir();
  ASSERT_TRUE(WriteEventsTsv(events, 0, dir / "full.tsv").ok());
  const std::string text = testing::ReadGunzip(dir / "full.tsv");
  int ok = 0, errors = 0;
  for (int k = 1; k < 40; ++k) {
    testing::WriteFile(dir / "cut.tsv", text.substr(0, text.size() * static_cast<std::size_t>(k) / 40));
    auto r = ReadEventsTsv(dir / "cut.tsv");
    if (r.ok()) {
      ++ok;
      EXPECT_LE(r->size(), events.size());
    } else {
      ++errors;
      EXPECT_NE(r.status().message().find("cut.tsv"), std::string::npos) << r.status().message();
    }
  }
  EXPECT_GT(errors, 30);  // every cut inside a line is refused; only cuts at a line end read back
  EXPECT_EQ(ok + errors, 39);
}

}  // namespace
}  // namespace regard
