// Scene video readers: each layout's frame times, written here with the video beside them (the shared
// recordings carry no scene video), and the Tobii Glasses 2 video clock from a real livedata file.
#include "regard/tracking/scene_video.h"

#include <gtest/gtest.h>

#include <cstring>
#include <opencv2/videoio.hpp>

#include "npy.h"
#include "regard/testing/support.h"

namespace regard::tracking {
namespace {

namespace fs = std::filesystem;

// A 64 × 48 video of `frames` frames at 30 frames/s, frame i a flat grey of 20 · i.
void WriteVideo(const fs::path& path, int frames) {
  cv::VideoWriter w(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30,
                    cv::Size(64, 48), false);
  ASSERT_TRUE(w.isOpened()) << path;
  for (int i = 0; i < frames; ++i) w.write(cv::Mat(48, 64, CV_8UC1, cv::Scalar(20 * i)));
}

// A .npy of float64 values (version 1, its header padded to 64 bytes as NumPy writes it).
std::string Npy(const std::vector<double>& v, const std::string& descr = "'<f8'",
                const std::string& shape = "") {
  std::string header = "{'descr': " + descr + ", 'fortran_order': False, 'shape': (" +
                       (shape.empty() ? std::to_string(v.size()) + "," : shape) + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01', out += '\x00';
  out += static_cast<char>(header.size() & 0xff), out += static_cast<char>(header.size() >> 8);
  out += header;
  out.append(reinterpret_cast<const char*>(v.data()), 8 * v.size());
  return out;
}

std::string TimeFile(const std::vector<std::uint64_t>& ns) {
  return std::string(reinterpret_cast<const char*>(ns.data()), 8 * ns.size());
}

// Every frame of the video: (index, time, the grey of its top-left pixel).
struct Read {
  std::vector<Timestamp> times;
  std::vector<int> greys;
  Status status;
};
Read ReadAll(const SceneVideo& v) {
  Read r;
  auto reader = SceneVideoReader::Open(v);
  if (!reader.ok()) return {{}, {}, reader.status()};
  VideoFrame f;
  while (true) {
    auto more = reader->Next(&f);
    if (!more.ok()) return {r.times, r.greys, more.status()};
    if (!*more) break;
    EXPECT_EQ(f.index, r.times.size());
    EXPECT_EQ(f.image.width, 64);
    EXPECT_EQ(f.image.height, 48);
    r.times.push_back(f.time);
    r.greys.push_back(f.image.pixels[24 * f.image.stride + 32]);
  }
  return r;
}

TEST(Npy, ValuesAndEveryDeclaredLengthChecked) {
  auto ok = internal::ParseNpy(Npy({1.5, 2.25, 329367.125}), "t.npy");
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  EXPECT_EQ(*ok, (std::vector<double>{1.5, 2.25, 329367.125}));
  const std::string good = Npy({1, 2, 3});
  EXPECT_NE(internal::ParseNpy(good.substr(0, good.size() - 4), "t.npy")
                .status()
                .message()
                .find("t.npy: the shape says 3 values of 8 bytes, the file holds 20 bytes of data"),
            std::string::npos);
  EXPECT_NE(internal::ParseNpy(Npy({1, 2}, "'>f8'"), "t.npy")
                .status()
                .message()
                .find("'descr' is '>f8' (expected '<f8' or '<f4'"),
            std::string::npos);
  EXPECT_NE(internal::ParseNpy(Npy({1, 2}, "'<f8'", "1, 2"), "t.npy")
                .status()
                .message()
                .find("'shape' is (1, 2) (expected one dimension, (n,))"),
            std::string::npos);
  // A shape of 2^61 values in a small file is refused before anything is allocated.
  EXPECT_NE(internal::ParseNpy(Npy({1}, "'<f8'", "2305843009213693952,"), "t.npy")
                .status()
                .message()
                .find("the shape says 2305843009213693952 values"),
            std::string::npos);
  std::string long_header = good;
  long_header[8] = '\xff', long_header[9] = '\x7f';
  EXPECT_NE(internal::ParseNpy(long_header, "t.npy")
                .status()
                .message()
                .find("the .npy header declares 32767 bytes"),
            std::string::npos);
  EXPECT_NE(internal::ParseNpy("PK\x03\x04 zip", "t.npy").status().message().find("not a NumPy .npy file"),
            std::string::npos);
}

TEST(SceneVideo, PupilCoreFramesTakeWorldTimestampsOnPupilsClock) {
  const fs::path dir = regard::testing::TempDir();
  WriteVideo(dir / "world.mp4", 6);
  const std::vector<double> s{329367.900, 329367.933, 329367.967, 329368.000, 329368.034, 329368.067};
  regard::testing::WriteFile(dir / "world_timestamps.npy", Npy(s));
  auto v = FindSceneVideo(dir);
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_EQ(v->layout, SceneVideoLayout::kPupilCore);
  EXPECT_EQ(v->video, dir / "world.mp4");
  EXPECT_EQ(v->intrinsics_file, "");
  regard::testing::WriteFile(dir / "world.intrinsics", "x");
  EXPECT_EQ(FindSceneVideo(dir)->intrinsics_file, (dir / "world.intrinsics").string());
  // The video file named directly keeps its folder's times.
  auto by_file = FindSceneVideo(dir / "world.mp4");
  ASSERT_TRUE(by_file.ok());
  EXPECT_EQ(by_file->layout, SceneVideoLayout::kPupilCore);
  const Read r = ReadAll(*v);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.times.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(r.times[i], FromSeconds(s[i]));
    EXPECT_NEAR(r.greys[i], 20 * static_cast<int>(i), 3);  // mp4v is lossy
  }
  // Fewer times than frames: the frame past the last time is an error naming both files.
  regard::testing::WriteFile(dir / "world_timestamps.npy", Npy({s.begin(), s.begin() + 4}));
  auto short_times = FindSceneVideo(dir);
  ASSERT_TRUE(short_times.ok());
  const Read cut = ReadAll(*short_times);
  EXPECT_EQ(cut.times.size(), 4u);
  EXPECT_NE(cut.status.message().find("world.mp4: the video has more frames than the 4 times of " +
                                      (dir / "world_timestamps.npy").string()),
            std::string::npos)
      << cut.status.message();
  // Times that go backward are named by frame; so is a file named directly whose times are broken.
  regard::testing::WriteFile(dir / "world_timestamps.npy", Npy({1.0, 2.0, 1.5}));
  EXPECT_NE(FindSceneVideo(dir / "world.mp4")
                .status()
                .message()
                .find("world_timestamps.npy: frame 2's time is not after frame 1's"),
            std::string::npos);
}

TEST(SceneVideo, PupilInvisibleAndNeonTimeFiles) {
  for (const std::string name : {"PI world v1 ps1", "Neon Scene Camera v1 ps1"}) {
    const fs::path dir = regard::testing::TempDir();
    WriteVideo(dir / (name + ".mp4"), 3);
    const std::vector<std::uint64_t> ns{1636035416000000000, 1636035416033000000, 1636035416066000000};
    regard::testing::WriteFile(dir / (name + ".time"), TimeFile(ns));
    auto v = FindSceneVideo(dir);
    ASSERT_TRUE(v.ok()) << v.status().message();
    EXPECT_EQ(v->layout, name[0] == 'P' ? SceneVideoLayout::kPupilInvisible : SceneVideoLayout::kPupilNeon);
    const Read r = ReadAll(*v);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    ASSERT_EQ(r.times.size(), 3u);
    EXPECT_EQ(r.times[2], 1636035416066000000);
    regard::testing::WriteFile(dir / (name + ".time"), TimeFile(ns).substr(0, 20));
    EXPECT_NE(FindSceneVideo(dir).status().message().find(
                  ".time: 20 bytes, not a whole number of 8-byte times (the file is cut off?)"),
              std::string::npos);
    fs::remove(dir / (name + ".time"));
    EXPECT_NE(FindSceneVideo(dir).status().message().find(name + ".time: missing"), std::string::npos);
  }
}

TEST(SceneVideo, PupilCloudExportTimestampsCsv) {
  const fs::path dir = regard::testing::TempDir();
  WriteVideo(dir / "2021-11-04_14-16-56-a1b2c3d4.mp4", 3);
  regard::testing::WriteFile(
      dir / "world_timestamps.csv",
      "section id,recording id,timestamp [ns]\n"
      "s1,r1,1636035416000000000\ns1,r1,1636035416050000000\ns1,r1,1636035416100000000\n");
  auto v = FindSceneVideo(dir);
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_EQ(v->layout, SceneVideoLayout::kPupilCloud);
  ASSERT_EQ(v->frame_times.size(), 3u);
  EXPECT_EQ(v->frame_times[1], 1636035416050000000);
  regard::testing::WriteFile(
      dir / "world_timestamps.csv",
      "section id,recording id,timestamp [ns]\ns1,r1,1636035416000000000\ns1,r1,16360e9\n");
  EXPECT_NE(
      FindSceneVideo(dir).status().message().find(
          "world_timestamps.csv:3: timestamp [ns]: expected a whole number of nanoseconds, got '16360e9'"),
      std::string::npos)
      << FindSceneVideo(dir).status().message();
  WriteVideo(dir / "second.mp4", 1);
  EXPECT_NE(FindSceneVideo(dir).status().message().find("a Pupil Cloud export with 2 .mp4 files"),
            std::string::npos);
}

TEST(SceneVideo, TobiiGlasses3FramesKeepTheVideosOwnSeconds) {
  const fs::path dir = regard::testing::TempDir();
  WriteVideo(dir / "scenevideo.mp4", 4);
  auto v = FindSceneVideo(dir);
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_EQ(v->layout, SceneVideoLayout::kTobiiGlasses3);
  regard::testing::WriteFile(dir / "recording.g3", "{}");
  EXPECT_EQ(FindSceneVideo(dir)->intrinsics_file, (dir / "recording.g3").string());
  const Read r = ReadAll(*v);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.times.size(), 4u);
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(static_cast<double>(r.times[static_cast<std::size_t>(i)]), i * 1e9 / 30, 1e3);
}

