#include "baker.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "../event_kernel.h"
#include "../texel_surface.h"
#include "context.h"

namespace regard::heatmap::gl {
namespace {

constexpr int kFlushEvents = 64;  // events summed in float before the double sum takes them over

constexpr char kSplatVs[] = R"(#version 450
layout(location = 0) in vec3 position;  // the mesh's frame
layout(location = 1) in vec2 uv;
layout(location = 2) in vec3 normal;    // the triangle's, the mesh's frame
uniform mat4 world_from_node;
uniform mat3 normal_from_node;          // the cofactor matrix: keeps the counter-clockwise front
out vec3 world;
out vec3 world_normal;
void main() {
  world = (world_from_node * vec4(position, 1.0)).xyz;
  world_normal = normal_from_node * normal;
  gl_Position = vec4(uv * 2.0 - 1.0, 0.0, 1.0);  // texel (x, y) at UV ((x + 0.5) / res, ...)
}
)";

constexpr char kSplatFs[] = R"(#version 450
in vec3 world;
in vec3 world_normal;
uniform vec3 por;         // the point of regard
uniform vec3 gaze;        // the line of sight (unit)
uniform float along;      // 1 − σ²/σ∥² (0: isotropic)
uniform float cut2;       // (k σ)²
uniform float inv2s2;     // 1 / (2 σ²)
uniform float duration;   // seconds
uniform int eyes;
uniform vec3 eye[2];
uniform int shadow;       // 1: test each eye's depth map
uniform mat4 eye_clip[2];
uniform sampler2D depth[2];
uniform float footprint[2];
uniform int map_size;
out float attention;
void main() {
  vec3 d = world - por;
  float a = dot(d, gaze);
  float r2 = dot(d, d) - along * a * a;
  if (r2 > cut2) discard;
  vec3 n = normalize(world_normal);
  bool seen = false;
  for (int j = 0; j < eyes && !seen; ++j) {
    vec3 to_eye = eye[j] - world;
    float facing = dot(n, to_eye);  // cos · distance
    if (!(facing > 0.0)) continue;  // a back face for this eye
    if (shadow != 0) {
      vec4 q = eye_clip[j] * vec4(world, 1.0);
      if (!(q.w > 0.0)) continue;
      ivec2 px = clamp(ivec2((q.xy / q.w * 0.5 + 0.5) * float(map_size)), ivec2(0), ivec2(map_size - 1));
      float r = length(to_eye);
      // The CPU baker's bias: footprint · (0.5 + (1 − cos²)/cos) at x, cos ≥ 0.03.
      float c = max(facing, 0.03 * r);
      float bias = r * (1e-4 + footprint[j] * (0.5 + (r * r - c * c) / (c * r)));
      if (r > texelFetch(depth[j], px, 0).r + bias) continue;
    }
    seen = true;
  }
  if (!seen) discard;
  attention = duration * exp(-r2 * inv2s2);
}
)";

constexpr char kDepthVs[] = R"(#version 450
layout(location = 0) in vec3 position;
uniform mat4 world_from_node;
uniform mat4 clip_from_world;
out vec3 world;
void main() {
  world = (world_from_node * vec4(position, 1.0)).xyz;
  gl_Position = clip_from_world * vec4(world, 1.0);
}
)";

constexpr char kDepthFs[] = R"(#version 450
in vec3 world;
uniform vec3 eye;
out float distance_to_eye;
void main() { distance_to_eye = length(world - eye); }
)";

glm::mat4 ToFloat(const scene::Mat4d& m) { return glm::mat4(m); }

class GlBaker : public Baker {
 public:
  ~GlBaker() override {
    for (Target& t : textures_) glDeleteFramebuffers(1, &t.fbo), glDeleteTextures(1, &t.texture);
    for (Mesh& m : meshes_)
      glDeleteBuffers(1, &m.splat), glDeleteBuffers(1, &m.depth), glDeleteBuffers(1, &m.index),
          glDeleteVertexArrays(1, &m.splat_vao), glDeleteVertexArrays(1, &m.depth_vao);
    for (Map& m : maps_)
      glDeleteFramebuffers(1, &m.fbo), glDeleteTextures(1, &m.distance), glDeleteRenderbuffers(1, &m.z);
    glDeleteProgram(splat_), glDeleteProgram(depth_);
  }

