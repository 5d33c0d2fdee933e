#include "preflight.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "regard/core/files.h"
#include "schema.h"

namespace regard::scene::internal {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr std::uint32_t kGlbMagic = 0x46546C67u;  // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534Au, kChunkBin = 0x004E4942u;
constexpr std::uint64_t kMaxFileBytes = std::uint64_t{1} << 32;  // a GLB's length is 32 bits; tinygltf's too

std::uint32_t U32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

// A size from JSON already checked by the schema (a non-negative integer up to 2^53).
std::uint64_t Size(const json& v) {
  return v.is_number_float() ? static_cast<std::uint64_t>(v.get<double>()) : v.get<std::uint64_t>();
}

class Checker {
 public:
  Checker(std::string file, std::vector<fs::path> folders, Preflight* out)
      : file_(std::move(file)), folders_(std::move(folders)), out_(*out) {}

  Status Error(const std::string& what) const { return InvalidArgument(file_ + ": " + what); }

  // The .glb container: header, JSON chunk and an optional BIN chunk, each against the real length.
  Status Container(std::string* json_text) {
    const std::string& b = out_.bytes;
    if (b.size() < 4 || U32(b, 0) != kGlbMagic) {
      *json_text = b;
      return OkStatus();
    }
    out_.binary = true;
    if (b.size() < 20) return Error("a .glb of " + std::to_string(b.size()) + " bytes, shorter than its 20-byte header");
    const std::uint32_t version = U32(b, 4), length = U32(b, 8);
    if (version != 2)
      return Unsupported(file_ + ": GLB version " + std::to_string(version) +
                         (version == 1 ? " (glTF 1.0)" : "") +
                         "; regard reads glTF 2.0 (GLB version 2): convert the file, e.g. in Blender");
    if (length > b.size())
      return Error("the .glb header declares " + std::to_string(length) + " bytes but the file holds " +
                   std::to_string(b.size()) + " (is it cut?)");
    if (length < b.size())
      out_.warnings.push_back("the .glb header declares " + std::to_string(length) + " bytes; the " +
                              std::to_string(b.size() - length) + " bytes after them are ignored");
    const std::uint32_t json_length = U32(b, 12);
    if (U32(b, 16) != kChunkJson) return Error("the .glb's first chunk is not its JSON chunk");
    if (json_length > length - 20)
      return Error("the .glb's JSON chunk declares " + std::to_string(json_length) + " bytes; " +
                   std::to_string(length - 20) + " follow the header");
    *json_text = b.substr(20, json_length);
    std::uint64_t at = 20 + static_cast<std::uint64_t>(json_length);
    at = (at + 3) & ~std::uint64_t{3};  // chunks start 4-byte aligned
    if (at + 8 <= length) {
      const std::uint32_t chunk_length = U32(b, at), type = U32(b, at + 4);
      if (type == kChunkBin) {
        if (chunk_length > length - at - 8)
          return Error("the .glb's BIN chunk declares " + std::to_string(chunk_length) + " bytes; " +
                       std::to_string(length - at - 8) + " follow its header (is the file cut?)");
        bin_bytes_ = chunk_length;
        has_bin_ = true;
      }
    }
    return OkStatus();
  }

  // No deeper nesting than kMaxJsonDepth: a scan that knows strings and escapes, before any parser
  // recurses.
  Status Depth(const std::string& text) const {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
      const char c = text[i];
      if (in_string) {
        if (escaped)
          escaped = false;
        else if (c == '\\')
          escaped = true;
        else if (c == '"')
          in_string = false;
      } else if (c == '"') {
        in_string = true;
      } else if (c == '[' || c == '{') {
        if (++depth > kMaxJsonDepth)
          return Error("the JSON nests deeper than " + std::to_string(kMaxJsonDepth) + " levels (at byte " +
                       std::to_string(i) + "); glTF needs a handful");
      } else if (c == ']' || c == '}') {
        --depth;
      }
    }
    return OkStatus();
  }

