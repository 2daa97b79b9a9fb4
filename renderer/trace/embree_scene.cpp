#include "renderer/trace/embree_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace facefarm {

namespace {
const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "none";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "error";
}
}  // namespace

void EmbreeScene::error_callback(void* user, RTCError code, const char* message) {
  // Called from inside Embree: never throw through it; keep the first message and let
  // check_errors() raise it on the project's side.
  auto* self = static_cast<EmbreeScene*>(user);
  std::lock_guard<std::mutex> lock(self->error_mutex_);
  if (self->pending_error_.empty())
    self->pending_error_ = fmt::format("Embree: {}: {}", error_name(code), message ? message : "");
}

void EmbreeScene::check_errors(const char* what) {
  std::string message;
  {
    std::lock_guard<std::mutex> lock(error_mutex_);
    message.swap(pending_error_);
  }
  if (!message.empty()) throw std::runtime_error(fmt::format("{} ({})", message, what));
}

EmbreeScene::EmbreeScene() {
  device_ = rtcNewDevice(nullptr);
  if (!device_)
    throw std::runtime_error(fmt::format("Embree: cannot create a device ({})",
                                         error_name(rtcGetDeviceError(nullptr))));
  rtcSetDeviceErrorFunction(device_, &EmbreeScene::error_callback, this);
  // The skin walk's caps over a mesh's openings are hidden from every other ray by a ray
  // mask: an Embree built without mask support would show them to camera and shadow rays.
  if (!rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_RAY_MASK_SUPPORTED)) {
    rtcReleaseDevice(device_);
    throw std::runtime_error("Embree: this Embree library was built without ray masks (EMBREE_RAY_MASK); "
                             "facefarm needs them to hide the skin walk's caps from other rays");
  }
  scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(scene_, static_cast<RTCSceneFlags>(RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_DYNAMIC |
                                                      RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION));
  // LOW selects the two-level structure, the only mode in which Embree honours the
  // per-geometry quality (REFIT for deforming meshes, HIGH for static ones).
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_LOW);
  rtcCommitScene(scene_);
  check_errors("creating the scene");
}

