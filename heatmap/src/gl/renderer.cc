// The reviewer renderer on the headless context (see regard/heatmap/render.h).
#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <map>

#include "../image_io_module.h"
#include "../texel_surface.h"
#include "context.h"
#include "regard/heatmap/render.h"
#include "regard/heatmap/seams.h"

namespace regard::heatmap::gl {
namespace {

constexpr int kColormapEntries = 256;

constexpr char kShadeVs[] = R"(#version 450
layout(location = 0) in vec3 position;  // the mesh's frame (or the world, for deformed nodes)
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv0;
layout(location = 3) in vec2 uv1;
uniform mat4 world_from_node;
uniform mat3 normal_from_node;
uniform mat4 clip_from_world;
out vec3 world;
out vec3 world_normal;
out vec2 tex0;
out vec2 tex1;
void main() {
  world = (world_from_node * vec4(position, 1.0)).xyz;
  world_normal = normal_from_node * normal;
  tex0 = uv0;
  tex1 = uv1;
  gl_Position = clip_from_world * vec4(world, 1.0);
}
)";

constexpr char kShadeFs[] = R"(#version 450
in vec3 world;
in vec3 world_normal;
in vec2 tex0;
in vec2 tex1;
uniform vec3 camera;
uniform vec3 up;
uniform vec4 base_color;      // linear RGB, alpha
uniform int has_texture;
uniform int texture_uv;       // 0 or 1
uniform sampler2D base_texture;  // sRGB: sampled as linear
uniform int has_heat;
uniform int heat_uv;
uniform sampler2D heat;       // attention, seconds (R32F)
uniform sampler1D colormap;   // linear RGB
uniform int signed_heat;      // 1: a difference around 0, through the diverging map
uniform float inv_top;        // 1 / the attention at the top of the map
uniform float opacity;
uniform float saturation;     // of the scene's own colours: 0 grey (their luminance), 1 as they are
out vec4 colour;
void main() {
  vec3 n = normalize(world_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 to_camera = normalize(camera - world);
  vec4 base = base_color;
  if (has_texture != 0) base *= texture(base_texture, texture_uv == 0 ? tex0 : tex1);
  base.rgb = mix(vec3(dot(base.rgb, vec3(0.2126, 0.7152, 0.0722))), base.rgb, saturation);
  float head = max(dot(n, to_camera), 0.0), above = max(dot(n, up), 0.0);
  float diffuse = 0.25 + 0.55 * head + 0.2 * above;
  float specular = 0.08 * pow(max(dot(reflect(-to_camera, n), to_camera), 0.0), 24.0);
  vec3 c = base.rgb * diffuse + vec3(specular);
  if (has_heat != 0) {
    float v = texture(heat, heat_uv == 0 ? tex0 : tex1).r * inv_top;
    // Attention: the map's colour, its cover rising to full at a quarter of the top. A difference:
    // the diverging map's end colour of its sign, its cover rising with |v|, so that zero is the
    // surface itself and a small difference no more than a tint.
    float a = clamp(signed_heat != 0 ? abs(v) : 4.0 * v, 0.0, 1.0) * opacity;
    float u = signed_heat != 0 ? step(0.0, v) : clamp(v, 0.0, 1.0);
    // Entry i of the table holds the map at i / (n − 1): its centre is at (i + 0.5) / n.
    float at = (u * float(textureSize(colormap, 0) - 1) + 0.5) / float(textureSize(colormap, 0));
    vec3 h = texture(colormap, at).rgb * (0.7 + 0.3 * head);
    c = mix(c, h, a);
  }
  colour = vec4(c, base.a);
}
)";

glm::mat4 ToFloat(const glm::dmat4& m) { return glm::mat4(m); }

// Per-vertex normals: the area-weighted sum of the triangles' around each vertex.
std::vector<Vec3f> VertexNormals(const std::vector<Vec3f>& p, const std::vector<std::uint32_t>& idx) {
  std::vector<Vec3f> n(p.size(), Vec3f(0.0f));
  for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
    const Vec3f f = glm::cross(p[idx[t + 1]] - p[idx[t]], p[idx[t + 2]] - p[idx[t]]);
    for (int c = 0; c < 3; ++c) n[idx[t + static_cast<std::size_t>(c)]] += f;
  }
  for (Vec3f& v : n) v = glm::length(v) > 0 ? glm::normalize(v) : Vec3f(0, 0, 1);
  return n;
}

