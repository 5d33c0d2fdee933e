#include "renders.h"

#include "regard/core/files.h"
#include "report.h"

namespace regard::studies::internal {

namespace fs = std::filesystem;

Renders::Renders(const Study& study, const scene::Scene& scene, const scene::TargetSet& targets,
                 const std::vector<std::vector<std::uint8_t>>& coverage, const heatmap::AttentionSet* shared)
    : scene_(scene), targets_(targets), coverage_(coverage), close_ups_(study.render_targets) {
  if (!study.renders) {
    why_ = "off (outputs.renders: false)";
    return;
  }
  heatmap::RenderOptions o;
  o.width = study.render_width, o.height = study.render_height;
  o.color = study.pipeline.color;
  o.uv_set = study.pipeline.bake.uv_set;
  o.scene_colors = study.render_scene_colors;
  color_ = o.color, opacity_ = o.opacity, uv_set_ = o.uv_set;
  aspect_ = static_cast<double>(o.width) / o.height;
  auto r = heatmap::Renderer::Create(scene, targets, o);
  if (!r.ok()) {
    why_ = r.status().message();
    return;
  }
  renderer_ = std::move(*r);
  rest_ = scene::RestState(scene);
  // The colour bars need a font: without one the pictures go without them, and the pages say so.
  heatmap::RenderImage probe;
  probe.width = o.width, probe.height = o.height;
  probe.rgba.assign(static_cast<std::size_t>(o.width) * o.height * 4, 255);
  heatmap::ColorBar bar;
  bar.colormap = o.color.colormap, bar.top = 1, bar.caption = "attention, s per texel";
  if (Status b = heatmap::DrawColorBar(bar, &probe); !b.ok())
    bars_why_ = "no colour bars (" + b.message() + ")";
  // AutoCameras' first camera frames the whole attended scene (there is one whenever any is).
  if (!shared) return;
  const std::vector<heatmap::Camera> whole =
      heatmap::AutoCameras(scene, targets, rest_, shared, aspect_, 0, uv_set_);
  if (!whole.empty()) scene_camera_ = whole.front();
}

std::string Renders::Note() const {
  const std::string& why = !why_.empty() ? why_ : bars_why_;
  return why.empty() ? std::string() : "<p class=\"note\">Reviewer renders: " + Escape(why) + ".</p>";
}

std::vector<heatmap::Camera> Renders::CamerasFor(const heatmap::AttentionSet& set) const {
  std::vector<heatmap::Camera> cameras;
  if (!renderer_) return cameras;
  if (scene_camera_) cameras.push_back(*scene_camera_);
  const std::vector<heatmap::Camera> own =
      heatmap::AutoCameras(scene_, targets_, rest_, &set, aspect_, close_ups_, uv_set_);
  if (!own.empty()) cameras.insert(cameras.end(), own.begin() + (scene_camera_ ? 1 : 0), own.end());
  return cameras;
}

Result<std::vector<Picture>> Renders::Write(const heatmap::AttentionSet& set, double top, bool difference,
                                            const std::string& caption,
                                            const std::vector<heatmap::Camera>& cameras,
                                            const fs::path& dir) {
  std::vector<Picture> pictures;
  if (!renderer_ || cameras.empty()) return pictures;
  if (!difference && !(top > 0)) top = heatmap::TopValue(set, color_);
  REGARD_RETURN_IF_ERROR(difference ? renderer_->SetDifference(set, top, coverage_)
                                    : renderer_->SetAttention(&set, top, coverage_));
  heatmap::ColorBar bar;
  bar.colormap = color_.colormap, bar.difference = difference, bar.top = top, bar.caption = caption;
  bar.opacity = opacity_;
  std::error_code ec;
  fs::create_directories(dir, ec);
  for (const heatmap::Camera& c : cameras) {
    REGARD_ASSIGN_OR_RETURN(heatmap::RenderImage image, renderer_->Render(c, rest_));
    if (top > 0 && bars_why_.empty()) REGARD_RETURN_IF_ERROR(heatmap::DrawColorBar(bar, &image));
    pictures.push_back({dir / (SafeFileName(c.name) + (difference ? ".diff.png" : ".png")), c.name});
    REGARD_RETURN_IF_ERROR(heatmap::WriteRenderPng(image, pictures.back().file.string()));
  }
  return pictures;
}

std::string Renders::Figures(const std::vector<Picture>& pictures, int width) {
  std::string html;
  for (const Picture& p : pictures) {
    auto png = ReadWholeFile(p.file);
    if (!png.ok()) continue;
    html += "<figure>" + PngImage(*png, p.caption, width, false) + "<figcaption>" + Escape(p.caption) +
            "</figcaption></figure>";
  }
  return html;
}

}  // namespace regard::studies::internal
