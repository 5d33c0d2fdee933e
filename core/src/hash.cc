#include "regard/core/hash.h"

#include "regard/core/files.h"

#include <xxhash.h>

#include <cstdio>
#include <fstream>

namespace regard {

Hasher::Hasher() : state_(XXH3_createState()) {
  REGARD_CHECK(state_ != nullptr);
  XXH3_64bits_reset(static_cast<XXH3_state_t*>(state_));
}

Hasher::~Hasher() { XXH3_freeState(static_cast<XXH3_state_t*>(state_)); }

Hasher& Hasher::Add(std::string_view bytes) {
  XXH3_64bits_update(static_cast<XXH3_state_t*>(state_), bytes.data(), bytes.size());
  return *this;
}

Status Hasher::AddFile(const std::filesystem::path& path) {
  REGARD_RETURN_IF_ERROR(CheckRegularFile(path));  // never a FIFO's wait or a device's endless bytes
  std::ifstream f(path, std::ios::binary);
  if (!f) return IoError(path.string() + ": cannot open the file to hash it");
  std::vector<char> buf(1 << 20);
  while (f) {
    f.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    Add(std::string_view(buf.data(), static_cast<std::size_t>(f.gcount())));
  }
  if (f.bad()) return IoError(path.string() + ": read error while hashing");
  return OkStatus();
}

std::uint64_t Hasher::Value() const { return XXH3_64bits_digest(static_cast<XXH3_state_t*>(state_)); }

std::string Hasher::Hex() const {
  char s[17];
  std::snprintf(s, sizeof s, "%016llx", static_cast<unsigned long long>(Value()));
  return s;
}

}  // namespace regard
