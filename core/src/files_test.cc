#include "regard/core/files.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "regard/testing/support.h"

namespace regard {
namespace {

namespace fs = std::filesystem;

TEST(Files, AnAtomicWriteReplacesTheFileAndLeavesNoTemporary) {
  const fs::path dir = regard::testing::TempDir();
  const fs::path f = dir / "a.txt";
  ASSERT_TRUE(WriteFileAtomically(f, "first").ok());
  ASSERT_TRUE(WriteFileAtomically(f, std::string(100'000, 'x')).ok());
  auto back = ReadWholeFile(f);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->size(), 100'000u);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(Files, AFailedWriteNamesThePathAndKeepsWhatWasThere) {
  const fs::path dir = regard::testing::TempDir();
  const fs::path f = dir / "kept.txt";
  ASSERT_TRUE(WriteFileAtomically(f, "kept").ok());
  // A folder where the file should go: the rename fails, the temporary file goes.
  fs::create_directories(dir / "folder" / "inside");
  const Status s = WriteFileAtomically(dir / "folder", "x");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message().rfind((dir / "folder").string() + ":", 0), 0u) << s.message();
  const Status missing = WriteFileAtomically(dir / "no" / "such" / "dir.txt", "x");
  EXPECT_EQ(missing.code(), StatusCode::kIoError);
  EXPECT_EQ(*ReadWholeFile(f), "kept");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2);  // kept.txt, folder
  EXPECT_EQ(ReadWholeFile(dir / "absent").status().code(), StatusCode::kNotFound);
}

TEST(Files, SafeFileNamesKeepLettersDigitsAndPunctuationThatFilesAllow) {
  EXPECT_EQ(SafeFileName("product_0_1_can.v2-x"), "product_0_1_can.v2-x");
  const std::string replaced = SafeFileName("Poster/Left side:1");
  EXPECT_EQ(replaced.substr(0, 19), "Poster_Left_side_1-");
  EXPECT_EQ(replaced.size(), 27u);
  EXPECT_NE(SafeFileName("a/b"), SafeFileName("a_b"));  // never one file for two names
  EXPECT_EQ(SafeFileName("a_b"), "a_b");
  EXPECT_EQ(SafeFileName("a/b"), SafeFileName("a/b"));
  EXPECT_EQ(SafeFileName("..").substr(0, 3), "_.-");
  EXPECT_EQ(SafeFileName("").size(), 9u);
  const std::string long_name(308, 'n');
  EXPECT_EQ(SafeFileName(long_name).size(), kMaxFileNameChars + 9);
  EXPECT_NE(SafeFileName(long_name), SafeFileName(long_name + "x"));
}

TEST(Files, OnlyRegularFilesAreReadAndNeverWaitedOn) {
  const fs::path dir = regard::testing::TempDir() / "regular";
  fs::create_directories(dir);
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  auto fifo = ReadWholeFile(dir / "fifo");  // would block in open() without O_NONBLOCK
  ASSERT_FALSE(fifo.ok());
  EXPECT_EQ(fifo.status().message(), (dir / "fifo").string() + ": is a FIFO (named pipe), expected a regular file");
  EXPECT_NE(ReadWholeFile("/dev/zero").status().message().find("/dev/zero: is a device"), std::string::npos);
  EXPECT_NE(ReadWholeFile(dir).status().message().find("is a folder"), std::string::npos);
  EXPECT_NE(CheckRegularFile(dir / "fifo").message().find("is a FIFO"), std::string::npos);
  EXPECT_EQ(CheckRegularFile(dir / "absent").code(), StatusCode::kNotFound);
  ASSERT_TRUE(WriteFileAtomically(dir / "ten", "0123456789").ok());
  EXPECT_TRUE(CheckRegularFile(dir / "ten").ok());
  EXPECT_EQ(*ReadWholeFile(dir / "ten", 10), "0123456789");
  EXPECT_NE(ReadWholeFile(dir / "ten", 9).status().message().find("10 bytes, more than the 9 bytes"),
            std::string::npos);
}

TEST(Files, ResolveInsideFollowsLinksAndDotDotsBeforeJudging) {
  const fs::path dir = fs::weakly_canonical(regard::testing::TempDir() / "inside");
  fs::create_directories(dir / "scene" / "textures");
  ASSERT_TRUE(WriteFileAtomically(dir / "secret", "x").ok());
  const std::vector<fs::path> scene{dir / "scene"};
  EXPECT_EQ(*ResolveInside(dir / "scene" / "textures" / ".." / "a.png", scene), dir / "scene" / "a.png");
  EXPECT_FALSE(ResolveInside(dir / "scene" / ".." / "secret", scene).ok());
  EXPECT_FALSE(ResolveInside(dir / "scenery", scene).ok());  // a prefix of the name is not inside
  fs::create_symlink(dir / "secret", dir / "scene" / "link");
  auto link = ResolveInside(dir / "scene" / "link", scene);
  ASSERT_FALSE(link.ok());
  EXPECT_NE(link.status().message().find("lies outside the folder " + (dir / "scene").string()), std::string::npos)
      << link.status().message();
  EXPECT_EQ(*ResolveInside(dir / "scene" / "link", {dir / "scene", dir}), dir / "secret");
}

TEST(FolderLock, OneHolderAtATimeAndNoFileLeftBehind) {
  const fs::path dir = regard::testing::TempDir();
  const fs::path file = dir / FolderLock::kFileName;
  {
    auto first = FolderLock::Acquire(dir, "regard run a.yaml");
    ASSERT_TRUE(first.ok()) << first.status().ToString();
    EXPECT_TRUE(fs::exists(file));
    auto second = FolderLock::Acquire(dir, "regard bake");
    ASSERT_FALSE(second.ok());
    EXPECT_NE(second.status().message().find(", regard run a.yaml, since "), std::string::npos)
        << second.status().message();
    FolderLock moved = std::move(*first);  // the lock travels with the object
    EXPECT_FALSE(FolderLock::Acquire(dir, "regard bake").ok());
  }
  EXPECT_FALSE(fs::exists(file));  // released: the file is gone
  // A file left by a process that was killed holds no lock: the next one takes it, and removes it.
  regard::testing::WriteFile(file, "pid 1, regard run old.yaml, since 2026-01-01 00:00:00 UTC\n");
  {
    auto again = FolderLock::Acquire(dir, "regard run b.yaml");
    ASSERT_TRUE(again.ok()) << again.status().ToString();
    auto note = ReadWholeFile(file);
    ASSERT_TRUE(note.ok());
    EXPECT_NE(note->find("regard run b.yaml"), std::string::npos) << *note;
    EXPECT_EQ(note->find("old.yaml"), std::string::npos) << *note;
  }
  EXPECT_FALSE(fs::exists(file));
}

TEST(Files, ExcerptsCutLongTextAtACharacterAndSayHowLongItWas) {
  EXPECT_EQ(Excerpt("short"), "short");
  EXPECT_EQ(Excerpt(std::string(1000, 'a'), 4), "aaaa… (1000 characters)");
  EXPECT_EQ(Excerpt("aaa\xc3\xa9" "b", 4), "aaa… (6 characters)");  // not inside the two bytes of é
}

}  // namespace
}  // namespace regard
