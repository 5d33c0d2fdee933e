#include "regard/testing/support.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

namespace regard::testing {

namespace fs = std::filesystem;

#if defined(__SANITIZE_ADDRESS__)
namespace {
// The sanitizer build's leak check at the end of the tests, while every thread is alive and idle: at
// the process's exit, worker pools (TBB's, under OpenCV) shut down while LeakSanitizer stops the
// world to scan them, and its tracer now and then crashes there (google/sanitizers#1353). No check
// runs at exit after this one.
class LeakCheckAtTheEnd : public ::testing::Environment {
  void TearDown() override { __lsan_do_leak_check(); }
};
[[maybe_unused]] ::testing::Environment* const kLeakCheck =
    ::testing::AddGlobalTestEnvironment(new LeakCheckAtTheEnd);
}  // namespace
#endif

fs::path SourceDir() { return fs::path(REGARD_SOURCE_DIR); }

std::optional<fs::path> DataDir() {
  if (const char* env = std::getenv("REGARD_DATA_DIR"); env && *env) {
    if (fs::is_directory(env)) return fs::path(env);
    return std::nullopt;
  }
  fs::path p = fs::path(REGARD_SOURCE_DIR) / ".." / "shared" / "data";
  if (fs::is_directory(p)) return fs::weakly_canonical(p);
  return std::nullopt;
}

std::optional<fs::path> DataFile(const std::string& relative, std::string* why) {
  auto dir = DataDir();
  if (!dir) {
    *why = "shared data folder not found (set REGARD_DATA_DIR or lay ../shared/data beside the source)";
    return std::nullopt;
  }
  fs::path p = *dir / relative;
  if (!fs::exists(p)) {
    *why = "data file absent: " + p.string();
    return std::nullopt;
  }
  return p;
}

namespace {
struct TempRoot {
  fs::path root;
  TempRoot() {
    std::string tmpl = (fs::temp_directory_path() / "regard-test-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    root = tmpl;
  }
  ~TempRoot() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};
}  // namespace

fs::path TempDir() {
  static TempRoot root;
  static std::atomic<int> counter{0};
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
  for (char& c : name)
    if (c == '/') c = '_';
  fs::path p = root.root / (name + "-" + std::to_string(counter++));
  fs::create_directories(p);
  return p;
}

void WriteFile(const fs::path& path, std::string_view content) {
  std::ofstream out(path, std::ios::binary);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void WriteGzip(const fs::path& path, std::string_view content) {
  gzFile f = gzopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + path.string());
  gzwrite(f, content.data(), static_cast<unsigned>(content.size()));
  gzclose(f);
}

std::string ReadGunzip(const fs::path& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot read " + path.string());
  std::string out;
  char buf[1 << 16];
  int n;
  while ((n = gzread(f, buf, sizeof buf)) > 0) out.append(buf, static_cast<size_t>(n));
  gzclose(f);
  return out;
}

}  // namespace regard::testing