  Status Asset(const json& doc) const {
    auto a = doc.find("asset");
    if (a == doc.end() || !a->contains("version"))
      return Error("asset.version is missing (glTF 2.0 requires it)");
    const std::string v = a->at("version").get<std::string>();
    if (v.rfind("2.", 0) != 0)
      return Unsupported(file_ + ": asset.version '" + Excerpt(v, 20) +
                         "'; regard reads glTF 2.0: convert the file, e.g. in Blender");
    if (a->contains("minVersion")) {
      const std::string mv = a->at("minVersion").get<std::string>();
      if (mv != "2.0")
        return Unsupported(file_ + ": asset.minVersion '" + Excerpt(mv, 20) + "'; regard reads glTF 2.0");
    }
    return OkStatus();
  }

  Status Buffers(const json& doc) {
    if (!doc.contains("buffers")) return OkStatus();
    const json& buffers = doc["buffers"];
    for (std::size_t i = 0; i < buffers.size(); ++i) {
      const json& b = buffers[i];
      const std::string at = "buffers[" + std::to_string(i) + "]";
      if (!b.contains("byteLength")) return Error(at + ".byteLength is missing");
      const std::uint64_t declared = Size(b["byteLength"]);
      std::uint64_t holds = 0;
      if (!b.contains("uri")) {
        if (!out_.binary || i != 0)
          return Error(at + " has no uri (only a .glb's first buffer lives in the file itself)");
        if (!has_bin_) return Error(at + " has no uri and the .glb has no BIN chunk");
        holds = bin_bytes_;
        if (declared > holds)
          return Error(at + ".byteLength " + std::to_string(declared) + " runs past the .glb's BIN chunk of " +
                       std::to_string(holds) + " bytes (is the file cut?)");
      } else {
        const std::string uri = b["uri"].get<std::string>();
        if (IsDataUri(uri)) {
          REGARD_ASSIGN_OR_RETURN(holds, DataUriBytes(uri, at + ".uri"));
          if (declared > holds)
            return Error(at + ".byteLength " + std::to_string(declared) + " but its data: URI holds " +
                         std::to_string(holds) + " bytes");
        } else {
          REGARD_ASSIGN_OR_RETURN(fs::path p, External(uri, at + ".uri"));
          std::error_code ec;
          holds = fs::file_size(p, ec);
          if (ec) return IoError(file_ + ": " + at + ".uri: " + p.string() + ": " + ec.message());
          if (holds != declared)
            return Error(at + ".uri: " + p.string() + " holds " + std::to_string(holds) +
                         " bytes, the buffer declares " + std::to_string(declared) +
                         (holds < declared ? " (is the file cut?)" : " (is it the right file?)"));
        }
      }
      out_.real_bytes += holds;
      buffer_bytes_.push_back(declared);
    }
    return OkStatus();
  }

  Status BufferViews(const json& doc) const {
    if (!doc.contains("bufferViews")) return OkStatus();
    const json& views = doc["bufferViews"];
    for (std::size_t i = 0; i < views.size(); ++i) {
      const json& v = views[i];
      const std::string at = "bufferViews[" + std::to_string(i) + "]";
      if (!v.contains("buffer") || !v.contains("byteLength")) return Error(at + " needs buffer and byteLength");
      const std::uint64_t buffer = Size(v["buffer"]), length = Size(v["byteLength"]),
                          offset = v.contains("byteOffset") ? Size(v["byteOffset"]) : 0;
      if (buffer >= buffer_bytes_.size())
        return Error(at + ".buffer " + std::to_string(buffer) + " does not exist (the file has " +
                     std::to_string(buffer_bytes_.size()) + " buffers)");
      const std::uint64_t size = buffer_bytes_[buffer];
      if (offset > size || length > size - offset)
        return Error(at + ": bytes " + std::to_string(offset) + " + " + std::to_string(length) +
                     " run past buffer " + std::to_string(buffer) + " (" + std::to_string(size) + " bytes)");
      if (v.contains("byteStride")) {
        const std::uint64_t stride = Size(v["byteStride"]);
        if (stride < 4 || stride > 252 || stride % 4 != 0)
          return Error(at + ".byteStride " + std::to_string(stride) +
                       ": glTF allows multiples of 4 from 4 to 252");
      }
    }
    return OkStatus();
  }

