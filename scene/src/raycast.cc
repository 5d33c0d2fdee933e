#include "regard/scene/raycast.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace regard::scene {

std::string ConeOptions::Check() const {
  if (!(tolerance_deg >= 0 && tolerance_deg < 45)) return "tolerance_deg: must be in [0, 45)";
  if (!(step_deg > 0)) return "step_deg: must be > 0";
  return "";
}

namespace {

// Embree wants flush-to-zero and denormals-are-zero on each thread that traces; set once a thread.
void FlushDenormalsOnThisThread() {
  thread_local bool set = [] {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    return true;
  }();
  (void)set;
}

// A ray from o along d (world, d of unit length) up to tfar, with no hit yet.
RTCRayHit OneRay(const Vec3d& o, const Vec3f& d, float tfar) {
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(o.x), rh.ray.org_y = static_cast<float>(o.y),
  rh.ray.org_z = static_cast<float>(o.z);
  rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = tfar;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

}  // namespace

struct RayCaster::Impl {
  const Scene* scene = nullptr;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> mesh_scenes;    // per mesh (rigid use), null if unused
  std::vector<int> geometry_node;       // top-level geometry id -> node
  std::vector<char> geometry_instance;  // 1: an instance, 0: world-space triangles
  std::vector<unsigned> node_geometry;  // node -> top-level geometry id (or RTC_INVALID_GEOMETRY_ID)
  std::vector<Mat4d> world_from_node;
  std::size_t triangles = 0;
  // Rigid nodes that have moved: taken out of the top level (so that moving them again costs no
  // rebuild) and tested one by one — a bounding-sphere check, then their mesh's own structure with
  // the ray in the node's frame.
  struct Moving {
    int node = -1;
    RTCScene mesh = nullptr;
    Mat4d node_from_world{1.0};
    Vec3d centre{0.0};  // world bounding sphere
    double radius = 0;
  };
  std::vector<Moving> moving;
  std::vector<int> moving_index;                      // node -> index into moving, -1 if static
  std::vector<std::pair<Vec3d, double>> mesh_bounds;  // per mesh: local bounding sphere
  std::string error;

  ~Impl() {
    if (top) rtcReleaseScene(top);
    for (RTCScene s : mesh_scenes)
      if (s) rtcReleaseScene(s);
    if (device) rtcReleaseDevice(device);
  }

