// The reviewer renders of a study's pages (internal to studies/): the heat-mapped scene drawn on the
// headless OpenGL context where one is available, each picture with its colour bar. The summary's
// pages (subgroups, comparisons) take their scene picture from one camera chosen from everyone's
// attention, so that any two of them show the same view; a participant's page (its own report
// stage, which knows no one else) frames that participant's own attention. Each page's close-ups
// are of the targets its own map holds the most of (a participant's, a subgroup's, or where a
// comparison's sides differ most).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/heatmap/render.h"
#include "regard/scene/scene.h"
#include "regard/scene/state.h"
#include "regard/scene/targets.h"
#include "regard/studies/study.h"

namespace regard::studies::internal {

// A reviewer render and its caption on a page.
struct Picture {
  std::filesystem::path file;
  std::string caption;
};

// One renderer: its OpenGL context is the creating thread's, so every call must come from that
// thread. Without OpenGL (or with outputs.renders off) it makes no pictures and says why.
class Renders {
 public:
  // scene, targets and coverage (per target: its charts' texels) must outlive it. `shared`: the
  // attention every page's scene picture frames (everyone's); null: each page frames its own map.
  Renders(const Study& study, const scene::Scene& scene, const scene::TargetSet& targets,
          const std::vector<std::vector<std::uint8_t>>& coverage, const heatmap::AttentionSet* shared);
  const std::string& why() const { return why_; }            // why there are none ("" where there are)
  const std::string& bars_why() const { return bars_why_; }  // why they have no colour bars
  // The line a page says it in ("" where there are pictures with bars).
  std::string Note() const;

  // The cameras of a page whose map (for a difference: its Magnitude) is `set`: the scene view (the
  // shared one, or the set's own), then the close-ups of the outputs.render_targets targets it holds
  // the most of.
  std::vector<heatmap::Camera> CamerasFor(const heatmap::AttentionSet& set) const;

  // `set` (or a signed difference) from each camera into dir/<camera>.png (.diff.png), each with a
  // colour bar captioned `caption`; top as the Renderer's (≤ 0: the set's own). The pictures,
  // captioned with the cameras' names; none where renders are off.
  Result<std::vector<Picture>> Write(const heatmap::AttentionSet& set, double top, bool difference,
                                     const std::string& caption, const std::vector<heatmap::Camera>& cameras,
                                     const std::filesystem::path& dir);

  // The pictures as figures for a page, each `width` pixels wide, with their captions.
  static std::string Figures(const std::vector<Picture>& pictures, int width);

 private:
  const scene::Scene& scene_;
  const scene::TargetSet& targets_;
  const std::vector<std::vector<std::uint8_t>>& coverage_;
  int close_ups_ = 0, uv_set_ = 0;
  double aspect_ = 1, opacity_ = 0;
  heatmap::ColorOptions color_;
  std::unique_ptr<heatmap::Renderer> renderer_;
  std::optional<heatmap::Camera> scene_camera_;
  scene::SceneState rest_;
  std::string why_, bars_why_;
};

}  // namespace regard::studies::internal