class GlRenderer final : public Renderer {
 public:
  ~GlRenderer() override {
    for (Mesh& m : meshes_)
      glDeleteBuffers(1, &m.geometry), glDeleteBuffers(1, &m.uv), glDeleteBuffers(1, &m.index),
          glDeleteVertexArrays(1, &m.vao);
    for (auto& [node, d] : deformed_) glDeleteBuffers(1, &d.geometry), glDeleteVertexArrays(1, &d.vao);
    for (auto& [i, t] : images_) glDeleteTextures(1, &t);
    ClearHeat();
    glDeleteTextures(1, &colormap_), glDeleteTextures(1, &diverging_);
    glDeleteFramebuffers(1, &ms_fbo_), glDeleteFramebuffers(1, &fbo_);
    glDeleteRenderbuffers(1, &ms_colour_), glDeleteRenderbuffers(1, &ms_depth_),
        glDeleteRenderbuffers(1, &colour_);
    glDeleteProgram(program_);
  }

  static Result<std::unique_ptr<Renderer>> Create(const scene::Scene& scene, const scene::TargetSet& targets,
                                                  const RenderOptions& o) {
    REGARD_ASSIGN_OR_RETURN(Context * context, Context::ForThisThread());
    std::unique_ptr<GlRenderer> r(new GlRenderer);
    r->context_ = context, r->scene_ = &scene, r->targets_ = &targets, r->options_ = o;
    REGARD_ASSIGN_OR_RETURN(r->program_,
                            BuildProgram("shade", {{GL_VERTEX_SHADER, "shade.vert", kShadeVs},
                                                   {GL_FRAGMENT_SHADER, "shade.frag", kShadeFs}}));
    r->meshes_.resize(scene.meshes.size());
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) r->Upload(m);
    REGARD_RETURN_IF_ERROR(r->MakeColormap());
    REGARD_RETURN_IF_ERROR(r->MakeTargets());
    REGARD_RETURN_IF_ERROR(CheckGl("renderer: set-up"));
    return std::unique_ptr<Renderer>(std::move(r));
  }

  std::string renderer() const override { return context_->renderer(); }
  const std::vector<std::string>& warnings() const override { return warnings_; }

  Status SetAttention(const AttentionSet* set, double top,
                      const std::vector<std::vector<std::uint8_t>>& coverage) override {
    ClearHeat();
    if (!set) return OkStatus();
    return UploadHeat(*set, top, coverage, false);
  }

  Status SetDifference(const AttentionSet& difference, double top,
                       const std::vector<std::vector<std::uint8_t>>& coverage) override {
    ClearHeat();
    if (!(top > 0)) return InvalidArgument("render: a difference needs a top value above 0");
    return UploadHeat(difference, top, coverage, true);
  }

  // The set's textures (seam-dilated) as R32F textures, linear filtering; a difference is signed.
  Status UploadHeat(const AttentionSet& set, double top,
                    const std::vector<std::vector<std::uint8_t>>& coverage, bool difference) {
    signed_ = difference;
    const std::size_t T = targets_->targets.size();
    if (set.textures.size() != T)
      return InvalidArgument("render: the attention set has " + std::to_string(set.textures.size()) +
                             " textures for " + std::to_string(T) + " targets");
    if (!(top > 0)) top = TopValue(set, options_.color);
    inv_top_ = top > 0 ? 1 / top : 0;
    heat_.assign(T, 0);
    for (std::size_t t = 0; t < T; ++t) {
      const AttentionTexture& tex = set.textures[t];
      if (tex.resolution() == 0 || (difference ? tex.blocks_allocated() == 0 : !(tex.Sum() > 0))) continue;
      const int res = tex.resolution();
      std::vector<float> v = tex.ToFloat();
      std::vector<std::uint8_t> mask = t < coverage.size() ? coverage[t] : std::vector<std::uint8_t>{};
      if (mask.size() != v.size())
        mask = internal::CoverageOf(internal::BuildTexelSurface(
            scene_->meshes[static_cast<std::size_t>(targets_->targets[t].mesh)], res, options_.uv_set));
      DilateIntoGutters(&v, res, mask, options_.color.dilate_texels);
      glGenTextures(1, &heat_[t]);
      glBindTexture(GL_TEXTURE_2D, heat_[t]);
      glTexStorage2D(GL_TEXTURE_2D, 1, GL_R32F, res, res);
      glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, res, res, GL_RED, GL_FLOAT, v.data());
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }
    return CheckGl("render: attention textures");
  }

  Result<RenderImage> Render(const Camera& camera, const scene::SceneState& state) override {
    const int w = options_.width, h = options_.height;
    if (!(glm::distance(camera.eye, camera.look_at) > 0))
      return InvalidArgument("render: camera '" + camera.name + "' looks at its own eye point");
    if (!(camera.fov_y_deg > 1 && camera.fov_y_deg < 170))
      return InvalidArgument("render: camera '" + camera.name + "' has a field of view of " +
                             std::to_string(camera.fov_y_deg) + "°; expected 1° to 170°");
    REGARD_RETURN_IF_ERROR(MakeTarget());
    // Near and far planes around what the scene holds in front of the camera.
    const Vec3d fwd = glm::normalize(camera.look_at - camera.eye);
    double far = 0;
    std::vector<Vec3f> world;
    for (std::size_t node = 0; node < scene_->nodes.size(); ++node) {
      const int mi = scene_->nodes[node].mesh;
      if (mi < 0) continue;
      const Mesh& m = meshes_[static_cast<std::size_t>(mi)];
      const glm::dmat3 lin(state.world_from_node[node]);
      const double s = std::max({glm::length(lin[0]), glm::length(lin[1]), glm::length(lin[2])});
      const Vec3d c(state.world_from_node[node] * glm::dvec4(m.centre, 1.0));
      far = std::max(far, glm::dot(c - camera.eye, fwd) + m.radius * s * 1.5 + 1.0);
    }
    far = std::max(far, 1.0);
    const double near = std::max(1e-3, far * 1e-5);
    const glm::dmat4 view = glm::lookAt(camera.eye, camera.look_at, camera.up);
    const glm::dmat4 proj =
        glm::perspective(glm::radians(camera.fov_y_deg), static_cast<double>(w) / h, near, far);
    const glm::mat4 clip(proj * view);

    glBindFramebuffer(GL_FRAMEBUFFER, ms_fbo_);
    glViewport(0, 0, w, h);
    glEnable(GL_FRAMEBUFFER_SRGB);
    const float bg[4] = {static_cast<float>(options_.background.x), static_cast<float>(options_.background.y),
                         static_cast<float>(options_.background.z), 1.0f};
    glClearBufferfv(GL_COLOR, 0, bg);
    glClear(GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glUseProgram(program_);
    glUniformMatrix4fv(Loc("clip_from_world"), 1, GL_FALSE, glm::value_ptr(clip));
    glUniform3f(Loc("camera"), static_cast<float>(camera.eye.x), static_cast<float>(camera.eye.y),
                static_cast<float>(camera.eye.z));
    const Vec3f up(glm::normalize(camera.up));
    glUniform3f(Loc("up"), up.x, up.y, up.z);
    glUniform1f(Loc("inv_top"), static_cast<float>(inv_top_));
    glUniform1f(Loc("opacity"), static_cast<float>(options_.opacity));
    const bool grey = !heat_.empty() && options_.scene_colors == SceneColors::kGrey;
    glUniform1f(Loc("saturation"), grey ? 0.0f : 1.0f);
    glUniform1i(Loc("base_texture"), 0);
    glUniform1i(Loc("heat"), 1);
    glUniform1i(Loc("colormap"), 2);
    glUniform1i(Loc("heat_uv"), options_.uv_set);
    glUniform1i(Loc("signed_heat"), signed_ ? 1 : 0);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_1D, signed_ ? diverging_ : colormap_);
    // Opaque surfaces, then see-through ones blended over them without writing depth.
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) {
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        glDepthMask(GL_FALSE);
      }
      for (std::size_t node = 0; node < scene_->nodes.size(); ++node)
        DrawNode(node, state, pass == 1, &world);
    }
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glDisable(GL_DEPTH_TEST);
    // Resolve the samples and read the sRGB bytes back, top row first.
    glBindFramebuffer(GL_READ_FRAMEBUFFER, ms_fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    RenderImage image;
    image.width = w, image.height = h;
    std::vector<std::uint8_t> rows(static_cast<std::size_t>(w) * h * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
    glDisable(GL_FRAMEBUFFER_SRGB);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    REGARD_RETURN_IF_ERROR(CheckGl("render: camera " + camera.name));
    image.rgba.resize(rows.size());
    const std::size_t row = static_cast<std::size_t>(w) * 4;
    for (int y = 0; y < h; ++y)
      std::copy_n(rows.data() + static_cast<std::size_t>(h - 1 - y) * row, row, image.rgba.data() + y * row);
    for (std::size_t i = 3; i < image.rgba.size(); i += 4) image.rgba[i] = 255;
    return image;
  }

 private:
  struct Mesh {
    GLuint geometry = 0, uv = 0, index = 0, vao = 0;  // positions + normals; uv0 + uv1; triangles
    Vec3d centre{0.0};
    double radius = 0;
  };
  struct Deformed {  // a skinned or morphed node: its world positions and normals, per render
    GLuint geometry = 0, vao = 0;
  };

  GlRenderer() = default;

  GLint Loc(const char* name) const { return glGetUniformLocation(program_, name); }

  void Upload(std::size_t mi) {
    const scene::Mesh& mesh = scene_->meshes[mi];
    Mesh& m = meshes_[mi];
    Vec3d lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    for (const Vec3f& v : mesh.positions) lo = glm::min(lo, Vec3d(v)), hi = glm::max(hi, Vec3d(v));
    m.centre = mesh.positions.empty() ? Vec3d(0.0) : 0.5 * (lo + hi);
    for (const Vec3f& v : mesh.positions) m.radius = std::max(m.radius, glm::distance(Vec3d(v), m.centre));
    glGenVertexArrays(1, &m.vao);
    glBindVertexArray(m.vao);
    glGenBuffers(1, &m.geometry);
    UploadGeometry(m.geometry, mesh.positions, mesh.indices, GL_STATIC_DRAW);
    BindGeometry(m.geometry);
    std::vector<float> uv(mesh.positions.size() * 4, 0.0f);
    for (int set = 0; set < 2; ++set)
      for (std::size_t v = 0; v < mesh.uv[set].size() && v < mesh.positions.size(); ++v) {
        const Vec2f t = IsFinite(mesh.uv[set][v]) ? mesh.uv[set][v] : Vec2f(0.0f);
        uv[4 * v + 2 * static_cast<std::size_t>(set)] = t.x,
                       uv[4 * v + 2 * static_cast<std::size_t>(set) + 1] = t.y;
      }
    glGenBuffers(1, &m.uv);
    glBindBuffer(GL_ARRAY_BUFFER, m.uv);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(uv.size() * sizeof(float)), uv.data(),
                 GL_STATIC_DRAW);
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
                          reinterpret_cast<void*>(2 * sizeof(float)));
    glGenBuffers(1, &m.index);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.index);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.indices.size() * 4),
                 mesh.indices.data(), GL_STATIC_DRAW);
    glBindVertexArray(0);
  }

  // Positions and their vertex normals, interleaved, into `buffer`.
  static void UploadGeometry(GLuint buffer, const std::vector<Vec3f>& p,
                             const std::vector<std::uint32_t>& idx, GLenum usage) {
    const std::vector<Vec3f> n = VertexNormals(p, idx);
    std::vector<Vec3f> v;
    v.reserve(2 * p.size());
    for (std::size_t i = 0; i < p.size(); ++i) v.push_back(p[i]), v.push_back(n[i]);
    glBindBuffer(GL_ARRAY_BUFFER, buffer);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(Vec3f)), v.data(), usage);
  }
  static void BindGeometry(GLuint buffer) {
    glBindBuffer(GL_ARRAY_BUFFER, buffer);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 2 * sizeof(Vec3f), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 2 * sizeof(Vec3f),
                          reinterpret_cast<void*>(sizeof(Vec3f)));
  }

  Status MakeColormap() {
    REGARD_RETURN_IF_ERROR(MakeTable(options_.color.colormap, &colormap_));
    return MakeTable("coolwarm", &diverging_);
  }

  Status MakeTable(const std::string& name, GLuint* texture) {
    REGARD_ASSIGN_OR_RETURN(detail::ImageIo * io, detail::ImageIoModule());
    std::vector<float> rgb;
    if (std::string e = io->ColormapTable(name, kColormapEntries, &rgb); !e.empty())
      return InvalidArgument("render: colour map '" + name + "': " + e);
    glGenTextures(1, texture);
    glBindTexture(GL_TEXTURE_1D, *texture);
    glTexStorage1D(GL_TEXTURE_1D, 1, GL_RGB32F, kColormapEntries);
    glTexSubImage1D(GL_TEXTURE_1D, 0, 0, kColormapEntries, GL_RGB, GL_FLOAT, rgb.data());
    glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    return CheckGl("render: colour map");
  }

  // The multisampled target and the one it resolves into.
  Status MakeTarget() {
    if (fbo_) return OkStatus();
    const int w = options_.width, h = options_.height;
    GLint max_samples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    const int samples = std::min(options_.samples, static_cast<int>(max_samples));
    glGenRenderbuffers(1, &ms_colour_);
    glBindRenderbuffer(GL_RENDERBUFFER, ms_colour_);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_SRGB8_ALPHA8, w, h);
    glGenRenderbuffers(1, &ms_depth_);
    glBindRenderbuffer(GL_RENDERBUFFER, ms_depth_);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT32F, w, h);
    glGenFramebuffers(1, &ms_fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, ms_fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ms_colour_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, ms_depth_);
    const bool ms_ok = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    glGenRenderbuffers(1, &colour_);
    glBindRenderbuffer(GL_RENDERBUFFER, colour_);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_SRGB8_ALPHA8, w, h);
    glGenFramebuffers(1, &fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_);
    const bool ok = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (!ms_ok || !ok)
      return Internal("render: a " + std::to_string(w) + " x " + std::to_string(h) + " sRGB picture with " +
                      std::to_string(samples) + " samples cannot be rendered to");
    return CheckGl("render: picture");
  }

  // Per target node, its target's index; the base colour textures every material uses.
  Status MakeTargets() {
    for (const scene::Material& mat : scene_->materials) {
      const int t = mat.base_color_texture;
      if (t < 0 || images_.count(t)) continue;
      auto image = scene::DecodeTexture(*scene_, t);
      if (!image.ok()) {
        warnings_.push_back(image.status().message() + "; drawn in its material's colour");
        images_[t] = 0;
        continue;
      }
      GLuint tex = 0;
      glGenTextures(1, &tex);
      glBindTexture(GL_TEXTURE_2D, tex);
      const int levels = 1 + static_cast<int>(std::floor(std::log2(std::max(image->width, image->height))));
      glTexStorage2D(GL_TEXTURE_2D, levels, GL_SRGB8_ALPHA8, image->width, image->height);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, image->width, image->height, GL_RGBA, GL_UNSIGNED_BYTE,
                      image->rgba.data());
      glGenerateMipmap(GL_TEXTURE_2D);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      images_[t] = tex;
    }
    return CheckGl("render: material textures");
  }

  void DrawNode(std::size_t node, const scene::SceneState& state, bool see_through_pass,
                std::vector<Vec3f>* world) {
    const int mi = scene_->nodes[node].mesh;
    if (mi < 0) return;
    const scene::Mesh& mesh = scene_->meshes[static_cast<std::size_t>(mi)];
    const Mesh& m = meshes_[static_cast<std::size_t>(mi)];
    glm::dmat4 w = state.world_from_node[node];
    if (scene::IsDeformable(*scene_, static_cast<int>(node))) {
      // Drawn from its world positions for this state (skins and morphs), with the mesh's UVs.
      Deformed& d = deformed_[node];
      if (!d.vao) {
        glGenVertexArrays(1, &d.vao);
        glBindVertexArray(d.vao);
        glGenBuffers(1, &d.geometry);
        glBindBuffer(GL_ARRAY_BUFFER, m.uv);
        glEnableVertexAttribArray(2);
        glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
        glEnableVertexAttribArray(3);
        glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
                              reinterpret_cast<void*>(2 * sizeof(float)));
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.index);
      }
      glBindVertexArray(d.vao);
      scene::WorldPositions(*scene_, state, static_cast<int>(node), world);
      UploadGeometry(d.geometry, *world, mesh.indices, GL_STREAM_DRAW);
      BindGeometry(d.geometry);
      w = glm::dmat4(1.0);
    } else {
      glBindVertexArray(m.vao);
    }
    const glm::dmat3 lin(w);
    const glm::dmat3 cof = glm::determinant(lin) * glm::transpose(glm::inverse(lin));
    glUniformMatrix4fv(Loc("world_from_node"), 1, GL_FALSE, glm::value_ptr(ToFloat(w)));
    glUniformMatrix3fv(Loc("normal_from_node"), 1, GL_FALSE, glm::value_ptr(glm::mat3(cof)));
    const int target = static_cast<std::size_t>(node) < targets_->target_of_node.size()
                           ? targets_->target_of_node[node]
                           : -1;
    const GLuint heat = target >= 0 && static_cast<std::size_t>(target) < heat_.size()
                            ? heat_[static_cast<std::size_t>(target)]
                            : 0;
    glUniform1i(Loc("has_heat"), heat ? 1 : 0);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, heat);
    auto draw = [&](int material, std::uint32_t first, std::uint32_t count) {
      const scene::Material* mat =
          material >= 0 ? &scene_->materials[static_cast<std::size_t>(material)] : nullptr;
      if ((mat && mat->see_through) != see_through_pass) return;
      const scene::Vec4f c = mat ? mat->base_color : scene::Vec4f(0.8f, 0.8f, 0.8f, 1.0f);
      glUniform4f(Loc("base_color"), c.r, c.g, c.b, see_through_pass ? std::min(c.a, 0.35f) : 1.0f);
      const auto image = mat ? images_.find(mat->base_color_texture) : images_.end();
      const GLuint tex = image != images_.end() ? image->second : 0;
      glUniform1i(Loc("has_texture"), tex ? 1 : 0);
      glUniform1i(Loc("texture_uv"), mat ? mat->base_color_uv : 0);
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, tex);
      glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * count), GL_UNSIGNED_INT,
                     reinterpret_cast<void*>(static_cast<std::uintptr_t>(first) * 3 * sizeof(std::uint32_t)));
    };
    if (mesh.primitives.empty())
      draw(-1, 0, static_cast<std::uint32_t>(mesh.triangle_count()));
    else
      for (const scene::Primitive& p : mesh.primitives) draw(p.material, p.first_triangle, p.triangle_count);
  }

  void ClearHeat() {
    for (GLuint& t : heat_)
      if (t) glDeleteTextures(1, &t);
    heat_.clear();
    inv_top_ = 0;
    signed_ = false;
  }

  Context* context_ = nullptr;
  const scene::Scene* scene_ = nullptr;
  const scene::TargetSet* targets_ = nullptr;
  RenderOptions options_;
  GLuint program_ = 0, colormap_ = 0, diverging_ = 0;
  GLuint ms_fbo_ = 0, ms_colour_ = 0, ms_depth_ = 0, fbo_ = 0, colour_ = 0;
  std::vector<Mesh> meshes_;
  std::map<std::size_t, Deformed> deformed_;
  std::map<int, GLuint> images_;  // glTF texture -> GL texture (0: did not decode)
  std::vector<GLuint> heat_;      // per target; 0 where it has no attention
  double inv_top_ = 0;
  bool signed_ = false;  // heat_ holds a difference
  std::vector<std::string> warnings_;
};

}  // namespace

Result<std::unique_ptr<Renderer>> MakeGlRenderer(const scene::Scene& scene, const scene::TargetSet& targets,
                                                 const RenderOptions& options) {
  return GlRenderer::Create(scene, targets, options);
}

}  // namespace regard::heatmap::gl