  void Upload(RTCGeometry g, const Mesh& m, const std::vector<Vec3f>& positions) const {
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), positions.size()));
    std::memcpy(v, positions.data(), positions.size() * sizeof(Vec3f));
    auto* i = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), m.triangle_count()));
    std::memcpy(i, m.indices.data(), m.indices.size() * sizeof(unsigned));
    // Triangles of see-through materials become degenerate (never hit), keeping triangle numbers.
    for (const Primitive& p : m.primitives) {
      if (p.material < 0 || p.material >= static_cast<int>(scene->materials.size()) ||
          !scene->materials[static_cast<std::size_t>(p.material)].see_through)
        continue;
      for (std::uint32_t t = p.first_triangle; t < p.first_triangle + p.triangle_count; ++t)
        i[3 * t + 1] = i[3 * t + 2] = i[3 * t];
    }
  }

  static void SetTransform(RTCGeometry g, const Mat4d& m) {
    float f[16];
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) f[4 * c + r] = static_cast<float>(m[c][r]);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, f);
  }

  Hit Trace(const Ray& ray, double max_distance) const {
    FlushDenormalsOnThisThread();
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = OneRay(ray.origin, Vec3f(ray.direction),
                          std::isfinite(max_distance) ? static_cast<float>(max_distance)
                                                      : std::numeric_limits<float>::infinity());
    rtcIntersect1(top, &ctx, &rh);
    int node = -1;
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
      node = geometry_node[rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID ? rh.hit.instID[0] : rh.hit.geomID];
    const Vec3d d = ray.direction;
    for (const Moving& mv : moving) {
      const Vec3d oc = mv.centre - ray.origin;
      const double along = glm::dot(oc, d);
      if (along + mv.radius < 0 || along - mv.radius > rh.ray.tfar ||
          glm::dot(oc, oc) - along * along > mv.radius * mv.radius)
        continue;
      // The ray in the node's frame (t keeps its meaning under the affine map).
      const Vec3d lo = Vec3d(mv.node_from_world * glm::dvec4(ray.origin, 1.0));
      const Vec3d ld = Vec3d(mv.node_from_world * glm::dvec4(d, 0.0));
      RTCRayHit lh = rh;
      lh.ray.org_x = static_cast<float>(lo.x), lh.ray.org_y = static_cast<float>(lo.y),
      lh.ray.org_z = static_cast<float>(lo.z);
      lh.ray.dir_x = static_cast<float>(ld.x), lh.ray.dir_y = static_cast<float>(ld.y),
      lh.ray.dir_z = static_cast<float>(ld.z);
      lh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      lh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(mv.mesh, &ctx, &lh);
      if (lh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      rh.ray.tfar = lh.ray.tfar;
      rh.hit.primID = lh.hit.primID, rh.hit.u = lh.hit.u, rh.hit.v = lh.hit.v;
      node = mv.node;
    }
    Hit h;
    if (node < 0) return h;
    h.node = node;
    h.triangle = rh.hit.primID;
    h.barycentric = {rh.hit.u, rh.hit.v};
    h.distance = rh.ray.tfar;
    h.point = ray.origin + h.distance * ray.direction;
    const Mesh& m =
        scene->meshes[static_cast<std::size_t>(scene->nodes[static_cast<std::size_t>(h.node)].mesh)];
    const std::uint32_t* t = &m.indices[3 * static_cast<std::size_t>(h.triangle)];
    const double u = rh.hit.u, v = rh.hit.v, w = 1.0 - u - v;
    h.local_point =
        w * Vec3d(m.positions[t[0]]) + u * Vec3d(m.positions[t[1]]) + v * Vec3d(m.positions[t[2]]);
    if (!m.uv[0].empty()) {
      const Vec2d uv = w * Vec2d(m.uv[0][t[0]]) + u * Vec2d(m.uv[0][t[1]]) + v * Vec2d(m.uv[0][t[2]]);
      h.uv = Vec2f(uv);
    }
    // The triangle's winding in the world (a mirroring transform turns it round, as glTF says):
    // world-space vertices of deformable nodes from their geometry, the others through the pose.
    Vec3d c[3];
    const unsigned id = node_geometry[static_cast<std::size_t>(h.node)];
    if (id != RTC_INVALID_GEOMETRY_ID && !geometry_instance[id]) {
      const auto* wv = static_cast<const Vec3f*>(
          rtcGetGeometryBufferData(rtcGetGeometry(top, id), RTC_BUFFER_TYPE_VERTEX, 0));
      for (int k = 0; k < 3; ++k) c[k] = Vec3d(wv[t[k]]);
    } else {
      const Mat4d& wn = world_from_node[static_cast<std::size_t>(h.node)];
      for (int k = 0; k < 3; ++k) c[k] = Vec3d(wn * glm::dvec4(Vec3d(m.positions[t[k]]), 1.0));
    }
    h.back_face = glm::dot(glm::cross(c[1] - c[0], c[2] - c[0]), ray.direction) > 0;
    return h;
  }
};