  Status Images(const json& doc) {
    if (!doc.contains("images")) return OkStatus();
    const json& images = doc["images"];
    const std::size_t views = doc.contains("bufferViews") ? doc["bufferViews"].size() : 0;
    for (std::size_t i = 0; i < images.size(); ++i) {
      const json& im = images[i];
      const std::string at = "images[" + std::to_string(i) + "]";
      if (im.contains("bufferView")) {
        if (Size(im["bufferView"]) >= views)
          return Error(at + ".bufferView " + std::to_string(Size(im["bufferView"])) + " does not exist");
      } else if (im.contains("uri")) {
        const std::string uri = im["uri"].get<std::string>();
        if (IsDataUri(uri)) {
          REGARD_RETURN_IF_ERROR(DataUriBytes(uri, at + ".uri").status());
        } else {
          REGARD_ASSIGN_OR_RETURN(fs::path p, External(uri, at + ".uri"));
          std::error_code ec;
          out_.real_bytes += fs::file_size(p, ec);
        }
      } else {
        return Error(at + " has neither a uri nor a bufferView");
      }
    }
    return OkStatus();
  }

 private:
  static bool IsDataUri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

  // The decoded size of a base64 data URI, without decoding it.
  Result<std::uint64_t> DataUriBytes(const std::string& uri, const std::string& at) const {
    const std::size_t comma = uri.find(',');
    const std::string header = uri.substr(0, std::min(comma, uri.size()));
    if (comma == std::string::npos || header.size() < 12 || header.compare(header.size() - 7, 7, ";base64") != 0)
      return Error(at + ": a data: URI that is not base64 ('" + Excerpt(uri, 40) + "'); glTF embeds base64");
    const std::size_t n = uri.size() - comma - 1;
    if (n % 4 != 0)
      return Error(at + ": its base64 data of " + std::to_string(n) + " characters is not a multiple of 4 (cut?)");
    std::size_t pad = 0;
    while (pad < 2 && pad < n && uri[uri.size() - 1 - pad] == '=') ++pad;
    return static_cast<std::uint64_t>(n / 4 * 3 - pad);
  }

  // An external file named by `uri`: percent-decoded, relative, resolved inside an allowed folder
  // (symbolic links resolved), a regular file; recorded for tinygltf's file callbacks.
  Result<fs::path> External(const std::string& uri, const std::string& at) {
    if (uri.empty()) return Error(at + " is empty");
    std::size_t scheme = 0;
    while (scheme < uri.size() && (std::isalnum(static_cast<unsigned char>(uri[scheme])) || uri[scheme] == '+' ||
                                   uri[scheme] == '-' || uri[scheme] == '.'))
      ++scheme;
    if (scheme > 0 && scheme < uri.size() && uri[scheme] == ':' && std::isalpha(static_cast<unsigned char>(uri[0])))
      return Error(at + " '" + Excerpt(uri, 60) + "' is a URL or a drive path; regard reads only files beside the scene");
    std::string decoded;
    for (std::size_t i = 0; i < uri.size(); ++i) {
      if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
          std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
        decoded.push_back(static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16)));
        i += 2;
      } else {
        decoded.push_back(uri[i]);
      }
    }
    if (decoded.find('\0') != std::string::npos) return Error(at + " holds a NUL character");
    if (decoded.front() == '/' || decoded.front() == '\\')
      return Error(at + " '" + Excerpt(uri, 60) + "' is an absolute path; regard reads only files beside the scene");
    auto inside = ResolveInside(fs::path(out_.base_dir) / decoded, folders_);
    if (!inside.ok()) return Error(at + ": " + inside.status().message());
    REGARD_RETURN_IF_ERROR(Prefix(at, CheckRegularFile(*inside)));
    out_.files[JoinUri(out_.base_dir, uri)] = *inside;
    return *inside;
  }

  Status Prefix(const std::string& at, Status s) const {
    return s.ok() ? s : Status(s.code(), file_ + ": " + at + ": " + s.message());
  }

  std::string file_;
  std::vector<fs::path> folders_;
  Preflight& out_;
  std::uint64_t bin_bytes_ = 0;
  bool has_bin_ = false;
  std::vector<std::uint64_t> buffer_bytes_;  // each buffer's declared byteLength
};

}  // namespace