constexpr const char* kG2Live =
    "tobii-glasses2-glassesviewer-demo/demo_data/projects/raoscyb/recordings/gzz7stc/segments/1/"
    "livedata.json.gz";

// The real recording's sync lines (44 with status 0 of 100): the first says video 0 is data time
// 485,478,112 µs, the next video 639,616 µs is 486,117,728 µs; all 44 lie on one line, no drift.
TEST(SceneVideo, TobiiGlasses2VideoClockFromARealRecordingsSyncLines) {
  REGARD_DATA_OR_SKIP(live, kG2Live);
  auto clock = ReadGlasses2VideoClock(live);
  ASSERT_TRUE(clock.ok()) << clock.status().message();
  EXPECT_NEAR(static_cast<double>(clock->clock_at_zero), 485478112e3, 1e3);  // within 1 µs
  EXPECT_LT(std::abs(clock->drift), 1e-9);
  EXPECT_NEAR(static_cast<double>(clock->ClockOf(FromMicroseconds(639616))), 486117728e3, 1e3);
  // A segment folder with the video beside it takes that clock for its frames.
  const fs::path seg = regard::testing::TempDir() / "rec" / "segments" / "1";
  fs::create_directories(seg);
  fs::copy_file(live, seg / "livedata.json.gz");
  WriteVideo(seg / "fullstream.mp4", 2);
  auto v = FindSceneVideo(seg.parent_path().parent_path());
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_EQ(v->layout, SceneVideoLayout::kTobiiGlasses2);
  const Read r = ReadAll(*v);
  ASSERT_EQ(r.times.size(), 2u);
  EXPECT_EQ(r.times[0], clock->clock_at_zero);
  // Without sync lines, the video cannot be put on the data clock.
  regard::testing::WriteGzip(seg / "livedata.json.gz", "{\"ts\":1,\"s\":0,\"gidx\":1,\"l\":2}\n");
  EXPECT_NE(FindSceneVideo(seg).status().message().find("no video sync line"), std::string::npos);
  regard::testing::WriteGzip(seg / "livedata.json.gz", "{\"ts\":1,\"s\":0,\"vts\":\"zero\"}\n");
  EXPECT_NE(FindSceneVideo(seg).status().message().find(
                "livedata.json.gz:1: a video sync line needs the numbers 'ts' and 'vts'"),
            std::string::npos);
}

TEST(SceneVideo, AVideoAloneAndWhatIsNotOne) {
  const fs::path dir = regard::testing::TempDir();
  WriteVideo(dir / "clip.mp4", 3);
  auto v = FindSceneVideo(dir / "clip.mp4");
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_EQ(v->layout, SceneVideoLayout::kVideoOnly);
  EXPECT_EQ(ReadAll(*v).times.size(), 3u);
  EXPECT_NE(FindSceneVideo(dir).status().message().find(": no scene video found (expected world.mp4"),
            std::string::npos);
  regard::testing::WriteFile(dir / "notes.mp4", "this is not a video\n");
  auto bad = FindSceneVideo(dir / "notes.mp4");
  ASSERT_TRUE(bad.ok());
  EXPECT_NE(
      SceneVideoReader::Open(*bad).status().message().find("notes.mp4: not a video that FFmpeg can decode"),
      std::string::npos);
  EXPECT_FALSE(FindSceneVideo(dir / "missing.mp4").ok());
}

}  // namespace
}  // namespace regard::tracking
