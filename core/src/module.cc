#include "regard/core/module.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <vector>

namespace regard {
namespace {

Result<void*> Load(const ModuleSpec& spec) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv(spec.env.c_str()); env && *env) candidates.push_back(env);
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back((exe.parent_path() / spec.file).string());
  candidates.push_back(spec.build_path);
  std::string tried;
  for (const std::string& c : candidates) {
    if (!std::filesystem::exists(c, ec)) {
      tried += (tried.empty() ? "" : ", ") + c;
      continue;
    }
    void* handle = dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) return Internal(spec.what + ": cannot load " + c + ": " + dlerror());
    void* entry = dlsym(handle, spec.entry.c_str());
    if (!entry) return Internal(spec.what + ": " + c + " has no " + spec.entry + "()");
    return entry;
  }
  return Internal(spec.what + ": " + spec.file + " not found (looked for " + tried + "; set " + spec.env +
                  ")");
}

}  // namespace

Result<void*> LoadModuleEntry(const ModuleSpec& spec) {
  static std::mutex mutex;
  static std::map<std::string, Result<void*>> loaded;  // by file name: the entry, or why not
  std::lock_guard<std::mutex> lock(mutex);
  auto it = loaded.find(spec.file);
  if (it == loaded.end()) it = loaded.emplace(spec.file, Load(spec)).first;
  return it->second;
}

}  // namespace regard
