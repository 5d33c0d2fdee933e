#include "regard/heatmap/export.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <thread>

#include "image_io_module.h"
#include "regard/core/files.h"
#include "regard/core/module.h"
#include "regard/heatmap/seams.h"
#include "srgb.h"

namespace regard::heatmap {

bool ParseScale(const std::string& name, Scale* out) {
  if (name == "max") return *out = Scale::kMax, true;
  if (name == "percentile") return *out = Scale::kPercentile, true;
  if (name == "absolute") return *out = Scale::kAbsolute, true;
  return false;
}

namespace detail {

// The image module: where REGARD_IMAGE_IO says, next to the running program, or where the build put it.
Result<ImageIo*> ImageIoModule() {
  REGARD_ASSIGN_OR_RETURN(void* entry, LoadModuleEntry({.file = "libregard_image_io.so",
                                                        .env = "REGARD_IMAGE_IO",
                                                        .build_path = REGARD_IMAGE_IO_PATH,
                                                        .entry = "regard_image_io",
                                                        .what = "image exports"}));
  static ImageIo* const io = reinterpret_cast<ImageIo* (*)()>(entry)();
  return io;
}

}  // namespace detail
namespace {

Result<detail::ImageIo*> Io() { return detail::ImageIoModule(); }

}  // namespace

Status WriteAttentionExr(const AttentionTexture& t, const std::string& path,
                         const std::map<std::string, std::string>& metadata) {
  REGARD_ASSIGN_OR_RETURN(detail::ImageIo * io, Io());
  const std::string e = io->WriteExr(path, t.resolution(), t.ToFloat(), metadata);
  return e.empty() ? OkStatus() : IoError(path + ": " + e);
}

Result<ExrAttention> ReadAttentionExr(const std::string& path) {
  REGARD_ASSIGN_OR_RETURN(detail::ImageIo * io, Io());
  ExrAttention a;
  const std::string e = io->ReadExr(path, &a.resolution, &a.values, &a.metadata);
  if (!e.empty()) return ParseError(path + ": " + e);
  return a;
}
Result<AttentionSet> ReadAttentionSet(const std::filesystem::path& dir, const std::vector<std::string>& names,
                                      int missing_resolution) {
  AttentionSet set;
  for (const std::string& name : names) {
    const std::filesystem::path f = dir / (SafeFileName(name) + ".exr");
    set.names.push_back(name);
    std::error_code ec;
    if (!std::filesystem::exists(f, ec)) {
      if (missing_resolution <= 0) return NotFound(f.string() + ": no attention texture for target " + name);
      set.textures.emplace_back(missing_resolution);
      continue;
    }
    REGARD_ASSIGN_OR_RETURN(ExrAttention e, ReadAttentionExr(f.string()));
    if (e.resolution <= 0 || e.values.size() != static_cast<std::size_t>(e.resolution) * e.resolution)
      return ParseError(f.string() + ": not a square attention image");
    AttentionTexture t(e.resolution);
    for (int y = 0; y < e.resolution; ++y)
      for (int x = 0; x < e.resolution; ++x)
        if (const float v = e.values[static_cast<std::size_t>(y) * e.resolution + x]; v != 0) t.Add(x, y, v);
    set.textures.push_back(std::move(t));
  }
  return set;
}

std::string ColorOptions::Check() const {
  static const char* maps[] = {"viridis", "inferno", "magma", "plasma", "turbo", "rainbow"};
  if (std::find(std::begin(maps), std::end(maps), colormap) == std::end(maps))
    return "colormap: expected viridis, inferno, magma, plasma, turbo or rainbow, got '" + colormap + "'";
  if (!(percentile > 0 && percentile <= 100)) return "percentile: must be in (0, 100]";
  if (scale == Scale::kAbsolute && !(absolute_s > 0)) return "absolute_s: must be > 0 for the absolute scale";
  if (dilate_texels < 0 || dilate_texels > 64) return "dilate_texels: must be in [0, 64]";
  return "";
}

double TopValue(const std::vector<const AttentionTexture*>& textures, const ColorOptions& o) {
  if (o.scale == Scale::kAbsolute) return o.absolute_s;
  if (o.scale == Scale::kMax) {
    double m = 0;
    for (const AttentionTexture* t : textures) m = std::max(m, t->Max());
    return m;
  }
  std::vector<float> attended;
  for (const AttentionTexture* t : textures)
    for (float v : t->ToFloat())
      if (v > 0) attended.push_back(v);
  if (attended.empty()) return 0;
  const auto k =
      static_cast<std::size_t>(std::ceil(o.percentile / 100.0 * static_cast<double>(attended.size()))) - 1;
  std::nth_element(attended.begin(), attended.begin() + static_cast<std::ptrdiff_t>(k), attended.end());
  return attended[k];
}

double TopValue(const AttentionSet& set, const ColorOptions& o) {
  std::vector<const AttentionTexture*> all;
  for (const AttentionTexture& t : set.textures) all.push_back(&t);
  return TopValue(all, o);
}

namespace {

Status WritePng(const AttentionTexture& t, double top, const ColorOptions& o, const std::string& path,
                bool premultiply, const std::vector<std::uint8_t>& covered) {
  REGARD_CHECK(o.Check().empty());
  REGARD_ASSIGN_OR_RETURN(detail::ImageIo * io, Io());
  std::vector<float> v = t.ToFloat();
  if (!covered.empty()) {
    if (covered.size() != v.size())
      return InvalidArgument(path + ": the coverage mask does not match the texture's resolution");
    DilateIntoGutters(&v, t.resolution(), covered, o.dilate_texels);
  }
  std::vector<float> unit(v.size()), alpha(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double s = top > 0 ? v[i] / top : 0.0;
    unit[i] = static_cast<float>(std::min(1.0, s));
    alpha[i] = static_cast<float>(std::min(1.0, 4 * s));
  }
  const std::string e = io->WriteColouredPng(
      path, t.resolution(), unit, alpha, o.colormap == "rainbow" ? "spectrum" : o.colormap, premultiply,
      {{"top", ExactText(top)},
       {"units", "seconds of attention per texel"},
       {"colormap", o.colormap},
       {"colours", "colour = map(min(1, v / top)), alpha = min(1, 4 v / top)"}});
  return e.empty() ? OkStatus() : IoError(path + ": " + e);
}

}  // namespace

Result<std::vector<std::array<std::uint8_t, 3>>> ColormapColours(const std::string& colormap, int n) {
  REGARD_ASSIGN_OR_RETURN(detail::ImageIo * io, Io());
  std::vector<float> linear;
  if (std::string e = io->ColormapTable(colormap, n, &linear); !e.empty())
    return InvalidArgument("colour map '" + colormap + "': " + e);
  std::vector<std::array<std::uint8_t, 3>> out(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < out.size(); ++i)
    for (std::size_t c = 0; c < 3; ++c) {
      out[i][c] = static_cast<std::uint8_t>(std::lround(255 * internal::EncodeSrgb(linear[3 * i + c])));
    }
  return out;
}

Result<std::vector<std::array<std::uint8_t, 3>>> DifferenceColours(int n, double opacity) {
  if (n < 2) return InvalidArgument("a difference legend needs at least 2 colours");
  REGARD_ASSIGN_OR_RETURN(detail::ImageIo * io, Io());
  std::vector<float> ends;
  if (std::string e = io->ColormapTable("coolwarm", 2, &ends); !e.empty())
    return InvalidArgument("colour map 'coolwarm': " + e);
  std::vector<std::array<std::uint8_t, 3>> out(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double v = -1 + 2.0 * static_cast<double>(i) / (n - 1), a = std::abs(v) * opacity;
    const std::size_t end = v > 0 ? 3 : 0;
    for (std::size_t c = 0; c < 3; ++c)
      out[i][c] = static_cast<std::uint8_t>(
          std::lround(255 * internal::EncodeSrgb((1 - a) * internal::kLegendGrey + a * ends[end + c])));
  }
  return out;
}

Status WriteDifferencePng(const AttentionTexture& t, double top, const std::string& path,
                          const std::vector<std::uint8_t>& covered, bool emissive) {
  REGARD_ASSIGN_OR_RETURN(detail::ImageIo * io, Io());
  std::vector<float> v = t.ToFloat();
  if (!covered.empty()) {
    if (covered.size() != v.size())
      return InvalidArgument(path + ": the coverage mask does not match the texture's resolution");
    DilateIntoGutters(&v, t.resolution(), covered, ColorOptions{}.dilate_texels);
  }
  std::vector<float> unit(v.size()), alpha(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double s = top > 0 ? std::clamp(v[i] / top, -1.0, 1.0) : 0.0;
    unit[i] = s > 0 ? 1.0f : 0.0f;  // the map's end of the difference's sign
    alpha[i] = static_cast<float>(std::abs(s));
  }
  const std::string e = io->WriteColouredPng(
      path, t.resolution(), unit, alpha, "coolwarm", emissive,
      {{"top", ExactText(top)},
       {"units", "seconds of attention per texel (a difference, a - b)"},
       {"colormap", "coolwarm"},
       {"colours", "colour = the red end where v > 0, the blue end where v < 0; alpha = min(1, |v| / top)"}});
  return e.empty() ? OkStatus() : IoError(path + ": " + e);
}

Status WriteHeatmapPng(const AttentionTexture& t, double top, const ColorOptions& o, const std::string& path,
                       const std::vector<std::uint8_t>& covered) {
  return WritePng(t, top, o, path, false, covered);
}

Status WriteEmissivePng(const AttentionTexture& t, double top, const ColorOptions& o, const std::string& path,
                        const std::vector<std::uint8_t>& covered) {
  return WritePng(t, top, o, path, true, covered);
}

Status WriteAttentionSet(const AttentionSet& set, const std::vector<std::vector<std::uint8_t>>& coverage,
                         const std::filesystem::path& dir, const SetWriteOptions& o) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return IoError(dir.string() + ": cannot create the folder: " + ec.message());
  std::vector<std::size_t> which;
  if (o.only) {
    which = *o.only;
  } else {
    for (std::size_t i = 0; i < set.textures.size(); ++i) which.push_back(i);
  }
  double top = o.top;
  if (!(top > 0)) {
    std::vector<const AttentionTexture*> all;
    for (std::size_t i : which) all.push_back(&set.textures.at(i));
    top = TopValue(all, o.color);
  }
  static const std::vector<std::uint8_t> kNoMask;
  const std::size_t n = which.size();
  std::vector<Status> status(n);
  auto write_one = [&](std::size_t k) -> Status {
    const std::size_t i = which[k];
    const std::string base = (dir / SafeFileName(set.names[i])).string();
    std::map<std::string, std::string> meta = o.metadata;
    meta["target"] = set.names[i];
    const std::vector<std::uint8_t>& mask = i < coverage.size() ? coverage[i] : kNoMask;
    REGARD_RETURN_IF_ERROR(WriteAttentionExr(set.textures[i], base + ".exr", meta));
    REGARD_RETURN_IF_ERROR(WriteHeatmapPng(set.textures[i], top, o.color, base + ".png", mask));
    if (o.emissive)
      REGARD_RETURN_IF_ERROR(WriteEmissivePng(set.textures[i], top, o.color, base + ".emissive.png", mask));
    return OkStatus();
  };
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next++) < n;) status[i] = write_one(i);
  };
  const unsigned jobs =
      o.jobs > 0 ? static_cast<unsigned>(o.jobs) : std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> threads;
  for (unsigned j = 1; j < jobs && j < n; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  for (const Status& st : status) REGARD_RETURN_IF_ERROR(st);
  return OkStatus();
}