EmbreeScene::~EmbreeScene() {
  release_meshes();
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

void EmbreeScene::release_meshes() {
  for (auto& m : meshes_) {
    rtcDetachGeometry(scene_, m.id);
    rtcReleaseGeometry(m.geometry);
    m.caps.release(scene_);
  }
  meshes_.clear();
  mesh_of_cap_.clear();
  for (auto& c : curves_) {
    rtcDetachGeometry(scene_, c.id);
    rtcReleaseGeometry(c.geometry);
  }
  curves_.clear();
  mesh_of_geometry_.clear();
  transparent_geometry_.clear();
  has_transparent_ = false;
}

std::size_t EmbreeScene::strand_count() const {
  std::size_t n = 0;
  for (const auto& c : curves_) n += c.point_count / 4;
  return n;
}

std::size_t EmbreeScene::triangle_count() const {
  std::size_t n = 0;
  for (const auto& m : meshes_) n += m.triangles.size() / 3;
  return n;
}

bool EmbreeScene::set_geometry(const anim::FrameGeometry& geometry, const MaterialLookup& material_of) {
  return update(geometry, nullptr, material_of);
}

bool EmbreeScene::set_motion_geometry(const anim::FrameGeometry& open, const anim::FrameGeometry& close,
                                      const MaterialLookup& material_of) {
  return update(open, &close, material_of);
}

bool EmbreeScene::update(const anim::FrameGeometry& geometry, const anim::FrameGeometry* close,
                         const MaterialLookup& material_of) {
  // Meshes without triangles get no Embree geometry; compare the others in order.
  std::vector<const anim::FrameMesh*> inputs, closes;
  for (const auto& in : geometry.meshes)
    if (in.triangle_count() > 0) inputs.push_back(&in);
  if (close) {
    for (const auto& in : close->meshes)
      if (in.triangle_count() > 0) closes.push_back(&in);
    bool same = closes.size() == inputs.size();
    for (std::size_t i = 0; same && i < inputs.size(); ++i)
      same = closes[i]->triangles == inputs[i]->triangles && closes[i]->positions.size() == inputs[i]->positions.size() &&
             closes[i]->normals.size() == inputs[i]->normals.size();
    if (!same) throw std::runtime_error("motion blur: the shutter-close geometry differs in topology from the open one");
  }
  bool same_topology = !meshes_.empty() && inputs.size() == meshes_.size();
  for (std::size_t i = 0; same_topology && i < meshes_.size(); ++i) {
    const auto& in = *inputs[i];
    same_topology = in.vertex_count() == meshes_[i].vertex_count && in.triangles == meshes_[i].triangles &&
                    in.parts == meshes_[i].parts && in.vertex_colours.empty() == meshes_[i].colours.empty() &&
                    in.albedo_scale.empty() == meshes_[i].albedo_scale.empty() &&
                    (in.albedo_scale.empty() || in.albedo_scale.size() == in.positions.size()) &&
                    in.reference_positions.empty() == meshes_[i].reference.empty() &&
                    (in.reference_positions.empty() || in.reference_positions.size() == in.positions.size()) &&
                    in.normals.size() == in.positions.size() &&
                    (in.vertex_colours.empty() || in.vertex_colours.size() == in.positions.size()) &&
                    (meshes_[i].vertices_close != nullptr) == (close != nullptr && in.deforming);
  }
  same_topology = same_topology && geometry.curves.size() == curves_.size() &&
                  (!close || close->curves.size() == geometry.curves.size());
  for (std::size_t i = 0; same_topology && i < curves_.size(); ++i)
    same_topology = geometry.curves[i].points.size() == 4 * curves_[i].point_count &&
                    (curves_[i].points_close != nullptr) == (close != nullptr && geometry.curves[i].deforming) &&
                    (!close || close->curves[i].points.size() == geometry.curves[i].points.size());
  eyes_ = find_eye_frames(geometry);
  if (!same_topology) {
    rebuild(geometry, close, material_of);
    return false;
  }
  // Refit: copy the moved vertices into Embree's buffers; static meshes stay untouched.
  for (std::size_t i = 0; i < meshes_.size(); ++i) {
    Mesh& m = meshes_[i];
    const auto& in = *inputs[i];
    if (!m.deforming) continue;
    for (std::size_t v = 0; v < m.vertex_count; ++v)
      std::memcpy(m.vertices + 4 * v, in.positions.data() + 3 * v, 3 * sizeof(float));
    m.normals = in.normals;
    m.colours = in.vertex_colours;
    m.albedo_scale = in.albedo_scale;
    m.reference = in.reference_positions;
    set_wrinkles(m, in);
    rtcUpdateGeometryBuffer(m.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
    if (m.vertices_close) {
      for (std::size_t v = 0; v < m.vertex_count; ++v)
        std::memcpy(m.vertices_close + 4 * v, closes[i]->positions.data() + 3 * v, 3 * sizeof(float));
      m.normals_close = closes[i]->normals;
      rtcUpdateGeometryBuffer(m.geometry, RTC_BUFFER_TYPE_VERTEX, 1);
    }
    rtcCommitGeometry(m.geometry);
    m.caps.update(in.positions, m.vertices_close ? std::span<const float>(closes[i]->positions) : std::span<const float>());
  }
  for (std::size_t i = 0; i < curves_.size(); ++i) {
    Curves& c = curves_[i];
    if (!c.deforming) continue;
    std::memcpy(c.points, geometry.curves[i].points.data(), 4 * c.point_count * sizeof(float));
    rtcUpdateGeometryBuffer(c.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
    if (c.points_close) {
      std::memcpy(c.points_close, close->curves[i].points.data(), 4 * c.point_count * sizeof(float));
      rtcUpdateGeometryBuffer(c.geometry, RTC_BUFFER_TYPE_VERTEX, 1);
    }
    rtcCommitGeometry(c.geometry);
  }
  rtcCommitScene(scene_);
  check_errors("refitting the scene");
  update_bounds();
  return true;
}

void EmbreeScene::rebuild(const anim::FrameGeometry& geometry, const anim::FrameGeometry* close,
                          const MaterialLookup& material_of) {
  // Validate everything first, so a bad mesh leaves the previous scene intact.
  for (const auto& in : geometry.meshes) {
    if (in.triangle_count() == 0) continue;
    if (in.positions.size() % 3 || in.normals.size() != in.positions.size() ||
        in.parts.size() != in.triangle_count() ||
        (!in.vertex_colours.empty() && in.vertex_colours.size() != in.positions.size()) ||
        (!in.albedo_scale.empty() && in.albedo_scale.size() != in.positions.size()) ||
        (!in.reference_positions.empty() && in.reference_positions.size() != in.positions.size()))
      throw std::runtime_error(fmt::format("mesh \"{}\": inconsistent buffers ({} positions, {} normals, "
                                           "{} colours, {} parts for {} triangles)", in.name, in.positions.size(),
                                           in.normals.size(), in.vertex_colours.size(), in.parts.size(),
                                           in.triangle_count()));
    for (std::uint32_t idx : in.triangles)
      if (idx >= in.vertex_count())
        throw std::runtime_error(fmt::format("mesh \"{}\": vertex index {} out of range", in.name, idx));
  }
  release_meshes();
  std::size_t input_index = 0;
  std::vector<const anim::FrameMesh*> closes;
  if (close)
    for (const auto& in : close->meshes)
      if (in.triangle_count() > 0) closes.push_back(&in);
  for (const auto& in : geometry.meshes) {
    if (in.triangle_count() == 0) continue;
    const anim::FrameMesh* moved = close && in.deforming ? closes[input_index] : nullptr;
    ++input_index;
    Mesh m;
    m.deforming = in.deforming;
    m.vertex_count = in.vertex_count();
    m.triangles = in.triangles;
    m.normals = in.normals;
    m.colours = in.vertex_colours;
    m.albedo_scale = in.albedo_scale;
    m.reference = in.reference_positions;
    set_wrinkles(m, in);
    m.parts = in.parts;
    m.geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Padded to 16 bytes per vertex: Embree reads vertices with 16-byte loads.
    m.vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        m.geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 4 * sizeof(float), m.vertex_count));
    auto* index = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
        m.geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), in.triangle_count()));
    if (moved) {
      rtcSetGeometryTimeStepCount(m.geometry, 2);
      m.vertices_close = static_cast<float*>(rtcSetNewGeometryBuffer(
          m.geometry, RTC_BUFFER_TYPE_VERTEX, 1, RTC_FORMAT_FLOAT3, 4 * sizeof(float), m.vertex_count));
      m.normals_close = moved->normals;
    }
    check_errors("allocating geometry buffers");
    for (std::size_t v = 0; v < m.vertex_count; ++v) {
      std::memcpy(m.vertices + 4 * v, in.positions.data() + 3 * v, 3 * sizeof(float));
      m.vertices[4 * v + 3] = 0;
      if (moved) {
        std::memcpy(m.vertices_close + 4 * v, moved->positions.data() + 3 * v, 3 * sizeof(float));
        m.vertices_close[4 * v + 3] = 0;
      }
    }
    std::memcpy(index, in.triangles.data(), in.triangles.size() * sizeof(std::uint32_t));
    m.materials.resize(in.triangle_count());
    // Shadow-transparent triangles, by primitive (a mesh may mix them with opaque ones:
    // the ICT head's eyes hold the corneal shell and the iris in one mesh).
    std::vector<char> transparent_prims(in.triangle_count(), 0);
    bool any_transparent = false;
    for (std::size_t t = 0; t < in.triangle_count(); ++t) {
      m.materials[t] = material_of(in, in.parts[t]);
      const auto mi = static_cast<std::size_t>(m.materials[t]);
      transparent_prims[t] = mi < shadow_transparent_materials_.size() && shadow_transparent_materials_[mi];
      any_transparent = any_transparent || transparent_prims[t];
    }
    // Deforming meshes refit their BVH on later updates instead of rebuilding it.
    rtcSetGeometryBuildQuality(m.geometry, m.deforming ? RTC_BUILD_QUALITY_REFIT : RTC_BUILD_QUALITY_HIGH);
    rtcCommitGeometry(m.geometry);
    m.id = rtcAttachGeometry(scene_, m.geometry);
    if (mesh_of_geometry_.size() <= m.id) mesh_of_geometry_.resize(m.id + 1, -1);
    mesh_of_geometry_[m.id] = static_cast<int>(meshes_.size());
    if (transparent_geometry_.size() <= m.id) transparent_geometry_.resize(m.id + 1);
    if (any_transparent) transparent_geometry_[m.id] = std::move(transparent_prims);
    has_transparent_ = has_transparent_ || any_transparent;
    // A mesh that subsurface walks run inside gets caps over its openings, welded in the
    // rest pose (or a static mesh's only pose), never in this frame's: the caps must not
    // depend on which frame built the scene.
    const bool walked = std::any_of(m.materials.begin(), m.materials.end(), [&](int mi) {
      return static_cast<std::size_t>(mi) < subsurface_materials_.size() && subsurface_materials_[mi];
    });
    // (A deforming mesh without rest positions is not welded, and says so: welded in this
    // frame's pose, its caps would depend on the frame, FrameRenderer.ExactTies...)
    const std::span<const float> rest = !in.reference_positions.empty() ? std::span<const float>(in.reference_positions)
                                        : !in.deforming                 ? std::span<const float>(in.positions)
                                                                        : std::span<const float>();
    const WalkCaps found = walked ? find_walk_caps(in.triangles, m.vertex_count, rest) : WalkCaps{};
    m.name = in.name;
    m.cap_problems = found.problems;
    if (walked && m.caps.build(device_, scene_, found, in.positions,
                               moved ? std::span<const float>(moved->positions) : std::span<const float>(),
                               in.deforming)) {
      if (mesh_of_cap_.size() <= m.caps.id) mesh_of_cap_.resize(m.caps.id + 1, -1);
      mesh_of_cap_[m.caps.id] = static_cast<int>(meshes_.size());
    }
    meshes_.push_back(std::move(m));
  }
  build_curves(geometry, close, material_of);
  rtcCommitScene(scene_);
  check_errors("building the scene");
  update_bounds();
  check_walk_caps();
}

