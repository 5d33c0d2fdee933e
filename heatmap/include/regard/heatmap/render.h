// Reviewer renders: the heat-mapped scene drawn from a camera on the headless OpenGL context (the
// gl baker's), the pictures of the paper's figures for reports and the README. The original
// materials (glTF base colour factor and texture) are lit with simple Phong shading (a head light
// at the camera and a light from above), in grey by default under a heat map, and each target's
// Attention Texture is laid over them through the colour map, normalized in the shader by one top
// value, with the alpha of the PNG exports (min(1, 4 · v / top); a difference: min(1, |v| / top)). Materials
// and colour maps are blended in linear light; the image is sRGB. See-through materials (glass) are drawn
// last, translucent.
//
// Needs an OpenGL context (REGARD_WITH_GL and an EGL display): Renderer::Create says why not.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/heatmap/bake.h"
#include "regard/heatmap/export.h"
#include "regard/scene/state.h"
#include "regard/scene/targets.h"

namespace regard::heatmap {

struct Camera {
  std::string name = "view";  // names the picture: "scene", a target's name, "camera 2"
  Vec3d eye{0.0, 1.6, 2.0};   // world frame, metres
  Vec3d look_at{0.0};
  Vec3d up{0.0, 1.0, 0.0};
  double fov_y_deg = 40;  // vertical field of view
};

// The scene under a heat map: in grey (each colour's luminance; the default, so that the map's
// colours stand out from the materials') or in its own colours. Without a heat map it is drawn in
// its own colours either way.
enum class SceneColors { kGrey, kOriginal };
const char* SceneColorsName(SceneColors c);  // "grey", "original"
bool ParseSceneColors(const std::string& name, SceneColors* c);

struct RenderOptions {
  int width = 1280, height = 800;  // pixels
  int samples = 4;                 // multisampling per pixel (1: none)
  ColorOptions color;              // the colour map; seam dilation (dilate_texels)
  int uv_set = 0;                  // the UV set of the Attention Textures (BakeOptions::uv_set)
  double opacity = 0.9;            // the heat map's cover where alpha is 1
  SceneColors scene_colors = SceneColors::kGrey;
  Vec3d background{1.0};  // linear RGB
  std::string Check() const;
};

// 8-bit RGBA, sRGB colour, row 0 at the top.
struct RenderImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
};

class Renderer {
 public:
  // The scene and its targets must outlive the renderer. Uploads every mesh and decodes the base
  // colour textures (an image that does not decode is drawn in its factor's colour and named in
  // warnings()). Errors: no OpenGL context (why), bad options, a shader or GL error.
  static Result<std::unique_ptr<Renderer>> Create(const scene::Scene& scene, const scene::TargetSet& targets,
                                                  const RenderOptions& options);
  virtual ~Renderer() = default;

  // The attention to show: one texture per target (as a baker gives them, in the targets' order);
  // `top` is the attention (seconds) at the top of the colour map — TopValue over every set that is
  // to share one scale — or ≤ 0 for this set's own TopValue. coverage[i] masks target i's charts
  // for seam dilation (empty: computed from the UVs). Null: the original materials only.
  virtual Status SetAttention(const AttentionSet* set, double top,
                              const std::vector<std::vector<std::uint8_t>>& coverage = {}) = 0;
  // A signed map instead (a − b: two subgroups' means): the ends of Moreland's cool-warm map, red
  // where it is positive, blue where negative, laid over the surface with alpha min(1, |v| / top),
  // so that 0 is the surface itself; `top` is the |difference| at full colour (> 0), as
  // WriteDifferencePng.
  virtual Status SetDifference(const AttentionSet& difference, double top,
                               const std::vector<std::vector<std::uint8_t>>& coverage = {}) = 0;
  // The scene in `state` (RestState for a static scene) from the camera.
  virtual Result<RenderImage> Render(const Camera& camera, const scene::SceneState& state) = 0;

  virtual std::string renderer() const = 0;  // the GL renderer ("llvmpipe (LLVM 15.0.6, 256 bits)")
  virtual const std::vector<std::string>& warnings() const = 0;
};

// Cameras chosen from the attention: the first ("scene") frames the attended part of the scene
// (the texels holding at least 1 % of the largest attention, with 1 cm and 6 % of its size around
// it), looking against the attention-weighted mean surface normal — from the side people looked
// from — raised 15° where that side is level; then one per target (named after it) for the
// `per_target` most attended targets, framing that target's attended surface the same way.
// Without attention (set null or empty), the scene camera frames every target from +Z.
std::vector<Camera> AutoCameras(const scene::Scene& scene, const scene::TargetSet& targets,
                                const scene::SceneState& state, const AttentionSet* set, double aspect,
                                int per_target, int uv_set = 0);

// A picture's colour bar: what its colours mean, drawn into the picture itself so that it travels
// with it (into a talk, a paper).
struct ColorBar {
  std::string colormap = "viridis";  // the attention's map (ColorOptions::colormap)
  bool difference = false;           // a signed map: −top … +top in the cool-warm ends
  double top = 0;                    // the value at full colour (> 0)
  std::string caption;               // what the values are, with their unit ("attention, s per texel")
  double opacity = 0.9;              // RenderOptions::opacity: the bar blends as the picture does
};
// Draws the bar into the picture's lower right corner on a white box: the map blended over a grey
// surface as the renderer blends it (attention: alpha min(1, 4 · v / top); a difference: the end
// colour of its sign at alpha |v| / top, grey at 0), ticks at 0, top / 2 and top (−top, 0 and +top),
// the caption above. Its size follows the picture's (text 1/30 of the height, 10 px at least); a
// picture too small for it is left as it is. Errors: no font (Debian's fonts-dejavu-core), no
// colour map of that name, top ≤ 0.
Status DrawColorBar(const ColorBar& bar, RenderImage* image);

Status WriteRenderPng(const RenderImage& image, const std::string& path);
Result<RenderImage> ReadRenderPng(const std::string& path);

// How far apart two pictures of the same size are: the mean absolute difference per channel
// (0–255, RGB) and the share of pixels where any channel differs by more than `tolerance`.
struct ImageDifference {
  double mean_abs = 0;
  double share_over = 0;
};
Result<ImageDifference> CompareImages(const RenderImage& a, const RenderImage& b, int tolerance);

}  // namespace regard::heatmap
