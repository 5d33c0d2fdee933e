#include "regard/core/hash.h"

#include <gtest/gtest.h>

#include <fstream>

#include "regard/testing/support.h"

namespace regard {
namespace {

TEST(Hasher, MatchesXxh3OfTheEmptyInputAndStreamsLikeOneBuffer) {
  // XXH3-64 of no bytes is 0x2D06800538D394C2 (the reference value of the xxHash project).
  EXPECT_EQ(Hasher().Value(), 0x2D06800538D394C2ull);
  EXPECT_EQ(Hasher().Hex(), "2d06800538d394c2");
  Hasher a, b;
  a.Add("scene.glb").Add("events.tsv");
  b.Add("scene.glbevents.tsv");
  EXPECT_EQ(a.Value(), b.Value());
  Hasher c;
  c.Add("scene.glbevents.tsw");
  EXPECT_NE(a.Value(), c.Value());
}

TEST(Hasher, AFileHashesAsItsBytesAndAMissingFileIsAnError) {
  const auto path = testing::TempDir() / "hash_me.txt";
  std::string bytes(3'000'000, 'x');  // more than one 1 MiB read
  bytes[2'500'000] = 'y';
  std::ofstream(path, std::ios::binary) << bytes;
  Hasher f, m;
  ASSERT_TRUE(f.AddFile(path).ok());
  m.Add(bytes);
  EXPECT_EQ(f.Value(), m.Value());
  Hasher missing;
  const Status s = missing.AddFile(testing::TempDir() / "no_such_file");
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no_such_file"), std::string::npos);
}

}  // namespace
}  // namespace regard