RayCaster::RayCaster(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;
RayCaster::~RayCaster() = default;

Result<RayCaster> RayCaster::Create(const Scene& scene) {
  auto impl = std::make_unique<Impl>();
  impl->scene = &scene;
  impl->device = rtcNewDevice("threads=1");
  if (!impl->device)
    return Internal("ray casting: Embree could not create a device (error " +
                    std::to_string(rtcGetDeviceError(nullptr)) + ")");
  rtcSetDeviceErrorFunction(
      impl->device,
      [](void* user, RTCError, const char* str) { static_cast<Impl*>(user)->error = str ? str : "unknown"; },
      impl.get());
  impl->top = rtcNewScene(impl->device);
  rtcSetSceneFlags(impl->top, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(impl->top, RTC_BUILD_QUALITY_LOW);
  impl->mesh_scenes.assign(scene.meshes.size(), nullptr);
  impl->moving_index.assign(scene.nodes.size(), -1);
  for (const Mesh& m : scene.meshes) {
    Vec3d lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const Vec3f& p : m.positions) lo = glm::min(lo, Vec3d(p)), hi = glm::max(hi, Vec3d(p));
    const Vec3d c = m.positions.empty() ? Vec3d(0.0) : 0.5 * (lo + hi);
    double r = 0;
    for (const Vec3f& p : m.positions) r = std::max(r, glm::distance(Vec3d(p), c));
    impl->mesh_bounds.emplace_back(c, r * (1 + 1e-6) + 1e-9);
  }
  impl->node_geometry.assign(scene.nodes.size(), RTC_INVALID_GEOMETRY_ID);
  const SceneState rest = RestState(scene);
  impl->world_from_node = rest.world_from_node;
  std::vector<Vec3f> world;
  for (std::size_t i = 0; i < scene.nodes.size(); ++i) {
    const Node& node = scene.nodes[i];
    if (node.mesh < 0) continue;
    const Mesh& m = scene.meshes[static_cast<std::size_t>(node.mesh)];
    if (m.triangle_count() == 0) continue;
    RTCGeometry g = nullptr;
    if (IsDeformable(scene, static_cast<int>(i))) {
      g = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
      WorldPositions(scene, rest, static_cast<int>(i), &world);
      impl->Upload(g, m, world);
      impl->geometry_instance.push_back(0);
    } else {
      RTCScene& ms = impl->mesh_scenes[static_cast<std::size_t>(node.mesh)];
      if (!ms) {
        ms = rtcNewScene(impl->device);
        RTCGeometry tg = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        impl->Upload(tg, m, m.positions);
        rtcCommitGeometry(tg);
        rtcAttachGeometry(ms, tg);
        rtcReleaseGeometry(tg);
        rtcCommitScene(ms);
      }
      g = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(g, ms);
      Impl::SetTransform(g, rest.world_from_node[i]);
      impl->geometry_instance.push_back(1);
    }
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(impl->top, g);
    rtcReleaseGeometry(g);
    if (impl->geometry_node.size() <= id) impl->geometry_node.resize(id + 1, -1);
    impl->geometry_node[id] = static_cast<int>(i);
    impl->node_geometry[i] = id;
    impl->triangles += m.triangle_count();
  }
  rtcCommitScene(impl->top);
  if (!impl->error.empty()) return Internal("ray casting: Embree: " + impl->error);
  return RayCaster(std::move(impl));
}

void RayCaster::Update(const SceneState& state) {
  Impl& im = *impl_;
  const Scene& scene = *im.scene;
  std::vector<Vec3f> world;
  bool changed = false;
  for (std::size_t i = 0; i < scene.nodes.size(); ++i) {
    const unsigned id = im.node_geometry[i];
    if (id == RTC_INVALID_GEOMETRY_ID) continue;
    RTCGeometry g = rtcGetGeometry(im.top, id);
    if (im.geometry_instance[id]) {
      if (state.world_from_node[i] == im.world_from_node[i]) continue;
      const Mat4d& w = state.world_from_node[i];
      if (im.moving_index[i] < 0) {  // first move: out of the top level, for good
        rtcDisableGeometry(g);
        rtcCommitGeometry(g);
        changed = true;
        im.moving_index[i] = static_cast<int>(im.moving.size());
        Impl::Moving mv;
        mv.node = static_cast<int>(i);
        mv.mesh = im.mesh_scenes[static_cast<std::size_t>(scene.nodes[i].mesh)];
        im.moving.push_back(mv);
      }
      Impl::Moving& mv = im.moving[static_cast<std::size_t>(im.moving_index[i])];
      mv.node_from_world = glm::inverse(w);
      const auto& [c, r] = im.mesh_bounds[static_cast<std::size_t>(scene.nodes[i].mesh)];
      mv.centre = Vec3d(w * glm::dvec4(c, 1.0));
      mv.radius =
          r * std::max({glm::length(Vec3d(w[0])), glm::length(Vec3d(w[1])), glm::length(Vec3d(w[2]))});
      continue;
    } else {
      WorldPositions(scene, state, static_cast<int>(i), &world);
      auto* v = static_cast<float*>(rtcGetGeometryBufferData(g, RTC_BUFFER_TYPE_VERTEX, 0));
      std::memcpy(v, world.data(), world.size() * sizeof(Vec3f));
      rtcUpdateGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0);
    }
    rtcCommitGeometry(g);
    changed = true;
  }
  im.world_from_node = state.world_from_node;
  if (changed) rtcCommitScene(im.top);
}

