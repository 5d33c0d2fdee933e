// Small file helpers every layer's writers share: whole files written atomically (a temporary file
// beside the destination, then a rename, so an interrupted run never leaves half a file where a
// finished one is expected), and names safe for file systems.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>
#include <cstdint>

#include "regard/core/status.h"

namespace regard {

// Writes `bytes` to `path` through "<path>.tmp-<pid>-<n>" and a rename; on failure the temporary
// file is removed and the error names `path`.
Status WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes);

// The whole file; an error names it. Only a regular file is read (a FIFO, a device such as
// /dev/zero or a folder is refused with the path, never waited on or read for ever), and one larger
// than `max_bytes` is refused with its size.
Result<std::string> ReadWholeFile(const std::filesystem::path& path,
                                  std::uint64_t max_bytes = std::uint64_t{1} << 34);

// Ok if `path` names a regular file (symbolic links followed); otherwise an error naming it and
// what it is instead (missing, a folder, a FIFO, a device, a socket). Opening a FIFO would block
// and a device can be endless, so readers ask this first.
Status CheckRegularFile(const std::filesystem::path& path);

// `path` with every symbolic link and "." or ".." resolved, if it lies inside one of `folders`
// (each resolved the same way); otherwise an error naming the path and the first folder. The
// file itself need not exist (a missing one is the caller's error to name).
Result<std::filesystem::path> ResolveInside(const std::filesystem::path& path,
                                            const std::vector<std::filesystem::path>& folders);

// At most `max_chars` of `text`, cut at a character boundary and marked with "…" and the full
// length where it was cut: for quoting untrusted input in an error message.
std::string Excerpt(std::string_view text, std::size_t max_chars = 80);
// A number as text that reads back to the same double ("%.17g"), so that any two settings that
// differ have texts that differ (cache keys, provenance).
std::string ExactText(double v);

// A name safe as a file name, the same for the same name wherever it is made: every character but
// letters, digits, '-', '_' and '.' becomes '_', and so does a leading '.'. Where that changed the
// name, or it is longer than kMaxFileNameChars (then cut there), '-' and 8 hex digits of the
// name's hash follow, so that two names never share a file ("a/b" and "a_b") and none is too long
// for a file system with the suffixes regard adds (".diff.emissive.png"). Outputs keep the full
// name in their metadata.
inline constexpr std::size_t kMaxFileNameChars = 100;
std::string SafeFileName(std::string name);

// An exclusive lock on a folder that regard writes into (a study's results, a bake's or a render's
// output): flock(2) on "<folder>/.regard.lock", held while the object lives. Released, the lock file
// is removed; a process that ends otherwise (kill -9) leaves the file but not the lock (the kernel
// drops it), and the next process takes it. The file names its holder (pid, what it does, since
// when) for the message a second process gets.
class FolderLock {
 public:
  // Takes the lock without waiting; if another process holds it, an error naming the folder and
  // that process. `what` says what the holder does, e.g. "regard run study.yaml".
  static Result<FolderLock> Acquire(const std::filesystem::path& folder, const std::string& what);
  FolderLock(FolderLock&& o) noexcept : fd_(o.fd_), file_(std::move(o.file_)) { o.fd_ = -1; }
  FolderLock& operator=(FolderLock&& o) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock();

  static constexpr const char* kFileName = ".regard.lock";

 private:
  FolderLock(int fd, std::filesystem::path file) : fd_(fd), file_(std::move(file)) {}
  void Release();
  int fd_ = -1;
  std::filesystem::path file_;
};

}  // namespace regard
