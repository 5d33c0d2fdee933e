// Writing Attention Textures out (OpenImageIO): the raw attention as single-channel float32
// OpenEXR with its provenance in the header, and coloured heat maps as RGBA PNG through a perceptual
// colour map. Images follow glTF's texture convention: UV (0, 0) is the first pixel, row 0 is v = 0.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/heatmap/bake.h"
#include "regard/heatmap/texture.h"
#include "regard/scene/targets.h"
#include "regard/scene/write.h"

namespace regard::heatmap {

// Raw attention (seconds) as float32 EXR. `metadata` goes into the header as string attributes
// named "regard:<key>" (units, the attention model and its parameters, viewer or subgroup, version).
Status WriteAttentionExr(const AttentionTexture& texture, const std::string& path,
                         const std::map<std::string, std::string>& metadata);

struct ExrAttention {
  int resolution = 0;
  std::vector<float> values;                    // row-major, row 0 = v = 0
  std::map<std::string, std::string> metadata;  // the "regard:" attributes, without the prefix
};
// Reads back what WriteAttentionExr wrote (exactly: float32 in, float32 out).
Result<ExrAttention> ReadAttentionExr(const std::string& path);

// The set WriteAttentionSet wrote into `dir`: <dir>/<name>.exr for each name (made safe for file
// systems as there), in the order given. A missing file is an empty texture of `resolution`
// (0: the error names the file). Errors: a file that does not read or is not a square attention image.
Result<AttentionSet> ReadAttentionSet(const std::filesystem::path& dir, const std::vector<std::string>& names,
                                      int missing_resolution = 0);

enum class Scale : std::uint8_t {
  kMax,         // the largest texel over all textures given maps to the top of the colour map
  kPercentile,  // the given percentile of the attended texels, over all textures
  kAbsolute,    // a fixed value in seconds, the same across subgroups that are to be compared
};
// "max", "percentile" or "absolute"; false for a name that is none of them.
bool ParseScale(const std::string& name, Scale* out);

struct ColorOptions {
  // viridis (default), inferno, magma, plasma, turbo; "rainbow" only on request (Duchowski et al.
  // 2012 on why rainbow maps mislead).
  std::string colormap = "viridis";
  Scale scale = Scale::kMax;
  double percentile = 99.0;
  double absolute_s = 0.0;
  // Gutter texels filled from the nearest chart (see seams.h), when the writers get a coverage mask.
  int dilate_texels = 4;
  std::string Check() const;
};

// The attention value that maps to the top of the colour map, over all the textures (a global
// normalization, computed only here, when rendering).
double TopValue(const std::vector<const AttentionTexture*>& textures, const ColorOptions& options);
// The same over every texture of a set.
double TopValue(const AttentionSet& set, const ColorOptions& options);

// RGBA PNG: colour = colormap(min(1, v / top)); alpha = min(1, 4 · v / top), 0 where no attention.
// With `covered` (the texels the target's UV charts cover, resolution², e.g. CpuBaker::Coverage),
// values are first dilated `options.dilate_texels` into the gutters, so viewers show no dark seams.
Status WriteHeatmapPng(const AttentionTexture& texture, double top, const ColorOptions& options,
                       const std::string& path, const std::vector<std::uint8_t>& covered = {});
// The same colours premultiplied by that alpha, as RGB without alpha: black where no attention, so
// that as an emissive texture it glows only where people looked.
Status WriteEmissivePng(const AttentionTexture& texture, double top, const ColorOptions& options,
                        const std::string& path, const std::vector<std::uint8_t>& covered = {});

// A difference of two maps (a − b, e.g. two subgroups' means) as RGBA PNG in the end colours of a
// diverging map (Moreland's cool-warm): red where a holds more attention, blue where b does, with
// alpha min(1, |v| / top), so that where they agree it is transparent and a small difference only a
// tint; `top` is the |difference| at full colour (the same over all targets compared).
// With `emissive`, RGB premultiplied by that alpha without an alpha channel (the glTF layer: dark
// where the two agree), as WriteEmissivePng.
Status WriteDifferencePng(const AttentionTexture& difference, double top, const std::string& path,
                          const std::vector<std::uint8_t>& covered = {}, bool emissive = false);

// The named colour map (as the PNGs use it; also "coolwarm") at n evenly spaced points from 0 to 1,
// as 8-bit sRGB: for legends.
Result<std::vector<std::array<std::uint8_t, 3>>> ColormapColours(const std::string& colormap, int n);
// A difference as the renders draw it, at n ≥ 2 evenly spaced values from −top to +top: the
// cool-warm map's blue and red ends blended in by |v| / top (times `opacity`) over a grey surface
// (0.45, linear light), as 8-bit sRGB: for legends of difference maps.
Result<std::vector<std::array<std::uint8_t, 3>>> DifferenceColours(int n, double opacity = 1);

struct SetWriteOptions {
  ColorOptions color;
  // The attention that maps to the top of the colour map (TopValue over every set that is to share
  // one scale, e.g. all subgroups); 0: this set's own TopValue.
  double top = 0;
  std::map<std::string, std::string> metadata;  // into every EXR; "target" is added per file
  bool emissive = false;                        // also <target>.emissive.png (the glTF layer)
  int jobs = 0;                                 // files written side by side; 0: one per core
  // The targets to write (indices into the set, its own scale taken over them alone; none: an empty
  // folder); unset: all.
  std::optional<std::vector<std::size_t>> only;
};

// For each target i of `set` (of options.only, where given): <dir>/<name>.exr (raw), <name>.png (coloured)
// and, if asked, <name>.emissive.png, with <name> the target's name made safe for file systems; coverage[i]
// (may be empty) is the texel mask for seam dilation. Creates `dir`. The first error (naming its file) is
// returned after every file was tried.
Status WriteAttentionSet(const AttentionSet& set, const std::vector<std::vector<std::uint8_t>>& coverage,
                         const std::filesystem::path& dir, const SetWriteOptions& options);

// What `regard bake` and a study's bake stage write of one bake: the set's targets (all of them, or
// with `attended_only` those holding any attention: an absent file then reads as zero) through
// WriteAttentionSet into `dir`, each with `baker`'s coverage mask for seam dilation. Returns the
// indices into set.textures of the targets written.
Result<std::vector<std::size_t>> WriteBakedSet(const Baker& baker, const AttentionSet& set,
                                               const std::filesystem::path& dir,
                                               const SetWriteOptions& options, bool attended_only = false);

// The heat maps that writers left in `dir` as <target name><suffix> (e.g. ".emissive.png") for the
// targets `which` (indices into targets.targets, whose names they carry) as the overlays of a
// heat-mapped scene (scene::WriteSceneWithOverlays), each called `label` + the target's name and
// mapped through UV set `uv_set`. Errors name the file that cannot be read.
Result<std::vector<scene::TextureOverlay>> ReadOverlays(const scene::TargetSet& targets,
                                                        const std::vector<std::size_t>& which,
                                                        const std::filesystem::path& dir,
                                                        const std::string& suffix, const std::string& label,
                                                        int uv_set);

}  // namespace regard::heatmap
