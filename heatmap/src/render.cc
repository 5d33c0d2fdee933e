// Reviewer renders: what does not need OpenGL — choosing cameras from the attention, the picture
// files, comparing pictures. The drawing is in gl/renderer.cc.
#include "regard/heatmap/render.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "image_io_module.h"
#include "regard/heatmap/export.h"
#include "srgb.h"
#include "texel_surface.h"

namespace regard::heatmap {

#if REGARD_WITH_GL
namespace gl {
Result<std::unique_ptr<Renderer>> MakeGlRenderer(const scene::Scene& scene, const scene::TargetSet& targets,
                                                 const RenderOptions& options);
}  // namespace gl
#endif

const char* SceneColorsName(SceneColors c) { return c == SceneColors::kGrey ? "grey" : "original"; }

bool ParseSceneColors(const std::string& name, SceneColors* c) {
  if (name == "grey" || name == "gray") {
    *c = SceneColors::kGrey;
  } else if (name == "original") {
    *c = SceneColors::kOriginal;
  } else {
    return false;
  }
  return true;
}

std::string RenderOptions::Check() const {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    return "the picture's size must be 16 to 8192 pixels a side, not " + std::to_string(width) + " x " +
           std::to_string(height);
  if (samples < 1 || samples > 16) return "samples must be 1 to 16, not " + std::to_string(samples);
  if (uv_set != 0 && uv_set != 1) return "uv_set must be 0 or 1";
  if (!(opacity >= 0 && opacity <= 1)) return "opacity must be in [0, 1]";
  return color.Check();
}

Result<std::unique_ptr<Renderer>> Renderer::Create(const scene::Scene& scene, const scene::TargetSet& targets,
                                                   const RenderOptions& options) {
  if (std::string e = options.Check(); !e.empty()) return InvalidArgument("render options: " + e);
#if REGARD_WITH_GL
  return gl::MakeGlRenderer(scene, targets, options);
#else
  (void)scene, (void)targets;
  return Unsupported(
      "renders need OpenGL, and this build of regard was made without it (REGARD_WITH_GL=OFF)");
#endif
}

namespace {

struct Sample {
  Vec3d at, normal;  // world
  double weight;
};

// Points of target t's surface (a coarse texel grid of its UV charts) in the world of `state`, each
// weighted by the attention of the texel it lies on (1 everywhere without attention).
void SampleTarget(const scene::Scene& scene, const scene::Target& target, const scene::SceneState& state,
                  const AttentionTexture* texture, int uv_set, std::vector<Sample>* out) {
  const scene::Mesh& mesh = scene.meshes[static_cast<std::size_t>(target.mesh)];
  if (!mesh.HasUv(uv_set)) return;
  const int full = texture ? texture->resolution() : 64;
  const int r = std::min(64, full);
  const internal::TexelSurface s = internal::BuildTexelSurface(mesh, r, uv_set);
  for (int node : target.nodes) {
    const scene::Mat4d& w = state.world_from_node[static_cast<std::size_t>(node)];
    const glm::dmat3 lin(w);
    const glm::dmat3 cof = glm::determinant(lin) * glm::transpose(glm::inverse(lin));
    for (std::size_t i = 0; i < s.slots(); ++i) {
      if (!s.Covered(i)) continue;
      double weight = 1;
      if (texture) {
        const int x = static_cast<int>(s.texel[i] & 0xFFFF), y = static_cast<int>(s.texel[i] >> 16);
        weight = texture->At((2 * x + 1) * full / (2 * r), (2 * y + 1) * full / (2 * r));
        if (!(weight > 0)) continue;
      }
      const Vec3d n = cof * Vec3d(s.nx[i], s.ny[i], s.nz[i]);
      if (!(glm::length(n) > 0)) continue;
      out->push_back({Vec3d(w * glm::dvec4(s.px[i], s.py[i], s.pz[i], 1.0)), glm::normalize(n), weight});
    }
  }
}

// A camera looking against the weighted mean normal of the samples (or, `from_z`, from +Z: where
// the weights are no attention, the mean normal of a closed object's texels says nothing) at the box
// of those with at least `share` of the largest weight (grown by 1 cm and 6 % of its largest side
// all round), far enough back that the whole box is in view.
bool Frame(const std::vector<Sample>& samples, double share, double aspect, bool raise, bool from_z,
           Camera* c) {
  double top = 0;
  for (const Sample& s : samples) top = std::max(top, s.weight);
  if (!(top > 0)) return false;
  Vec3d lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max()), n(0.0);
  for (const Sample& s : samples) {
    n += s.weight * s.normal;
    if (s.weight < share * top) continue;
    lo = glm::min(lo, s.at), hi = glm::max(hi, s.at);
  }
  const Vec3d up = glm::normalize(c->up);
  Vec3d d = !from_z && glm::length(n) > 1e-9 * top ? glm::normalize(n) : Vec3d(0, 0, 1);
  const double sin15 = std::sin(glm::radians(15.0)), cos15 = std::cos(glm::radians(15.0));
  if (raise && std::abs(glm::dot(d, up)) < sin15)
    d = cos15 * glm::normalize(d - glm::dot(d, up) * up) + sin15 * up;
  const Vec3d size = hi - lo, centre = 0.5 * (lo + hi);
  const double grow = 0.01 + 0.06 * std::max({size.x, size.y, size.z});
  lo -= Vec3d(grow), hi += Vec3d(grow);
  // The view's axes: forward f = −d; right and up in the picture.
  const Vec3d f = -d;
  Vec3d right = glm::cross(f, up);
  if (glm::length(right) < 1e-6) right = glm::cross(f, Vec3d(0, 0, -1));
  right = glm::normalize(right);
  const Vec3d v = glm::cross(right, f);
  const double ty = std::tan(glm::radians(c->fov_y_deg) / 2), tx = aspect * ty;
  double dist = 0;
  for (int k = 0; k < 8; ++k) {
    const Vec3d corner((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
    const Vec3d o = corner - centre;
    const double along = glm::dot(o, f);
    dist = std::max({dist, std::abs(glm::dot(o, right)) / tx - along, std::abs(glm::dot(o, v)) / ty - along,
                     0.05 - along});
  }
  c->look_at = centre;
  c->eye = centre + dist * d;
  return true;
}

}  // namespace

std::vector<Camera> AutoCameras(const scene::Scene& scene, const scene::TargetSet& targets,
                                const scene::SceneState& state, const AttentionSet* set, double aspect,
                                int per_target, int uv_set) {
  const std::size_t T = targets.targets.size();
  const bool attended = set && set->textures.size() == T;
  std::vector<std::vector<Sample>> per(T);
  std::vector<std::pair<double, std::size_t>> totals;
  for (std::size_t t = 0; t < T; ++t) {
    const AttentionTexture* tex = attended ? &set->textures[t] : nullptr;
    const double total = tex ? tex->Sum() : 0;
    if (tex && !(total > 0)) continue;
    SampleTarget(scene, targets.targets[t], state, tex, uv_set, &per[t]);
    if (total > 0) totals.push_back({total, t});
  }
  std::vector<Sample> all;
  for (const auto& p : per) all.insert(all.end(), p.begin(), p.end());
  std::vector<Camera> cameras;
  Camera whole;
  whole.name = "scene";
  if (Frame(all, attended ? 0.01 : 0.0, aspect, true, !attended, &whole)) cameras.push_back(whole);
  std::sort(totals.begin(), totals.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t i = 0; i < totals.size() && static_cast<int>(i) < per_target; ++i) {
    Camera c;
    c.name = targets.targets[totals[i].second].name;
    c.fov_y_deg = 30;
    if (Frame(per[totals[i].second], 0.05, aspect, false, false, &c)) cameras.push_back(c);
  }
  return cameras;
}

namespace {

// A tick's label: three significant digits, a sign where the scale is signed.
std::string TickLabel(double v, bool signed_scale) {
  char b[32];
  std::snprintf(b, sizeof b, signed_scale && v > 0 ? "+%.3g" : "%.3g", v);
  return b;
}

}  // namespace

Status DrawColorBar(const ColorBar& bar, RenderImage* image) {
  REGARD_CHECK(image->rgba.size() == static_cast<std::size_t>(image->width) * image->height * 4);
  if (!(bar.top > 0)) return InvalidArgument("colour bar: the top value must be above 0");
  REGARD_ASSIGN_OR_RETURN(detail::ImageIo * io, detail::ImageIoModule());
  // Sizes from the picture's height; the labels' widths from the font.
  const int font = std::max(10, static_cast<int>(std::lround(image->height / 30.0)));
  const int pad = font / 2, length = std::clamp(image->width / 4, 6 * font, 24 * font);
  // The bar's colours, column by column, blended in linear light over a grey surface as the
  // renderer blends the map (a difference: DifferenceColours).
  std::vector<std::array<std::uint8_t, 3>> colours;
  if (bar.difference) {
    REGARD_ASSIGN_OR_RETURN(colours, DifferenceColours(length, bar.opacity));
  } else {
    constexpr int kEntries = 256;
    std::vector<float> map;
    if (std::string e = io->ColormapTable(bar.colormap, kEntries, &map); !e.empty())
      return InvalidArgument("colour bar: colour map '" + bar.colormap + "': " + e);
    for (int i = 0; i < length; ++i) {
      const double u = static_cast<double>(i) / (length - 1), a = std::min(1.0, 4 * u) * bar.opacity;
      const auto entry = static_cast<std::size_t>(std::lround(u * (kEntries - 1)));
      std::array<std::uint8_t, 3>& out = colours.emplace_back();
      for (std::size_t c = 0; c < 3; ++c)
        out[c] = static_cast<std::uint8_t>(std::lround(
            255 * internal::EncodeSrgb((1 - a) * internal::kLegendGrey + a * map[3 * entry + c])));
    }
  }
  const double ticks[3] = {bar.difference ? -bar.top : 0.0, bar.difference ? 0.0 : bar.top / 2, bar.top};
  std::string labels[3];
  int label_w[3] = {}, caption_w = 0;
  for (int k = 0; k < 3; ++k) {
    labels[k] = TickLabel(ticks[k], bar.difference);
    if (std::string e = io->TextWidth(labels[k], font, &label_w[k]); !e.empty())
      return IoError("colour bar: " + e);
  }
  if (std::string e = io->TextWidth(bar.caption, font, &caption_w); !e.empty())
    return IoError("colour bar: " + e);
  const int inner = std::max(length + (label_w[0] + label_w[2]) / 2, caption_w);
  const int box_w = inner + 2 * pad, box_h = 3 * font + 3 * pad;
  if (box_w + 2 * pad > image->width || box_h + 2 * pad > image->height) return OkStatus();
  const int x0 = image->width - pad - box_w, y0 = image->height - pad - box_h;
  const int bar_x = x0 + pad + label_w[0] / 2, bar_y = y0 + pad + font + pad / 2;
  auto blend = [&](int x, int y, const double rgb[3], double a) {  // sRGB values, straight alpha
    std::uint8_t* px = &image->rgba[4 * (static_cast<std::size_t>(y) * image->width + x)];
    for (int c = 0; c < 3; ++c)
      px[c] = static_cast<std::uint8_t>(std::lround((1 - a) * px[c] + a * 255 * rgb[c]));
  };
  const double white[3] = {1, 1, 1}, ink[3] = {0.1, 0.1, 0.1};
  for (int y = y0; y < y0 + box_h; ++y)
    for (int x = x0; x < x0 + box_w; ++x) blend(x, y, white, 0.85);
  for (int i = 0; i < length; ++i) {
    std::uint8_t* px = &image->rgba[4 * (static_cast<std::size_t>(bar_y) * image->width + bar_x + i)];
    for (int y = 0; y < font; ++y, px += 4 * static_cast<std::size_t>(image->width))
      std::copy_n(colours[static_cast<std::size_t>(i)].begin(), 3, px);
  }
  for (int i = -1; i <= length; ++i)
    blend(bar_x + i, bar_y - 1, ink, 1), blend(bar_x + i, bar_y + font, ink, 1);
  for (int y = bar_y; y < bar_y + font; ++y) blend(bar_x - 1, y, ink, 1), blend(bar_x + length, y, ink, 1);
  // Ticks and their labels under the bar, the caption above it.
  const float text[3] = {0.1f, 0.1f, 0.1f};
  for (int k = 0; k < 3; ++k) {
    const int x = bar_x + (length - 1) * k / 2;
    for (int y = bar_y + font; y < bar_y + font + pad / 2 + 1; ++y) blend(x, y, ink, 1);
    const int lx = std::clamp(x - label_w[k] / 2, x0 + pad, x0 + box_w - pad - label_w[k]);
    if (std::string e = io->DrawText(image->width, image->height, &image->rgba, lx,
                                     bar_y + 2 * font + pad / 2, labels[k], font, text);
        !e.empty())
      return IoError("colour bar: " + e);
  }
  if (std::string e = io->DrawText(image->width, image->height, &image->rgba, x0 + pad,
                                   y0 + pad + font - font / 5, bar.caption, font, text);
      !e.empty())
    return IoError("colour bar: " + e);
  return OkStatus();
}

Status WriteRenderPng(const RenderImage& image, const std::string& path) {
  REGARD_CHECK(image.rgba.size() == static_cast<std::size_t>(image.width) * image.height * 4);
  REGARD_ASSIGN_OR_RETURN(detail::ImageIo * io, detail::ImageIoModule());
  const std::string e = io->WriteRgbaPng(path, image.width, image.height, image.rgba);
  return e.empty() ? OkStatus() : IoError(path + ": " + e);
}

Result<RenderImage> ReadRenderPng(const std::string& path) {
  REGARD_ASSIGN_OR_RETURN(detail::ImageIo * io, detail::ImageIoModule());
  RenderImage image;
  const std::string e = io->ReadRgbaPng(path, &image.width, &image.height, &image.rgba);
  if (!e.empty()) return IoError(path + ": " + e);
  return image;
}

Result<ImageDifference> CompareImages(const RenderImage& a, const RenderImage& b, int tolerance) {
  if (a.width != b.width || a.height != b.height)
    return InvalidArgument("the pictures differ in size: " + std::to_string(a.width) + " x " +
                           std::to_string(a.height) + " against " + std::to_string(b.width) + " x " +
                           std::to_string(b.height));
  const std::size_t n = static_cast<std::size_t>(a.width) * a.height;
  double sum = 0;
  std::size_t over = 0;
  for (std::size_t i = 0; i < n; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int{a.rgba[4 * i + c]} - int{b.rgba[4 * i + c]});
      sum += d, worst = std::max(worst, d);
    }
    over += worst > tolerance;
  }
  ImageDifference d;
  d.mean_abs = n ? sum / (3.0 * static_cast<double>(n)) : 0;
  d.share_over = n ? static_cast<double>(over) / static_cast<double>(n) : 0;
  return d;
}

}  // namespace regard::heatmap
