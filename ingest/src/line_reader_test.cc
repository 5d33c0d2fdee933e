#include "regard/ingest/line_reader.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "regard/testing/support.h"

namespace regard::ingest {
namespace {

std::vector<std::string> AllLines(LineReader& in) {
  std::vector<std::string> out;
  std::string_view l;
  while (in.Next(&l)) out.emplace_back(l);
  return out;
}

TEST(LineReader, SplitsLfAndCrLfAndKeepsAnUnterminatedLastLine) {
  LineReader in = LineReader::FromMemory("a,b\r\nc\n\nd", "mem");
  auto lines = AllLines(in);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "a,b");
  EXPECT_EQ(lines[1], "c");
  EXPECT_EQ(lines[2], "");
  EXPECT_EQ(lines[3], "d");
  EXPECT_TRUE(in.last_line_unterminated());
  EXPECT_EQ(in.line_number(), 4);
  EXPECT_TRUE(in.status().ok());
}

TEST(LineReader, LinesLongerThanTheBufferArriveWhole) {
  std::string big(3 * 1024 * 1024 + 7, 'x');
  std::string data = "first\n" + big + "\nlast\n";
  LineReader in = LineReader::FromMemory(data, "mem");
  auto lines = AllLines(in);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1].size(), big.size());
  EXPECT_EQ(lines[2], "last");
  EXPECT_FALSE(in.last_line_unterminated());
  EXPECT_EQ(in.bytes_read(), static_cast<std::int64_t>(data.size()));
}

TEST(LineReader, RefusesALineLongerThan256MiB) {
  const std::string data(std::size_t{300} << 20, 'x');  // 300 MiB without a line ending
  LineReader in = LineReader::FromMemory(data, "blob.bin");
  std::string_view l;
  EXPECT_FALSE(in.Next(&l));
  EXPECT_EQ(in.status().message(),
            "blob.bin:1: a line longer than 256 MiB (expected a text log; is this a binary file?)");
}

TEST(LineReader, ReadsGzipAndPlainFilesAlikeByContent) {
  auto dir = testing::TempDir();
  std::string text;
  for (int i = 0; i < 100000; ++i) text += std::to_string(i) + "\n";
  testing::WriteFile(dir / "plain.txt", text);
  testing::WriteGzip(dir / "packed.bin", text);  // no .gz suffix: detected by its magic bytes
  for (const char* name : {"plain.txt", "packed.bin"}) {
    auto in = LineReader::Open(dir / name);
    ASSERT_TRUE(in.ok()) << in.status().ToString();
    auto lines = AllLines(*in);
    ASSERT_EQ(lines.size(), 100000u) << name;
    EXPECT_EQ(lines[99999], "99999");
    EXPECT_TRUE(in->status().ok());
  }
}

TEST(LineReader, TruncatedGzipIsAnErrorNamingTheFileAfterTheLinesBeforeIt) {
  auto dir = testing::TempDir();
  std::string text;
  for (int i = 0; i < 200000; ++i) text += "line " + std::to_string(i) + " with some padding text\n";
  testing::WriteGzip(dir / "full.gz", text);
  std::string packed = testing::ReadGunzip(dir / "full.gz");  // sanity: round trip
  ASSERT_EQ(packed, text);
  // Cut the compressed file in half.
  std::FILE* f = std::fopen((dir / "full.gz").c_str(), "rb");
  std::string bytes(1 << 22, '\0');
  bytes.resize(std::fread(bytes.data(), 1, bytes.size(), f));
  std::fclose(f);
  testing::WriteFile(dir / "cut.gz", std::string_view(bytes).substr(0, bytes.size() / 2));
  auto in = LineReader::Open(dir / "cut.gz");
  ASSERT_TRUE(in.ok());
  std::int64_t n = 0;
  std::string_view l;
  while (in->Next(&l)) ++n;
  EXPECT_GT(n, 1000);
  EXPECT_LT(n, 200000);
  ASSERT_FALSE(in->status().ok());
  EXPECT_NE(in->status().message().find("cut.gz"), std::string::npos) << in->status().message();
}

TEST(LineReader, MissingFileAndFolderAreClearErrors) {
  auto missing = LineReader::Open("/nonexistent/gaze.csv");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("/nonexistent/gaze.csv"), std::string::npos);
  auto folder = LineReader::Open(testing::TempDir());
  EXPECT_EQ(folder.status().code(), StatusCode::kInvalidArgument);
}

TEST(LineReader, PeekDoesNotConsume) {
  LineReader in = LineReader::FromMemory("header\nrow\n", "mem");
  EXPECT_EQ(in.Peek(3), "hea");
  EXPECT_EQ(in.Peek(100), "header\nrow\n");
  auto lines = AllLines(in);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "header");
}

TEST(LineReader, ReportsProgressEvery65536LinesAndDropsAByteOrderMark) {
  std::string text = "\xEF\xBB\xBFheader\n";
  for (int i = 0; i < 200000; ++i) text += "row\n";  // 4 bytes a line
  LineReader in = LineReader::FromMemory(text, "mem");
  std::vector<std::pair<std::int64_t, std::int64_t>> calls;
  in.SetProgress([&](std::int64_t read, std::int64_t expected) { calls.emplace_back(read, expected); });
  auto lines = AllLines(in);
  ASSERT_EQ(lines.size(), 200001u);
  EXPECT_EQ(lines[0], "header");
  ASSERT_EQ(calls.size(), 3u);  // after lines 65,536, 131,072 and 196,608
  const auto total = static_cast<std::int64_t>(text.size());
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(calls[k].first, 10 + 4 * (65536 * static_cast<std::int64_t>(k + 1) - 1)) << k;
    EXPECT_EQ(calls[k].second, total);
  }
}

}  // namespace
}  // namespace regard::ingest