Result<std::vector<std::size_t>> WriteBakedSet(const Baker& baker, const AttentionSet& set,
                                               const std::filesystem::path& dir,
                                               const SetWriteOptions& options, bool attended_only) {
  SetWriteOptions o = options;
  std::vector<std::size_t> written;
  std::vector<std::vector<std::uint8_t>> coverage(set.textures.size());
  for (std::size_t t = 0; t < set.textures.size(); ++t) {
    if (attended_only && !(set.textures[t].Max() > 0)) continue;
    written.push_back(t);
    coverage[t] = baker.Coverage(t);
  }
  o.only = written;
  REGARD_RETURN_IF_ERROR(WriteAttentionSet(set, coverage, dir, o));
  return written;
}

Result<std::vector<scene::TextureOverlay>> ReadOverlays(const scene::TargetSet& targets,
                                                        const std::vector<std::size_t>& which,
                                                        const std::filesystem::path& dir,
                                                        const std::string& suffix, const std::string& label,
                                                        int uv_set) {
  std::vector<scene::TextureOverlay> overlays;
  for (std::size_t t : which) {
    REGARD_CHECK(t < targets.targets.size());
    const scene::Target& target = targets.targets[t];
    REGARD_ASSIGN_OR_RETURN(std::string png, ReadWholeFile(dir / (SafeFileName(target.name) + suffix)));
    overlays.push_back({target.nodes, {png.begin(), png.end()}, label + target.name, uv_set});
  }
  return overlays;
}

}  // namespace regard::heatmap
