// Content hashes for provenance (which inputs made an output) and caches: XXH3, 64 bits, written
// as 16 hex digits. Not for security.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "regard/core/status.h"

namespace regard {

class Hasher {
 public:
  Hasher();
  ~Hasher();
  Hasher(const Hasher&) = delete;
  Hasher& operator=(const Hasher&) = delete;

  Hasher& Add(std::string_view bytes);
  // The file's bytes, streamed; an error names the file.
  Status AddFile(const std::filesystem::path& path);
  std::uint64_t Value() const;
  std::string Hex() const;  // 16 lower-case hex digits

 private:
  void* state_;  // XXH3_state_t
};

}  // namespace regard