// One warning line per walked mesh whose caps are not clean (walk_caps.h).
void EmbreeScene::check_walk_caps() {
  walk_cap_warnings_.clear();
  for (Mesh& m : meshes_) {
    if (m.caps.geometry)
      m.cap_problems.crossing_loops += count_crossing_cap_fans(m.caps, m.id, [&](const Ray& ray, SurfaceHit* hit) {
        return intersect(ray, hit);
      });
    const std::string problems = m.cap_problems.describe();
    if (problems.empty()) continue;
    walk_cap_warnings_.push_back(fmt::format("mesh '{}': skin walk caps: {}", m.name, problems));
    std::fprintf(stderr, "facefarm: warning: %s\n", walk_cap_warnings_.back().c_str());
  }
}

void EmbreeScene::build_curves(const anim::FrameGeometry& geometry, const anim::FrameGeometry* close,
                               const MaterialLookup& material_of) {
  for (std::size_t i = 0; i < geometry.curves.size(); ++i) {
    const anim::CurveSet& in = geometry.curves[i];
    if (in.points.empty() || in.points.size() % 16)
      throw std::runtime_error(fmt::format("curves \"{}\": {} floats, expected 16 per strand", in.name, in.points.size()));
    const anim::CurveSet* moved = close && in.deforming ? &close->curves.at(i) : nullptr;
    Curves c;
    c.deforming = in.deforming;
    c.point_count = in.points.size() / 4;
    anim::FrameMesh named;
    named.name = in.name;
    c.material = material_of(named, in.part);
    c.geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_ROUND_BEZIER_CURVE);
    c.points = static_cast<float*>(rtcSetNewGeometryBuffer(c.geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                                                           4 * sizeof(float), c.point_count));
    if (moved) {
      rtcSetGeometryTimeStepCount(c.geometry, 2);
      c.points_close = static_cast<float*>(rtcSetNewGeometryBuffer(c.geometry, RTC_BUFFER_TYPE_VERTEX, 1,
                                                                   RTC_FORMAT_FLOAT4, 4 * sizeof(float), c.point_count));
    }
    auto* index = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
        c.geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(std::uint32_t), c.point_count / 4));
    check_errors("allocating curve buffers");
    std::memcpy(c.points, in.points.data(), in.points.size() * sizeof(float));
    if (moved) std::memcpy(c.points_close, moved->points.data(), in.points.size() * sizeof(float));
    for (std::size_t s = 0; s < c.point_count / 4; ++s) index[s] = static_cast<std::uint32_t>(4 * s);
    rtcSetGeometryBuildQuality(c.geometry, c.deforming ? RTC_BUILD_QUALITY_REFIT : RTC_BUILD_QUALITY_HIGH);
    rtcCommitGeometry(c.geometry);
    c.id = rtcAttachGeometry(scene_, c.geometry);
    if (mesh_of_geometry_.size() <= c.id) mesh_of_geometry_.resize(c.id + 1, -1);
    mesh_of_geometry_[c.id] = -2 - static_cast<int>(curves_.size());
    curves_.push_back(c);
  }
}

