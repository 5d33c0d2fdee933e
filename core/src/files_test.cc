#include "regard/core/files.h"

#include <gtest/gtest.h>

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
  EXPECT_EQ(SafeFileName("Poster/Left side:1"), "Poster_Left_side_1");
}

}  // namespace
}  // namespace regard