  static Result<std::unique_ptr<Baker>> Create(const scene::Scene& scene, const scene::TargetSet& targets,
                                               const scene::Motion* motion, const BakeOptions& o) {
    REGARD_ASSIGN_OR_RETURN(Context * context, Context::ForThisThread());
    std::unique_ptr<GlBaker> b(new GlBaker);
    b->context_ = context;
    b->scene_ = &scene, b->targets_ = &targets, b->motion_ = motion, b->options_ = o;
    REGARD_ASSIGN_OR_RETURN(b->splat_, BuildProgram("splat", {{GL_VERTEX_SHADER, "splat.vert", kSplatVs},
                                                              {GL_FRAGMENT_SHADER, "splat.frag", kSplatFs}}));
    REGARD_ASSIGN_OR_RETURN(b->depth_, BuildProgram("depth", {{GL_VERTEX_SHADER, "depth.vert", kDepthVs},
                                                              {GL_FRAGMENT_SHADER, "depth.frag", kDepthFs}}));
    b->meshes_.resize(scene.meshes.size());
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) b->Upload(m);
    for (const scene::Target& t : targets.targets) REGARD_RETURN_IF_ERROR(b->AddTarget(t));
    for (Map& m : b->maps_) REGARD_RETURN_IF_ERROR(b->MakeMap(&m));
    REGARD_RETURN_IF_ERROR(CheckGl("gl baker: set-up"));
    return std::unique_ptr<Baker>(std::move(b));
  }

  std::string backend() const override { return "gl (" + context_->renderer() + ")"; }

  std::vector<std::uint8_t> Coverage(std::size_t i) const override { return textures_[i].coverage; }

  BakeStats Bake(const std::vector<ViewingEvent>& events, AttentionSet* out) override {
    BakeStats stats;
    const std::vector<scene::Target>& targets = targets_->targets;
    if (out->textures.empty())
      for (std::size_t t = 0; t < targets.size(); ++t) {
        out->names.push_back(targets[t].name);
        out->textures.emplace_back(textures_[t].resolution);
      }
    scene::SceneState state = scene::RestState(*scene_);
    const AttentionModel& model = options_.model;
    const double k = model.cutoff_sigmas;
    const bool shadow = options_.visibility == Visibility::kShadowMap;
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    int since_flush = 0;
    for (std::size_t ei = 0; ei < events.size(); ++ei) {
      ReportAt(ei);
      const ViewingEvent& e = events[ei];
      if (!internal::Bakeable(e)) continue;
      ++stats.events;
      internal::EventKernel g;
      if (!internal::KernelOf(e, model, &g)) continue;
      const Vec3d p = g.p;
      const Vec3d* eyes = g.eyes;
      const int n_eyes = g.n_eyes;
      const double sigma = g.sigma, sigma_along = g.sigma_along, reach = g.reach;
      if (motion_) scene::Evaluate(*scene_, *motion_, e.start + e.duration / 2, &state);
      // The target nodes the support reaches.
      std::vector<std::pair<std::size_t, int>> draws;
      for (std::size_t t = 0; t < targets.size(); ++t)
        for (int node : targets[t].nodes) {
          const scene::Mat4d& w = state.world_from_node[static_cast<std::size_t>(node)];
          const Mesh& m = meshes_[static_cast<std::size_t>(targets[t].mesh)];
          const glm::dmat3 lin(w);
          const double s = std::max({glm::length(lin[0]), glm::length(lin[1]), glm::length(lin[2])});
          if (glm::distance(Vec3d(w * glm::dvec4(m.centre, 1.0)), p) <= m.radius * s + reach)
            draws.push_back({t, node});
        }
      if (draws.empty()) continue;
      ++stats.baked;
      bool use_maps = shadow;
      if (shadow) {
        for (int j = 0; j < n_eyes && use_maps; ++j)
          use_maps = RenderMap(&maps_[j], state, eyes[j], p, reach);
        if (use_maps)
          stats.shadow_maps += static_cast<std::size_t>(n_eyes);
        else
          ++stats.exact_fallbacks;  // an eye inside the support: facing only, as no cone holds it
      }
      glUseProgram(splat_);
      Uniform("por", p), Uniform("gaze", g.gaze);
      glUniform1f(Loc("along"), static_cast<float>(1 - sigma * sigma / (sigma_along * sigma_along)));
      glUniform1f(Loc("cut2"), static_cast<float>(k * k * sigma * sigma));
      glUniform1f(Loc("inv2s2"), static_cast<float>(1 / (2 * sigma * sigma)));
      glUniform1f(Loc("duration"), static_cast<float>(e.duration_s()));
      glUniform1i(Loc("eyes"), n_eyes);
      const glm::vec3 ev[2] = {glm::vec3(eyes[0]), glm::vec3(eyes[n_eyes - 1])};
      glUniform3fv(Loc("eye"), 2, glm::value_ptr(ev[0]));
      glUniform1i(Loc("shadow"), use_maps ? 1 : 0);
      if (use_maps) {
        const glm::mat4 clip[2] = {maps_[0].clip, maps_[n_eyes - 1].clip};
        glUniformMatrix4fv(Loc("eye_clip"), 2, GL_FALSE, glm::value_ptr(clip[0]));
        const float fp[2] = {maps_[0].footprint, maps_[n_eyes - 1].footprint};
        glUniform1fv(Loc("footprint"), 2, fp);
        glUniform1i(Loc("map_size"), options_.shadow_map_resolution);
        const GLint units[2] = {0, 1};
        glUniform1iv(Loc("depth"), 2, units);
        for (int j = 0; j < 2; ++j) {
          glActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(j));
          glBindTexture(GL_TEXTURE_2D, maps_[j < n_eyes ? j : 0].distance);
        }
      }
      glEnable(GL_BLEND);
      glBlendFunc(GL_ONE, GL_ONE);
      for (const auto& [t, node] : draws) {
        Target& tg = textures_[t];
        const Mesh& m = meshes_[static_cast<std::size_t>(targets[t].mesh)];
        const scene::Mat4d& w = state.world_from_node[static_cast<std::size_t>(node)];
        const glm::dmat3 lin(w);
        const glm::dmat3 cof = glm::determinant(lin) * glm::transpose(glm::inverse(lin));
        glBindFramebuffer(GL_FRAMEBUFFER, tg.fbo);
        glViewport(0, 0, tg.resolution, tg.resolution);
        glUniformMatrix4fv(Loc("world_from_node"), 1, GL_FALSE, glm::value_ptr(ToFloat(w)));
        glUniformMatrix3fv(Loc("normal_from_node"), 1, GL_FALSE, glm::value_ptr(glm::mat3(cof)));
        glBindVertexArray(m.splat_vao);
        glDrawArrays(GL_TRIANGLES, 0, m.splat_vertices);
        tg.dirty = true;
      }
      glDisable(GL_BLEND);
      if (++since_flush == kFlushEvents) Flush(out, &stats), since_flush = 0;
    }
    Flush(out, &stats);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    ReportEnd(events.size());
    return stats;
  }

 private:
  struct Mesh {
    GLuint splat = 0, splat_vao = 0;  // target meshes: triangle soup of position, uv, normal
    GLsizei splat_vertices = 0;
    GLuint depth = 0, index = 0, depth_vao = 0;  // every mesh: positions and its opaque triangles
    GLsizei depth_indices = 0;
    Vec3d centre{0.0};
    double radius = 0;
  };
  struct Target {
    int resolution = 0;
    GLuint texture = 0, fbo = 0;
    bool dirty = false;
    std::vector<std::uint8_t> coverage;
  };
  struct Map {
    GLuint distance = 0, z = 0, fbo = 0;
    glm::mat4 clip{1.0f};
    float footprint = 0;
  };

  GlBaker() = default;

  GLint Loc(const char* name) const { return glGetUniformLocation(splat_, name); }
  void Uniform(const char* name, const Vec3d& v) const {
    glUniform3f(Loc(name), static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z));
  }

  void Upload(std::size_t mi) {
    const scene::Mesh& mesh = scene_->meshes[mi];
    Mesh& m = meshes_[mi];
    Vec3d lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    for (const Vec3f& v : mesh.positions) lo = glm::min(lo, Vec3d(v)), hi = glm::max(hi, Vec3d(v));
    m.centre = 0.5 * (lo + hi);
    for (const Vec3f& v : mesh.positions) m.radius = std::max(m.radius, glm::distance(Vec3d(v), m.centre));
    // Occluders: every triangle but those of see-through materials (glass: rays pass it).
    std::vector<std::uint32_t> opaque;
    for (const scene::Primitive& pr : mesh.primitives) {
      const bool clear =
          pr.material >= 0 && scene_->materials[static_cast<std::size_t>(pr.material)].see_through;
      if (clear) continue;
      for (std::uint32_t t = pr.first_triangle; t < pr.first_triangle + pr.triangle_count; ++t)
        for (int c = 0; c < 3; ++c) opaque.push_back(mesh.indices[3 * t + c]);
    }
    if (mesh.primitives.empty()) opaque = mesh.indices;
    glGenVertexArrays(1, &m.depth_vao);
    glBindVertexArray(m.depth_vao);
    glGenBuffers(1, &m.depth);
    glBindBuffer(GL_ARRAY_BUFFER, m.depth);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.positions.size() * sizeof(Vec3f)),
                 mesh.positions.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vec3f), nullptr);
    glGenBuffers(1, &m.index);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.index);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(opaque.size() * 4), opaque.data(),
                 GL_STATIC_DRAW);
    m.depth_indices = static_cast<GLsizei>(opaque.size());
    glBindVertexArray(0);
  }

  Status AddTarget(const scene::Target& t) {
    const scene::Mesh& mesh = scene_->meshes[static_cast<std::size_t>(t.mesh)];
    Mesh& m = meshes_[static_cast<std::size_t>(t.mesh)];
    const int uv_set = options_.uv_set;
    if (!m.splat) {
      // Triangle soup with the flat normal of each triangle (the CPU baker's texel normals).
      std::vector<float> v;
      const std::vector<Vec2f>& uv = mesh.uv[uv_set];
      for (std::size_t tri = 0; tri < mesh.triangle_count() && !uv.empty(); ++tri) {
        const std::uint32_t* i = &mesh.indices[3 * tri];
        if (!IsFinite(uv[i[0]]) || !IsFinite(uv[i[1]]) || !IsFinite(uv[i[2]])) continue;
        const Vec3d p0(mesh.positions[i[0]]), p1(mesh.positions[i[1]]), p2(mesh.positions[i[2]]);
        const Vec3d n = glm::cross(p1 - p0, p2 - p0);
        if (!(glm::length(n) > 0)) continue;
        const Vec3f nf(glm::normalize(n));
        for (int c = 0; c < 3; ++c) {
          const Vec3f& p = mesh.positions[i[c]];
          v.insert(v.end(), {p.x, p.y, p.z, uv[i[c]].x, uv[i[c]].y, nf.x, nf.y, nf.z});
        }
      }
      glGenVertexArrays(1, &m.splat_vao);
      glBindVertexArray(m.splat_vao);
      glGenBuffers(1, &m.splat);
      glBindBuffer(GL_ARRAY_BUFFER, m.splat);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(),
                   GL_STATIC_DRAW);
      const GLsizei stride = 8 * sizeof(float);
      glEnableVertexAttribArray(0);
      glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
      glEnableVertexAttribArray(1);
      glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
      glEnableVertexAttribArray(2);
      glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(5 * sizeof(float)));
      glBindVertexArray(0);
      m.splat_vertices = static_cast<GLsizei>(v.size() / 8);
    }
    Target tg;
    tg.resolution = options_.resolution > 0 ? options_.resolution : internal::AutoResolution(mesh, options_);
    tg.coverage = internal::CoverageOf(internal::BuildTexelSurface(mesh, tg.resolution, uv_set));
    glGenTextures(1, &tg.texture);
    glBindTexture(GL_TEXTURE_2D, tg.texture);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_R32F, tg.resolution, tg.resolution);
    const float zero = 0.0f;
    glClearTexImage(tg.texture, 0, GL_RED, GL_FLOAT, &zero);
    glGenFramebuffers(1, &tg.fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, tg.fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tg.texture, 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      return Internal("gl baker: the R32F attention texture of " + t.name + " cannot be rendered to");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    textures_.push_back(std::move(tg));
    return CheckGl("gl baker: target " + t.name);
  }

  Status MakeMap(Map* m) {
    const int n = options_.shadow_map_resolution;
    glGenTextures(1, &m->distance);
    glBindTexture(GL_TEXTURE_2D, m->distance);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_R32F, n, n);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glGenRenderbuffers(1, &m->z);
    glBindRenderbuffer(GL_RENDERBUFFER, m->z);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, n, n);
    glGenFramebuffers(1, &m->fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, m->fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, m->distance, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m->z);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      return Internal("gl baker: the depth map cannot be rendered to");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return CheckGl("gl baker: depth maps");
  }

  // One eye's map over the cone around the support (as the CPU baker's): each pixel holds the
  // distance from the eye to the nearest opaque surface. False where the eye is (nearly) inside
  // the support.
  bool RenderMap(Map* m, const scene::SceneState& state, const Vec3d& eye, const Vec3d& p, double reach) {
    const double D = glm::distance(eye, p);
    if (!(reach < 0.95 * D)) return false;
    const int n = options_.shadow_map_resolution;
    const double sin_half = reach / D, tan_half = sin_half / std::sqrt(1 - sin_half * sin_half);
    const Vec3d axis = (p - eye) / D;
    const Vec3d helper = std::abs(axis.y) < 0.9 ? Vec3d(0, 1, 0) : Vec3d(1, 0, 0);
    const double far = D + reach + 1e-3, near = std::max(1e-3, 1e-4 * far);
    const glm::dmat4 view = glm::lookAt(eye, p, glm::cross(glm::normalize(glm::cross(axis, helper)), axis));
    const glm::dmat4 proj = glm::perspective(2 * std::atan(tan_half), 1.0, near, far);
    m->clip = glm::mat4(proj * view);
    m->footprint = static_cast<float>(2 * tan_half / n);
    glBindFramebuffer(GL_FRAMEBUFFER, m->fbo);
    glViewport(0, 0, n, n);
    const float clear[4] = {static_cast<float>(far), 0, 0, 0};
    glClearBufferfv(GL_COLOR, 0, clear);
    glClear(GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glUseProgram(depth_);
    glUniformMatrix4fv(glGetUniformLocation(depth_, "clip_from_world"), 1, GL_FALSE, glm::value_ptr(m->clip));
    glUniform3f(glGetUniformLocation(depth_, "eye"), static_cast<float>(eye.x), static_cast<float>(eye.y),
                static_cast<float>(eye.z));
    const GLint model = glGetUniformLocation(depth_, "world_from_node");
    // View-frustum culling (the paper's section 6.1): only nodes whose bounding sphere meets the
    // cone, in front of the eye and nearer than its far end.
    const double cos_half = std::sqrt(1 - sin_half * sin_half);
    for (std::size_t node = 0; node < scene_->nodes.size(); ++node) {
      const int mi = scene_->nodes[node].mesh;
      if (mi < 0) continue;
      const Mesh& mesh = meshes_[static_cast<std::size_t>(mi)];
      if (!mesh.depth_indices) continue;
      const scene::Mat4d& w = state.world_from_node[node];
      const glm::dmat3 lin(w);
      const double r =
          mesh.radius * std::max({glm::length(lin[0]), glm::length(lin[1]), glm::length(lin[2])});
      const Vec3d v = Vec3d(w * glm::dvec4(mesh.centre, 1.0)) - eye;
      const double along = glm::dot(v, axis), off = std::sqrt(std::max(0.0, glm::dot(v, v) - along * along));
      if (along + r < 0 || glm::length(v) - r > far || off * cos_half - along * sin_half > r) continue;
      glUniformMatrix4fv(model, 1, GL_FALSE, glm::value_ptr(ToFloat(state.world_from_node[node])));
      glBindVertexArray(mesh.depth_vao);
      glDrawElements(GL_TRIANGLES, mesh.depth_indices, GL_UNSIGNED_INT, nullptr);
    }
    glDisable(GL_DEPTH_TEST);
    return true;
  }

  // The touched textures into the double sums, then cleared.
  void Flush(AttentionSet* out, BakeStats* stats) {
    std::vector<float> v;
    const float zero = 0.0f;
    for (std::size_t t = 0; t < textures_.size(); ++t) {
      Target& tg = textures_[t];
      if (!tg.dirty) continue;
      const int r = tg.resolution;
      v.resize(static_cast<std::size_t>(r) * r);
      glBindTexture(GL_TEXTURE_2D, tg.texture);
      glGetTexImage(GL_TEXTURE_2D, 0, GL_RED, GL_FLOAT, v.data());
      for (int y = 0; y < r; ++y)
        for (int x = 0; x < r; ++x)
          if (const float a = v[static_cast<std::size_t>(y) * r + x]; a != 0)
            out->textures[t].Add(x, y, a), ++stats->texel_updates;
      glClearTexImage(tg.texture, 0, GL_RED, GL_FLOAT, &zero);
      tg.dirty = false;
    }
  }

  Context* context_ = nullptr;  // this thread's (Context::ForThisThread), outlives the baker
  const scene::Scene* scene_ = nullptr;
  const scene::TargetSet* targets_ = nullptr;
  const scene::Motion* motion_ = nullptr;
  BakeOptions options_;
  GLuint splat_ = 0, depth_ = 0;
  std::vector<Mesh> meshes_;
  std::vector<Target> textures_;
  Map maps_[2];
};

}  // namespace

Result<std::unique_ptr<Baker>> MakeGlBaker(const scene::Scene& scene, const scene::TargetSet& targets,
                                           const scene::Motion* motion, const BakeOptions& options) {
  if (std::string e = options.Check(); !e.empty()) return InvalidArgument("bake options: " + e);
  if (options.visibility == Visibility::kExact)
    return Unsupported(
        "the gl baker has depth maps, not exact rays: use --visibility shadowmap, or --backend cpu");
  if (options.model.kernel != Kernel::kGaussian3d)
    return Unsupported("the gl baker bakes the 3D Gaussian only: the cone kernel is the cpu baker's");
  if (options.whole_uv_space) return Unsupported("the paper baseline (whole UV space) is the cpu baker's");
  return GlBaker::Create(scene, targets, motion, options);
}

}  // namespace regard::heatmap::gl
