#include "regard/core/files.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include <atomic>
#include <cctype>
#include <fstream>
#include <sstream>

#include "regard/core/hash.h"

namespace regard {

Status WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path tmp =
      path.string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) return IoError(path.string() + ": cannot write (" + tmp.string() + ")");
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.close();
    if (!f) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      return IoError(path.string() + ": write failed (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    return IoError(path.string() + ": cannot rename the finished file into place: " + ec.message());
  }
  return OkStatus();
}

namespace {

const char* KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string Bytes(std::uint64_t n) { return std::to_string(n) + " bytes"; }

}  // namespace

Status CheckRegularFile(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    return NotFound(path.string() + ": " + (errno == ENOENT ? "no such file" : std::strerror(errno)));
  if (!S_ISREG(st.st_mode))
    return InvalidArgument(path.string() + ": is " + KindOf(st.st_mode) + ", expected a regular file");
  return OkStatus();
}

Result<std::string> ReadWholeFile(const std::filesystem::path& path, std::uint64_t max_bytes) {
  // O_NONBLOCK: opening a FIFO with no writer returns at once (and is then refused) instead of
  // waiting for one.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    return NotFound(path.string() + ": cannot open (" + (errno == ENOENT ? "no such file" : std::strerror(errno)) +
                    ")");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) return IoError(path.string() + ": cannot stat: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    return InvalidArgument(path.string() + ": is " + KindOf(st.st_mode) + ", expected a regular file");
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > max_bytes)
    return InvalidArgument(path.string() + ": " + Bytes(size) + ", more than the " + Bytes(max_bytes) +
                           " this file may hold");
  std::string out(size, '\0');
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = ::read(fd, out.data() + done, out.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return IoError(path.string() + ": read failed: " + std::strerror(errno));
    if (n == 0) break;  // shrank while read
    done += static_cast<std::size_t>(n);
  }
  out.resize(done);
  return out;
}

Result<std::filesystem::path> ResolveInside(const std::filesystem::path& path,
                                            const std::vector<std::filesystem::path>& folders) {
  std::error_code ec;
  const std::filesystem::path resolved = std::filesystem::weakly_canonical(std::filesystem::absolute(path), ec);
  if (ec) return IoError(path.string() + ": cannot resolve: " + ec.message());
  for (const std::filesystem::path& f : folders) {
    const std::filesystem::path root = std::filesystem::weakly_canonical(std::filesystem::absolute(f), ec);
    if (ec) continue;
    auto r = root.begin(), p = resolved.begin();
    for (; r != root.end() && p != resolved.end() && *r == *p; ++r, ++p) {
    }
    if (r == root.end() || (std::next(r) == root.end() && r->empty())) return resolved;
  }
  return InvalidArgument(path.string() + ": lies outside " +
                         (folders.empty() ? std::string("every allowed folder")
                                          : "the folder " + folders.front().string() +
                                                (folders.size() > 1 ? " and the other allowed folders" : "")) +
                         " (resolved to " + resolved.string() + "); files are read only from inside it");
}

std::string ExactText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string Excerpt(std::string_view text, std::size_t max_chars) {
  if (text.size() <= max_chars) return std::string(text);
  std::size_t cut = max_chars;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // UTF-8 boundary
  return std::string(text.substr(0, cut)) + "… (" + std::to_string(text.size()) + " characters)";
}

Result<FolderLock> FolderLock::Acquire(const std::filesystem::path& folder, const std::string& what) {
  const std::filesystem::path file = folder / kFileName;
  int fd = -1, lock_error = 0;
  // A holder removes the file as it lets go: a file opened just before that is no lock any more,
  // so the lock counts only if the file locked is still the one at the path.
  for (int attempt = 0;; ++attempt) {
    fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0) return IoError(file.string() + ": cannot open the lock file: " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      lock_error = errno;
      break;
    }
    struct stat locked {}, at_path {};
    if (::fstat(fd, &locked) == 0 && ::stat(file.c_str(), &at_path) == 0 && locked.st_ino == at_path.st_ino &&
        locked.st_dev == at_path.st_dev)
      break;
    ::close(fd);
    if (attempt == 100) return IoError(file.string() + ": the lock file keeps being replaced");
  }
  if (lock_error != 0) {
    const int err = lock_error;
    std::string holder(512, '\0');
    const ssize_t n = ::pread(fd, holder.data(), holder.size(), 0);
    holder.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == '\0')) holder.pop_back();
    ::close(fd);
    if (err != EWOULDBLOCK) return IoError(file.string() + ": cannot lock: " + std::strerror(err));
    return Status(StatusCode::kIoError,
                  folder.string() + ": another regard process is writing into this folder (" +
                      (holder.empty() ? std::string("it has not said which yet") : Excerpt(holder, 200)) +
                      "); wait for it to finish, or write elsewhere");
  }
  const std::time_t now = std::time(nullptr);
  char when[32] = "";
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  const std::string me = "pid " + std::to_string(::getpid()) + ", " + what + ", since " + when + "\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, me.data(), me.size(), 0) < 0) {
    // The lock holds without its note; a second process then says less about who holds it.
  }
  return FolderLock(fd, file);
}

void FolderLock::Release() {
  if (fd_ < 0) return;
  ::unlink(file_.c_str());  // while still held, so that no one else's lock file goes
  ::close(fd_);             // closing the last descriptor releases the flock
  fd_ = -1;
}

FolderLock& FolderLock::operator=(FolderLock&& o) noexcept {
  if (this != &o) {
    Release();
    fd_ = o.fd_;
    file_ = std::move(o.file_);
    o.fd_ = -1;
  }
  return *this;
}

FolderLock::~FolderLock() { Release(); }

std::string SafeFileName(std::string name) {
  const std::string original = name;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  if (!name.empty() && name.front() == '.') name.front() = '_';
  if (name == original && name.size() <= kMaxFileNameChars && !name.empty()) return name;
  if (name.size() > kMaxFileNameChars) name.resize(kMaxFileNameChars);
  Hasher h;
  h.Add(original);
  return name + "-" + h.Hex().substr(0, 8);
}

}  // namespace regard