Hit RayCaster::Cast(const Ray& ray, double max_distance) const { return impl_->Trace(ray, max_distance); }

Hit RayCaster::CastCone(const Ray& ray, const ConeOptions& cone, const std::vector<char>& accept,
                        double max_distance) const {
  auto ok = [&](const Hit& h) {
    return h.hit() && (accept.empty() || accept[static_cast<std::size_t>(h.node)]);
  };
  Hit centre = impl_->Trace(ray, max_distance);
  if (ok(centre) || cone.tolerance_deg <= 0) return ok(centre) ? centre : Hit{};
  const Vec3d d = glm::normalize(ray.direction);
  const Vec3d helper = std::abs(d.y) < 0.9 ? Vec3d(0, 1, 0) : Vec3d(1, 0, 0);
  const Vec3d e1 = glm::normalize(glm::cross(d, helper)), e2 = glm::cross(d, e1);
  const int rings = std::max(1, static_cast<int>(std::ceil(cone.tolerance_deg / cone.step_deg - 1e-9)));
  for (int k = 1; k <= rings; ++k) {
    const double theta = DegToRad(cone.tolerance_deg * k / rings);
    const int n = std::max(6, static_cast<int>(std::ceil(2 * kPi * RadToDeg(theta) / cone.step_deg)));
    Hit best;
    for (int j = 0; j < n; ++j) {
      const double phi = 2 * kPi * (j + 0.5 * (k % 2)) / n;  // rings staggered by half a step
      const Vec3d dir = std::cos(theta) * d + std::sin(theta) * (std::cos(phi) * e1 + std::sin(phi) * e2);
      Hit h = impl_->Trace(Ray{ray.origin, dir}, max_distance);
      if (ok(h) && h.distance < best.distance) best = h;
    }
    if (best.hit()) {
      best.angle_deg = RadToDeg(theta);
      return best;
    }
  }
  return Hit{};
}