Vec3f EmbreeScene::curve_tangent(const Curves& c, unsigned primitive, float u, float time) const {
  // Derivative of the cubic Bézier: 3[(1-u)²(P1-P0) + 2u(1-u)(P2-P1) + u²(P3-P2)].
  auto point = [&](int k) {
    const float* a = c.points + 4 * (4 * static_cast<std::size_t>(primitive) + k);
    Vec3f p{a[0], a[1], a[2]};
    if (c.points_close && time != 0.0f) {
      const float* b = c.points_close + 4 * (4 * static_cast<std::size_t>(primitive) + k);
      p = p * (1.0f - time) + Vec3f{b[0], b[1], b[2]} * time;
    }
    return p;
  };
  const Vec3f p0 = point(0), p1 = point(1), p2 = point(2), p3 = point(3);
  const float w = 1.0f - u;
  Vec3f d = (p1 - p0) * (w * w) + (p2 - p1) * (2 * u * w) + (p3 - p2) * (u * u);
  if (length_squared(d) == 0) d = p3 - p0;
  return normalize(d);
}

void EmbreeScene::update_bounds() {
  RTCBounds b;
  rtcGetSceneBounds(scene_, &b);
  bounds_min_ = {b.lower_x, b.lower_y, b.lower_z};
  bounds_max_ = {b.upper_x, b.upper_y, b.upper_z};
  if (meshes_.empty() && curves_.empty()) bounds_min_ = bounds_max_ = Vec3f(0.0f);
}

