// Shared test support: where the real third-party data lives, temporary folders, file writers.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace regard::testing {

// The shared data folder: $REGARD_DATA_DIR, else ../shared/data beside the source tree.
// nullopt when neither exists.
std::optional<std::filesystem::path> DataDir();
// The checkout the tests were built from (its examples/, docs/, bench/data/); the one file that knows
// it is support.cc, so that no other compile depends on where the checkout lies (ccache shares them).
std::filesystem::path SourceDir();

// `relative` inside DataDir(), or nullopt (with the reason in *why) when it is absent.
std::optional<std::filesystem::path> DataFile(const std::string& relative, std::string* why);

// A fresh, empty folder for the running test, removed at exit of the process.
std::filesystem::path TempDir();

void WriteFile(const std::filesystem::path& path, std::string_view content);
void WriteGzip(const std::filesystem::path& path, std::string_view content);
std::string ReadGunzip(const std::filesystem::path& path);  // plain or gzip, whole file

}  // namespace regard::testing

// Declares `var_` as the data file, or skips the test with a message saying what is missing.
#define REGARD_DATA_OR_SKIP(var_, relative)                                   \
  std::filesystem::path var_;                                                 \
  {                                                                           \
    std::string regard_why_;                                                  \
    auto regard_found_ = ::regard::testing::DataFile(relative, &regard_why_); \
    if (!regard_found_) GTEST_SKIP() << regard_why_;                          \
    var_ = *regard_found_;                                                    \
  }
