#include "regard/ingest/line_reader.h"

#include <zlib.h>

#include <cerrno>
#include <cstring>

#include "regard/core/files.h"

namespace regard::ingest {

struct LineReader::Source {
  gzFile gz = nullptr;      // file input (zlib reads plain files through unchanged)
  std::string_view memory;  // memory input
  std::size_t memory_pos = 0;

  ~Source() {
    if (gz) gzclose(gz);
  }
  // Reads up to n bytes; returns -1 on error with *error set.
  long Read(char* dst, std::size_t n, std::string* error) {
    if (!gz) {
      std::size_t k = std::min(n, memory.size() - memory_pos);
      std::memcpy(dst, memory.data() + memory_pos, k);
      memory_pos += k;
      return static_cast<long>(k);
    }
    int got = gzread(gz, dst, static_cast<unsigned>(std::min<std::size_t>(n, 1u << 30)));
    if (got == 0) {
      // zlib reports a gzip stream that ends early as a plain end of input with Z_BUF_ERROR set.
      int code = Z_OK;
      gzerror(gz, &code);
      if (code == Z_BUF_ERROR) {
        *error = "the gzip stream ends early (the file is truncated)";
        return -1;
      }
    }
    if (got < 0) {
      int code = 0;
      const char* msg = gzerror(gz, &code);
      *error = code == Z_ERRNO ? std::strerror(errno) : (msg ? msg : "gzip error");
      return -1;
    }
    return got;
  }
};

namespace {
constexpr std::size_t kInitialCapacity = 1 << 20;
constexpr std::size_t kMaxLine = std::size_t{256} << 20;  // no tracker writes lines this long
}  // namespace

LineReader::LineReader(std::unique_ptr<Source> source, std::string name)
    : source_(std::move(source)),
      name_(std::move(name)),
      buf_(new char[kInitialCapacity + kPadding]),
      capacity_(kInitialCapacity) {}

LineReader::LineReader(LineReader&&) noexcept = default;
LineReader& LineReader::operator=(LineReader&&) noexcept = default;
LineReader::~LineReader() = default;

Result<LineReader> LineReader::Open(const std::filesystem::path& path) {
  // A FIFO would block in open() and a device such as /dev/zero never ends: regular files only.
  REGARD_RETURN_IF_ERROR(CheckRegularFile(path));
  std::error_code ec;
  auto source = std::make_unique<Source>();
  source->gz = gzopen(path.c_str(), "rb");
  if (!source->gz) return IoError(path.string() + ": cannot open: " + std::strerror(errno));
  gzbuffer(source->gz, 1 << 18);
  const auto size = static_cast<std::int64_t>(std::filesystem::file_size(path, ec));
  LineReader reader(std::move(source), path.string());
  reader.size_hint_ = ec ? 0 : (gzdirect(reader.source_->gz) ? size : 4 * size);
  return reader;
}

LineReader LineReader::FromMemory(std::string_view data, std::string name) {
  auto source = std::make_unique<Source>();
  source->memory = data;
  LineReader reader(std::move(source), std::move(name));
  reader.size_hint_ = static_cast<std::int64_t>(data.size());
  return reader;
}

bool LineReader::Fill() {
  if (eof_) return false;
  // Move the unconsumed tail to the front; grow if a single line fills the buffer.
  std::size_t rest = end_ - begin_;
  if (begin_ > 0) {
    std::memmove(buf_.get(), buf_.get() + begin_, rest);
    begin_ = 0;
    end_ = rest;
  }
  if (end_ == capacity_) {
    if (capacity_ >= kMaxLine) {
      status_ =
          ParseError(name_ + ":" + std::to_string(line_number_ + 1) + ": a line longer than " +
                     std::to_string(kMaxLine >> 20) + " MiB (expected a text log; is this a binary file?)");
      eof_ = true;
      return false;
    }
    std::size_t cap = capacity_ * 2;
    std::unique_ptr<char[]> bigger(new char[cap + kPadding]);
    std::memcpy(bigger.get(), buf_.get(), end_);
    buf_ = std::move(bigger);
    capacity_ = cap;
  }
  std::string error;
  long got = source_->Read(buf_.get() + end_, capacity_ - end_, &error);
  if (got < 0) {
    status_ =
        IoError(name_ + ": read failed after " + std::to_string(bytes_total_ + static_cast<long>(rest)) +
                " bytes (line " + std::to_string(line_number_ + 1) + "): " + error);
    eof_ = true;
    return false;
  }
  if (got == 0) {
    eof_ = true;
    return false;
  }
  end_ += static_cast<std::size_t>(got);
  return true;
}

std::string_view LineReader::Peek(std::size_t n) {
  REGARD_CHECK(line_number_ == 0);
  while (end_ - begin_ < n && Fill()) {
  }
  return {buf_.get() + begin_, std::min(n, end_ - begin_)};
}

// A UTF-8 byte-order mark before the first line (Windows tools write one) is not part of it: the
// JSON readers would not parse it, the CSV readers would not find their first column.
void LineReader::DropByteOrderMark(std::string_view* line) const {
  if (line_number_ == 1 && line->size() >= 3 && line->compare(0, 3, "\xEF\xBB\xBF") == 0) line->remove_prefix(3);
}

bool LineReader::Next(std::string_view* line) {
  if (!status_.ok()) return false;
  std::size_t scan_from = begin_;
  for (;;) {
    const char* start = buf_.get() + begin_;
    const void* nl = std::memchr(buf_.get() + scan_from, '\n', end_ - scan_from);
    if (nl) {
      std::size_t len = static_cast<std::size_t>(static_cast<const char*>(nl) - start);
      std::size_t consumed = len + 1;
      if (len > 0 && start[len - 1] == '\r') --len;
      *line = {start, len};
      begin_ += consumed;
      bytes_total_ += static_cast<std::int64_t>(consumed);
      ++line_number_;
      unterminated_ = false;
      DropByteOrderMark(line);
      if ((line_number_ & 0xFFFF) == 0 && progress_) progress_(bytes_total_, size_hint_);
      return true;
    }
    std::size_t scanned = end_ - begin_;
    if (!Fill()) {
      if (!status_.ok()) return false;
      if (end_ == begin_) return false;
      // A last line without a line ending.
      start = buf_.get() + begin_;
      std::size_t len = end_ - begin_;
      if (len > 0 && start[len - 1] == '\r') --len;
      *line = {start, len};
      bytes_total_ += static_cast<std::int64_t>(end_ - begin_);
      begin_ = end_;
      ++line_number_;
      unterminated_ = true;
      DropByteOrderMark(line);
      return true;
    }
    scan_from = begin_ + scanned;
  }
}

}  // namespace regard::ingest