void RayCaster::Distances(const Vec3d& origin, const Vec3f* dirs, std::size_t n, double max_distance,
                          float* out) const {
  const Impl& im = *impl_;
  const float far =
      std::isfinite(max_distance) ? static_cast<float>(max_distance) : std::numeric_limits<float>::infinity();
  if (!im.moving.empty()) {  // moving nodes are tested ray by ray
    for (std::size_t i = 0; i < n; ++i)
      out[i] =
          std::min(far, static_cast<float>(im.Trace(Ray{origin, Vec3d(dirs[i])}, max_distance).distance));
    return;
  }
  FlushDenormalsOnThisThread();
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  // A packet costs about what 1.4 single rays do plus 0.9 of one per ray in it (the benchmark's
  // shelf: 360 ns for one ray in a packet of 16, 180 ns for it alone, 170 ns a ray in a full
  // packet), so fewer than kPacketFrom rays go one at a time.
  constexpr std::size_t kPacketFrom = 10;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (std::size_t first = 0; first < n; first += 16) {
    const std::size_t count = std::min<std::size_t>(16, n - first);
    if (count < kPacketFrom) {
      for (std::size_t k = first; k < n; ++k) {
        RTCRayHit r = OneRay(origin, dirs[k], far);
        rtcIntersect1(im.top, &ctx, &r);
        out[k] = r.ray.tfar;
      }
      break;
    }
    for (std::size_t k = 0; k < 16; ++k) {
      const Vec3f& d = dirs[first + std::min(k, count - 1)];
      valid[k] = k < count ? -1 : 0;
      rh.ray.org_x[k] = static_cast<float>(origin.x);
      rh.ray.org_y[k] = static_cast<float>(origin.y);
      rh.ray.org_z[k] = static_cast<float>(origin.z);
      rh.ray.dir_x[k] = d.x, rh.ray.dir_y[k] = d.y, rh.ray.dir_z[k] = d.z;
      rh.ray.tnear[k] = 0.0f;
      rh.ray.tfar[k] = far;
      rh.ray.mask[k] = 0xFFFFFFFFu;
      rh.ray.flags[k] = 0;
      rh.ray.time[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, im.top, &ctx, &rh);
    for (std::size_t k = 0; k < count; ++k) out[first + k] = rh.ray.tfar[k];
  }
}

bool RayCaster::Occluded(const Vec3d& from, const Vec3d& to, double margin) const {
  const double length = glm::distance(from, to) - margin;
  if (!(length > 0)) return false;
  const Impl& im = *impl_;
  FlushDenormalsOnThisThread();
  const Vec3d d = glm::normalize(to - from);
  // Any hit will do (Embree's occlusion query stops at the first), in the static top level and then
  // in each moving node whose bounding sphere the segment meets.
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  auto occluded = [&](RTCScene scene, const Vec3d& o, const Vec3d& dir) {
    RTCRay r;
    r.org_x = static_cast<float>(o.x), r.org_y = static_cast<float>(o.y), r.org_z = static_cast<float>(o.z);
    r.dir_x = static_cast<float>(dir.x), r.dir_y = static_cast<float>(dir.y),
    r.dir_z = static_cast<float>(dir.z);
    r.tnear = 0.0f;
    r.tfar = static_cast<float>(length);
    r.mask = 0xFFFFFFFFu;
    r.flags = 0;
    r.time = 0;
    rtcOccluded1(scene, &ctx, &r);
    return r.tfar < 0;  // Embree sets tfar to -inf on a hit
  };
  if (occluded(im.top, from, d)) return true;
  for (const Impl::Moving& mv : im.moving) {
    const Vec3d oc = mv.centre - from;
    const double along = glm::dot(oc, d);
    if (along + mv.radius < 0 || along - mv.radius > length ||
        glm::dot(oc, oc) - along * along > mv.radius * mv.radius)
      continue;
    if (occluded(mv.mesh, Vec3d(mv.node_from_world * glm::dvec4(from, 1.0)),
                 Vec3d(mv.node_from_world * glm::dvec4(d, 0.0))))
      return true;
  }
  return false;
}

std::vector<Hit> RayCaster::CastAll(const Ray& ray, std::size_t max_hits, double max_distance) const {
  std::vector<Hit> hits;
  const Vec3d d = glm::normalize(ray.direction);
  double travelled = 0;
  constexpr double kStep = 1e-4;  // metres past each surface before casting on
  while (hits.size() < max_hits) {
    Hit h = impl_->Trace(Ray{ray.origin + travelled * d, d}, max_distance - travelled);
    if (!h.hit()) break;
    h.distance += travelled;
    h.point = ray.origin + h.distance * d;
    travelled = h.distance + kStep;
    hits.push_back(h);
    if (travelled >= max_distance) break;
  }
  return hits;
}

std::size_t RayCaster::triangle_count() const { return impl_->triangles; }

}  // namespace regard::scene
