#include "regard/scene/state.h"

#include <algorithm>

namespace regard::scene {
namespace {

// The key interval of time t: k such that times[k] <= t < times[k+1], and the fraction in it.
void Locate(const std::vector<float>& times, double t, std::size_t* k, double* f) {
  if (t <= times.front() || times.size() == 1) {
    *k = 0, *f = 0;
    return;
  }
  if (t >= times.back()) {
    *k = times.size() - 1, *f = 0;
    return;
  }
  const auto it = std::upper_bound(times.begin(), times.end(), static_cast<float>(t));
  *k = static_cast<std::size_t>(it - times.begin()) - 1;
  const double t0 = times[*k], t1 = times[*k + 1];
  *f = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
}

// The channel's value at time t into out[0..components).
void Sample(const Channel& c, double t, double* out) {
  std::size_t k = 0;
  double f = 0;
  Locate(c.times, t, &k, &f);
  const auto n = static_cast<std::size_t>(c.components);
  const std::size_t last = c.times.size() - 1;
  if (c.interpolation == Interpolation::kCubicSpline) {
    // Keys hold (in-tangent, value, out-tangent); Hermite with tangents scaled by the interval.
    auto v = [&](std::size_t key, std::size_t part, std::size_t i) {
      return c.values[(3 * key + part) * n + i];
    };
    if (k >= last || f == 0) {
      for (std::size_t i = 0; i < n; ++i) out[i] = v(k, 1, i);
    } else {
      const double dt = c.times[k + 1] - c.times[k], f2 = f * f, f3 = f2 * f;
      for (std::size_t i = 0; i < n; ++i)
        out[i] = (2 * f3 - 3 * f2 + 1) * v(k, 1, i) + (f3 - 2 * f2 + f) * dt * v(k, 2, i) +
                 (-2 * f3 + 3 * f2) * v(k + 1, 1, i) + (f3 - f2) * dt * v(k + 1, 0, i);
    }
  } else if (c.interpolation == Interpolation::kStep || k >= last || f == 0) {
    for (std::size_t i = 0; i < n; ++i) out[i] = c.values[k * n + i];
  } else if (c.path == AnimatedPath::kRotation) {
    const float* a = &c.values[k * 4];
    const float* b = &c.values[(k + 1) * 4];
    const Quatd q = glm::slerp(Quatd(a[3], a[0], a[1], a[2]), Quatd(b[3], b[0], b[1], b[2]), f);
    out[0] = q.x, out[1] = q.y, out[2] = q.z, out[3] = q.w;
    return;
  } else {
    for (std::size_t i = 0; i < n; ++i)
      out[i] = (1 - f) * c.values[k * n + i] + f * c.values[(k + 1) * n + i];
  }
  if (c.path == AnimatedPath::kRotation) {
    const Quatd q = glm::normalize(Quatd(out[3], out[0], out[1], out[2]));
    out[0] = q.x, out[1] = q.y, out[2] = q.z, out[3] = q.w;
  }
}

Mat4d ToMatrix(const Rigid3d& r) { return LocalMatrix(r.translation, r.rotation, Vec3d(1.0)); }

Rigid3d PoseAt(const PoseTrack& track, Timestamp t) {
  const auto& ts = track.time;
  if (t <= ts.front()) return track.world_from_node.front();
  if (t >= ts.back()) return track.world_from_node.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin()) - 1;
  const double f = static_cast<double>(t - ts[k]) / static_cast<double>(ts[k + 1] - ts[k]);
  return Interpolate(track.world_from_node[k], track.world_from_node[k + 1], f);
}

}  // namespace

SceneState RestState(const Scene& scene) {
  SceneState s;
  Evaluate(scene, Motion{}, 0, &s);
  return s;
}

