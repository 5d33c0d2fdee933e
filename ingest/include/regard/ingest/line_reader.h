// Streaming line reader over plain or gzip-compressed files (detected by content, not by name) and
// over memory. Lines are handed out as views into an internal buffer, valid until the next call;
// the whole file is never held in memory.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "regard/core/status.h"

namespace regard::ingest {

class LineReader {
 public:
  // Opens `path` for reading; gzip is recognized by its magic bytes.
  static Result<LineReader> Open(const std::filesystem::path& path);
  // Reads lines from `data`, which must outlive the reader; `name` is used in messages.
  static LineReader FromMemory(std::string_view data, std::string name);

  LineReader(LineReader&&) noexcept;
  LineReader& operator=(LineReader&&) noexcept;
  ~LineReader();

  // The next line without its line ending ("\n" or "\r\n"), and the first without a UTF-8
  // byte-order mark. Returns false at the end of input or
  // on a read error; then status() tells which. Bytes past the view's end up to
  // kPadding are readable (for simdjson), but their content is unspecified.
  bool Next(std::string_view* line);
  // 1-based number of the line last returned by Next().
  std::int64_t line_number() const { return line_number_; }
  // Ok at a clean end of input; an error for a read failure or a truncated gzip stream.
  const Status& status() const { return status_; }
  // True if the last line returned had no line ending (the file may have been cut off).
  bool last_line_unterminated() const { return unterminated_; }
  // The file's name (or the memory source's name) for messages.
  const std::string& name() const { return name_; }
  // Up to `n` bytes from the start of the input, without consuming them (for format detection).
  // Only valid before the first Next().
  std::string_view Peek(std::size_t n);
  // Bytes consumed from the (decompressed) input so far.
  std::int64_t bytes_read() const { return bytes_total_; }
  // An estimate of the decompressed input size, for reserving memory: exact for memory and plain
  // files, 4 × the compressed size for gzip (text logs compress 4-10×, so it rarely overshoots).
  std::int64_t size_hint() const { return size_hint_; }

  static constexpr std::size_t kPadding = 64;
  // Calls `f(bytes_read(), size_hint())` every 65,536 lines.
  void SetProgress(std::function<void(std::int64_t, std::int64_t)> f) { progress_ = std::move(f); }

 private:
  struct Source;
  LineReader(std::unique_ptr<Source> source, std::string name);
  bool Fill();  // reads more input after the unconsumed bytes; false at the end
  void DropByteOrderMark(std::string_view* line) const;

  std::unique_ptr<Source> source_;
  std::string name_;
  std::unique_ptr<char[]> buf_;
  std::size_t capacity_ = 0;  // usable bytes of buf_ (kPadding more are allocated)
  std::size_t begin_ = 0, end_ = 0;
  bool eof_ = false;
  bool unterminated_ = false;
  std::int64_t line_number_ = 0;
  std::int64_t bytes_total_ = 0;
  std::int64_t size_hint_ = 0;
  Status status_;
  std::function<void(std::int64_t, std::int64_t)> progress_;
};

}  // namespace regard::ingest