void EmbreeScene::set_wrinkles(Mesh& m, const anim::FrameMesh& in) {
  const bool active = in.wrinkles && std::any_of(in.wrinkle_activation.begin(), in.wrinkle_activation.end(),
                                                 [](float a) { return a > 0.0f; });
  m.wrinkles = active ? in.wrinkles : nullptr;
  m.wrinkle_activation = active ? in.wrinkle_activation : std::vector<float>{};
  m.wrinkle_origin = Vec3f{in.wrinkle_origin[0], in.wrinkle_origin[1], in.wrinkle_origin[2]};
}

void EmbreeScene::set_shadow_transparent_materials(std::vector<bool> by_material) {
  shadow_transparent_materials_ = std::move(by_material);
}

void EmbreeScene::set_subsurface_materials(std::vector<bool> by_material) {
  subsurface_materials_ = std::move(by_material);
}

bool EmbreeScene::part_centroid(anim::SurfacePart part, Vec3f* centre) const {
  Vec3f sum;
  double count = 0;
  for (const auto& m : meshes_) {
    for (std::size_t t = 0; t < m.parts.size(); ++t) {
      if (m.parts[t] != part) continue;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t i = m.triangles[3 * t + k];
        sum += Vec3f{m.vertices[4 * i], m.vertices[4 * i + 1], m.vertices[4 * i + 2]};
      }
      count += 3;
    }
  }
  if (count == 0) return false;
  *centre = sum / static_cast<float>(count);
  return true;
}

}  // namespace facefarm
