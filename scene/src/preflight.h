// What LoadScene checks in a glTF file before tinygltf sees it. tinygltf trusts what a file
// declares: it follows `../` and absolute URIs (and looks in the working folder too), reads a
// folder or a FIFO named as a buffer, indexes a buffer with an image's unchecked byte range, and
// recurses through JSON as deep as it nests. A scene is untrusted input (it comes from colleagues,
// the web, asset stores), so every one of those is settled here first:
//  - the container: a .glb's header and chunks against the file's real length (GLB version 2 only);
//  - the JSON: nesting at most kMaxJsonDepth levels, the types regard reads (schema.h), asset.version 2.x;
//  - every buffer's and image's URI: base64 data URIs against their declared byteLength (never
//    quoted whole in an error), external files resolved inside the allowed folders (symbolic links
//    resolved first, so one cannot lead out), regular files only, of the declared size;
//  - every bufferView's byte range against its buffer's declared length.
// The result lists the external files tinygltf may then read, so that its file callbacks open
// those and nothing else.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "regard/core/status.h"

namespace regard::scene::internal {

inline constexpr int kMaxJsonDepth = 128;

struct Preflight {
  std::string bytes;     // the whole file
  bool binary = false;   // a .glb (by its magic, whatever the extension)
  std::string base_dir;  // the folder tinygltf resolves URIs against ("." for the working folder)
  // The external files the document may read: tinygltf's path for a URI (base_dir + "/" + uri) ->
  // the file it stands for, resolved inside an allowed folder.
  std::map<std::string, std::filesystem::path> files;
  // The file's bytes plus every external buffer's: what the scene's memory is bounded by.
  std::uint64_t real_bytes = 0;
  std::vector<std::string> warnings;
};

// Checks `path` as above. External files may lie in the scene's own folder or in `folders`.
// Errors name the file and the glTF object (e.g. "buffers[1].uri").
Result<Preflight> PreflightGltf(const std::string& path, const std::vector<std::filesystem::path>& folders);

// tinygltf's join of a base folder and a URI, so that Preflight::files uses its keys.
std::string JoinUri(const std::string& base_dir, const std::string& uri);

}  // namespace regard::scene::internal