void Evaluate(const Scene& scene, const Motion& motion, Timestamp t, SceneState* state) {
  const std::size_t n = scene.nodes.size();
  // Local transforms and weights from the rest pose, then the animations.
  thread_local std::vector<Vec3d> translation, scale;
  thread_local std::vector<Quatd> rotation;
  translation.resize(n), scale.resize(n), rotation.resize(n);
  state->world_from_node.resize(n);
  state->morph_weights.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Node& node = scene.nodes[i];
    translation[i] = node.translation, rotation[i] = node.rotation, scale[i] = node.scale;
    std::vector<float>& w = state->morph_weights[i];
    if (node.mesh >= 0 && !scene.meshes[node.mesh].morph_weights.empty()) {
      w = scene.meshes[node.mesh].morph_weights;
      for (std::size_t k = 0; k < w.size() && k < node.morph_weights.size(); ++k)
        w[k] = node.morph_weights[k];
    } else {
      w.clear();
    }
  }
  double at = ToSeconds(t - motion.animation_start);
  std::vector<double> v;
  for (const Animation& a : scene.animations) {
    double local = at;
    if (motion.loop && a.duration_s > 0) local = at - std::floor(at / a.duration_s) * a.duration_s;
    for (const Channel& c : a.channels) {
      v.resize(static_cast<std::size_t>(c.components));
      Sample(c, local, v.data());
      const auto i = static_cast<std::size_t>(c.node);
      switch (c.path) {
        case AnimatedPath::kTranslation:
          translation[i] = {v[0], v[1], v[2]};
          break;
        case AnimatedPath::kRotation:
          rotation[i] = Quatd(v[3], v[0], v[1], v[2]);
          break;
        case AnimatedPath::kScale:
          scale[i] = {v[0], v[1], v[2]};
          break;
        case AnimatedPath::kWeights:
          for (std::size_t k = 0; k < v.size() && k < state->morph_weights[i].size(); ++k)
            state->morph_weights[i][k] = static_cast<float>(v[k]);
          break;
      }
    }
  }
  // World transforms, parents first (a depth-first walk from the roots; tracked nodes replace
  // their world transform).
  thread_local std::vector<int> tracked;
  tracked.assign(n, -1);
  for (std::size_t k = 0; k < motion.tracks.size(); ++k)
    if (motion.tracks[k].node >= 0 && !motion.tracks[k].time.empty())
      tracked[static_cast<std::size_t>(motion.tracks[k].node)] = static_cast<int>(k);
  thread_local std::vector<int> stack;
  stack.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (scene.nodes[i].parent < 0) stack.push_back(static_cast<int>(i));
  while (!stack.empty()) {
    const auto i = static_cast<std::size_t>(stack.back());
    stack.pop_back();
    const Node& node = scene.nodes[i];
    if (tracked[i] >= 0) {
      state->world_from_node[i] = ToMatrix(PoseAt(motion.tracks[static_cast<std::size_t>(tracked[i])], t)) *
                                  LocalMatrix(Vec3d(0.0), Quatd(1, 0, 0, 0), scale[i]);
    } else {
      const Mat4d local = LocalMatrix(translation[i], rotation[i], scale[i]);
      state->world_from_node[i] =
          node.parent >= 0 ? state->world_from_node[static_cast<std::size_t>(node.parent)] * local : local;
    }
    stack.insert(stack.end(), node.children.begin(), node.children.end());
  }
}

bool IsDeformable(const Scene& scene, int node) {
  const Node& n = scene.nodes[static_cast<std::size_t>(node)];
  if (n.mesh < 0) return false;
  const Mesh& m = scene.meshes[static_cast<std::size_t>(n.mesh)];
  return (n.skin >= 0 && !m.joints.empty()) || !m.morph_deltas.empty();
}

void WorldPositions(const Scene& scene, const SceneState& state, int node, std::vector<Vec3f>* out) {
  const Node& n = scene.nodes[static_cast<std::size_t>(node)];
  const Mesh& m = scene.meshes[static_cast<std::size_t>(n.mesh)];
  const std::size_t nv = m.positions.size();
  out->resize(nv);
  const std::vector<float>& w = state.morph_weights[static_cast<std::size_t>(node)];
  auto morphed = [&](std::size_t v) {
    Vec3d p(m.positions[v]);
    for (std::size_t t = 0; t < m.morph_deltas.size() && t < w.size(); ++t)
      if (w[t] != 0) p += static_cast<double>(w[t]) * Vec3d(m.morph_deltas[t][v]);
    return p;
  };
  if (n.skin >= 0 && !m.joints.empty()) {
    const Skin& skin = scene.skins[static_cast<std::size_t>(n.skin)];
    thread_local std::vector<Mat4d> joint;
    joint.resize(skin.joints.size());
    for (std::size_t j = 0; j < joint.size(); ++j)
      joint[j] = state.world_from_node[static_cast<std::size_t>(skin.joints[j])] * skin.inverse_bind[j];
    for (std::size_t v = 0; v < nv; ++v) {
      Mat4d sm(0.0);
      for (int k = 0; k < 4; ++k)
        if (m.weights[v][k] != 0) sm += static_cast<double>(m.weights[v][k]) * joint[m.joints[v][k]];
      (*out)[v] = Vec3f(Vec3d(sm * glm::dvec4(morphed(v), 1.0)));
    }
    return;
  }
  const Mat4d& world = state.world_from_node[static_cast<std::size_t>(node)];
  for (std::size_t v = 0; v < nv; ++v) (*out)[v] = Vec3f(Vec3d(world * glm::dvec4(morphed(v), 1.0)));
}

}  // namespace regard::scene