std::string JoinUri(const std::string& base_dir, const std::string& uri) {
  if (base_dir.empty()) return uri;
  return base_dir.back() == '/' ? base_dir + uri : base_dir + "/" + uri;
}

// What a file that is neither a .glb nor JSON is, by its first bytes or its name: other 3D formats
// are common by mistake ("the model" exported from Blender, Unity or a CAD tool).
std::string OtherFormat(const std::string& path, const std::string& b) {
  auto starts = [&](const char* magic) { return b.rfind(magic, 0) == 0; };
  std::string ext = fs::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (starts("Kaydara FBX Binary") || ext == ".fbx") return "an FBX file";
  if (starts("BLENDER")) return "a Blender file";
  if (starts("ply\n") || starts("ply\r")) return "a PLY file";
  if (starts("#usda") || starts("PXR-USDC") || ext == ".usd" || ext == ".usdz" || ext == ".usda" || ext == ".usdc")
    return "a USD file";
  if (ext == ".obj") return "a Wavefront OBJ file";
  if (ext == ".stl" || starts("solid")) return "an STL file";
  if (ext == ".dae" || starts("<?xml")) return "an XML file (COLLADA?)";
  if (ext == ".3ds" || ext == ".max") return "a 3ds Max file";
  return "";
}

Result<Preflight> PreflightGltf(const std::string& path, const std::vector<fs::path>& folders) {
  Preflight out;
  REGARD_ASSIGN_OR_RETURN(out.bytes, ReadWholeFile(path, kMaxFileBytes));
  out.real_bytes = out.bytes.size();
  const fs::path parent = fs::path(path).parent_path();
  out.base_dir = parent.empty() ? "." : parent.string();
  std::vector<fs::path> allowed{out.base_dir};
  allowed.insert(allowed.end(), folders.begin(), folders.end());
  Checker c(path, allowed, &out);
  // A glTF is a GLB (magic "glTF") or a JSON object: anything else is said to be what it is.
  const std::size_t first = out.bytes.find_first_not_of(" \t\r\n\xEF\xBB\xBF");
  if (out.bytes.rfind("glTF", 0) != 0 && (first == std::string::npos || out.bytes[first] != '{')) {
    const std::string what = OtherFormat(path, out.bytes);
    return Unsupported(path + ": " + (what.empty() ? std::string("not a glTF 2.0 file (neither a .glb nor JSON)") : "is " + what + ", not glTF 2.0") +
                       "; regard reads glTF 2.0 (.gltf, .glb): convert it, e.g. in Blender (File > Import, then "
                       "File > Export > glTF 2.0), or with assimp (assimp export FILE scene.glb)");
  }
  std::string text;
  REGARD_RETURN_IF_ERROR(c.Container(&text));
  REGARD_RETURN_IF_ERROR(c.Depth(text));
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    return InvalidArgument(path + ": not valid JSON (byte " + std::to_string(e.byte) + "): " + Excerpt(e.what(), 160));
  }
  if (!doc.is_object()) return c.Error("the JSON is not an object");
  REGARD_RETURN_IF_ERROR(CheckGltfSchema(doc, path));
  REGARD_RETURN_IF_ERROR(c.Asset(doc));
  REGARD_RETURN_IF_ERROR(c.Buffers(doc));
  REGARD_RETURN_IF_ERROR(c.BufferViews(doc));
  REGARD_RETURN_IF_ERROR(c.Images(doc));
  return out;
}

}  // namespace regard::scene::internal
