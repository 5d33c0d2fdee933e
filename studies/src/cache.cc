#include "cache.h"

#include <algorithm>
#include <map>
#include <sstream>

#include "regard/core/files.h"
#include "regard/core/hash.h"

namespace regard::studies::internal {
namespace {

namespace fs = std::filesystem;

Result<std::string> HashOf(const fs::path& file) {
  Hasher h;
  REGARD_RETURN_IF_ERROR(h.AddFile(file));
  return h.Hex();
}

}  // namespace

std::vector<fs::path> FilesUnder(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec)) out.push_back(it->path());
  std::sort(out.begin(), out.end());
  return out;
}

Status WriteStageRecord(const fs::path& record, const std::string& key, const fs::path& dir,
                        const std::vector<fs::path>& outputs) {
  std::string text = key + "\n";
  std::error_code ec;
  for (const fs::path& o : outputs) {
    std::vector<fs::path> files = fs::is_directory(o, ec) ? FilesUnder(o) : std::vector<fs::path>{o};
    for (const fs::path& f : files) {
      REGARD_ASSIGN_OR_RETURN(std::string hash, HashOf(f));
      text += hash + " " + fs::relative(f, dir, ec).generic_string() + "\n";
    }
  }
  return WriteFileAtomically(record, text);
}

bool StageUnchanged(const fs::path& record, const std::string& key, const fs::path& dir,
                    const std::vector<fs::path>& required) {
  auto text = ReadWholeFile(record, std::uint64_t{1} << 26);
  if (!text.ok()) return false;
  std::istringstream in(*text);
  std::string line;
  if (!std::getline(in, line) || line != key) return false;
  std::map<fs::path, std::string> listed;
  while (std::getline(in, line)) {
    if (line.size() < 18 || line[16] != ' ') return false;  // not a record this version wrote
    listed[dir / line.substr(17)] = line.substr(0, 16);
  }
  std::error_code ec;
  for (const fs::path& r : required) {
    if (fs::is_directory(r, ec)) continue;
    if (!listed.count(r)) return false;
  }
  for (const fs::path& r : required)
    if (!fs::exists(r, ec)) return false;
  for (const auto& [file, hash] : listed) {
    auto now = HashOf(file);
    if (!now.ok() || *now != hash) return false;
  }
  return true;
}

}  // namespace regard::studies::internal
