// EmbreeScene's ray queries: nearest hits (with the deterministic tie-break filter),
// the skin walk's segment queries, hit resolution into SurfaceHit, shadow rays. The
// scene's construction and per-frame update are in embree_scene.cpp.
#include "renderer/trace/embree_scene.h"

#include <algorithm>
#include <cmath>

namespace facefarm {

namespace {
// Closest-hit queries: every candidate Embree finds (nearest first within a leaf, and
// only those at or before the current tfar, inclusive) passes this filter, which keeps
// the nearest one and, among hits at exactly the same distance (a shared edge or vertex,
// coincident surfaces), the lowest (geometry id, primitive id). Traversal order depends
// on how the BVH was built or refit; this choice does not, so a hit is a function of the
// geometry alone, in one traversal. Hits on other geometries than `only` (the walk's
// boundary) and on the primitive a ray leaves from (a hair strand) are passed through.
struct ClosestContext {
  RTCIntersectContext context;  // first member: Embree passes its address back
  unsigned only = RTC_INVALID_GEOMETRY_ID, only_cap = RTC_INVALID_GEOMETRY_ID;  // the walk's mesh and its caps
  unsigned skip_geometry = RTC_INVALID_GEOMETRY_ID, skip_primitive = RTC_INVALID_GEOMETRY_ID;
  float t = INFINITY;
  unsigned geometry = RTC_INVALID_GEOMETRY_ID, primitive = RTC_INVALID_GEOMETRY_ID;
};

void keep_nearest_lowest_id(const RTCFilterFunctionNArguments* args) {
  auto* c = reinterpret_cast<ClosestContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const unsigned g = RTCHitN_geomID(args->hit, args->N, i), p = RTCHitN_primID(args->hit, args->N, i);
    const float t = RTCRayN_tfar(args->ray, args->N, i);  // the candidate's distance
    const bool wanted = (c->only == RTC_INVALID_GEOMETRY_ID || g == c->only || g == c->only_cap) &&
                        !(g == c->skip_geometry && p == c->skip_primitive);
    const bool better = t < c->t || (t == c->t && (g < c->geometry || (g == c->geometry && p < c->primitive)));
    if (!wanted || !better) {
      args->valid[i] = 0;
      continue;
    }
    c->t = t;
    c->geometry = g;
    c->primitive = p;
  }
}

// Shadow rays: hits on shadow-transparent triangles are rejected (traversal goes on) and
// remembered, so next-event estimation can tell the segment crossed one; a shadow ray
// leaving a hair strand also ignores that strand (see ClosestContext).
struct ShadowContext {
  RTCIntersectContext context;  // first member: Embree passes its address back
  const std::vector<std::vector<char>>* transparent = nullptr;  // [geometry][primitive]; null = none
  unsigned skip_geometry = RTC_INVALID_GEOMETRY_ID, skip_primitive = RTC_INVALID_GEOMETRY_ID;
  bool crossed = false;
};

void filter_shadow_hits(const RTCFilterFunctionNArguments* args) {
  auto* shadow = reinterpret_cast<ShadowContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const unsigned g = RTCHitN_geomID(args->hit, args->N, i), p = RTCHitN_primID(args->hit, args->N, i);
    if (g == shadow->skip_geometry && p == shadow->skip_primitive) {
      args->valid[i] = 0;
      continue;
    }
    const auto* table = shadow->transparent;
    if (table && g < table->size() && p < (*table)[g].size() && (*table)[g][p]) {
      args->valid[i] = 0;
      shadow->crossed = true;
    }
  }
}

// Vertex i of an Embree vertex buffer (xyz + pad) at the ray's time: linear between the
// shutter's two time steps when the geometry moves (close non-null and time > 0).
Vec3f vertex_at(const float* open, const float* close, std::uint32_t i, float time) {
  const Vec3f a{open[4 * i], open[4 * i + 1], open[4 * i + 2]};
  if (!close || time == 0.0f) return a;
  const Vec3f b{close[4 * i], close[4 * i + 1], close[4 * i + 2]};
  return a * (1.0f - time) + b * time;
}

// Where barycentrics (u, v) of triangle `tri` of an Embree vertex buffer lie at `time`,
// and the triangle's unit geometric normal (CCW side): the one formula every hit uses.
void triangle_point(const float* open, const float* close, const std::uint32_t* tri, float time, float u, float v,
                    Vec3f* p, Vec3f* ng) {
  const Vec3f p0 = vertex_at(open, close, tri[0], time), p1 = vertex_at(open, close, tri[1], time),
              p2 = vertex_at(open, close, tri[2], time);
  *p = p0 * (1.0f - u - v) + p1 * u + p2 * v;  // more accurate than origin + t * dir far from the origin
  *ng = normalize(cross(p1 - p0, p2 - p0));
}

// A walk ray's hit on a cap (an opening): where and which way it faces; the cap has no
// material, colours or shading normal of its own.
void cap_hit(const WalkCapGeometry& caps, const Ray& ray, const RTCHit& h, float t, SurfaceHit* hit) {
  *hit = SurfaceHit{};
  hit->t = t;
  triangle_point(caps.vertices, caps.vertices_close, caps.caps.triangles.data() + 3 * std::size_t{h.primID}, ray.time,
                 h.u, h.v, &hit->p, &hit->ng);
  hit->ns = hit->ng;
  hit->p_reference = hit->p;
  hit->geometry = h.geomID;
  hit->primitive = h.primID;
}
}  // namespace

bool EmbreeScene::intersect(const Ray& ray, SurfaceHit* hit) const {
  return closest_hit(ray, RTC_INVALID_GEOMETRY_ID, 0.0f, hit);
}

bool EmbreeScene::intersect_geometry(const Ray& ray, unsigned geometry, SurfaceHit* hit, float tnear) const {
  return closest_hit(ray, geometry, tnear, hit);
}

bool EmbreeScene::closest_hit(const Ray& ray, unsigned only, float tnear, SurfaceHit* hit) const {
  RTCRayHit rh;
  if (!nearest(ray, only, walk_caps_of(only), tnear, &rh)) return false;
  resolve(ray, rh.hit, rh.ray.tfar, hit);
  return true;
}

unsigned EmbreeScene::walk_caps_of(unsigned geometry) const {
  if (geometry >= mesh_of_geometry_.size() || mesh_of_geometry_[geometry] < 0) return RTC_INVALID_GEOMETRY_ID;
  return meshes_[static_cast<std::size_t>(mesh_of_geometry_[geometry])].caps.id;
}

bool EmbreeScene::intersect_walk(const Ray& ray, unsigned geometry, unsigned caps, float tnear, WalkHit* hit) const {
  RTCRayHit rh;
  if (!nearest(ray, geometry, caps, tnear, &rh)) return false;
  // Only the walk's mesh and its caps answer a walk ray (the filter passes the others).
  const Mesh& m = meshes_[static_cast<std::size_t>(mesh_of_geometry_[geometry])];
  const bool on_cap = rh.hit.geomID != geometry;
  const float* open = on_cap ? m.caps.vertices : m.vertices;
  const float* close = on_cap ? m.caps.vertices_close : m.vertices_close;
  const std::uint32_t* tri = (on_cap ? m.caps.caps.triangles.data() : m.triangles.data()) + 3 * std::size_t{rh.hit.primID};
  // A moving mesh is where it was at the ray's time (linear between the time steps).
  const float time = on_cap ? ray.time : m.vertices_close ? ray.time : 0.0f;
  triangle_point(open, close, tri, time, rh.hit.u, rh.hit.v, &hit->p, &hit->ng);
  hit->t = rh.ray.tfar;
  hit->geometry = rh.hit.geomID;
  hit->primitive = rh.hit.primID;
  hit->u = rh.hit.u;
  hit->v = rh.hit.v;
  return true;
}

void EmbreeScene::resolve_walk_hit(const Ray& ray, const WalkHit& hit, SurfaceHit* out) const {
  RTCHit h{};
  h.geomID = hit.geometry;
  h.primID = hit.primitive;
  h.u = hit.u;
  h.v = hit.v;
  resolve(ray, h, hit.t, out);
}

bool EmbreeScene::nearest(const Ray& ray, unsigned only, unsigned only_cap, float tnear, RTCRayHit* rh) const {
  if (meshes_.empty() && curves_.empty()) return false;
  ClosestContext closest;
  rtcInitIntersectContext(&closest.context);
  closest.context.filter = &keep_nearest_lowest_id;
  closest.only = only;
  const bool walk = only != RTC_INVALID_GEOMETRY_ID;
  closest.only_cap = only_cap;
  closest.skip_geometry = ray.skip_geometry;
  closest.skip_primitive = ray.skip_primitive;
  rh->ray.org_x = ray.origin.x; rh->ray.org_y = ray.origin.y; rh->ray.org_z = ray.origin.z;
  rh->ray.dir_x = ray.dir.x; rh->ray.dir_y = ray.dir.y; rh->ray.dir_z = ray.dir.z;
  rh->ray.tnear = tnear;
  rh->ray.tfar = ray.tmax;
  rh->ray.time = ray.time;
  rh->ray.mask = walk ? kSceneMask | kWalkCapMask : kSceneMask;  // caps: walk rays only
  rh->ray.id = 0;
  rh->ray.flags = 0;
  rh->hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  if (query_log_) query_log_->push_back({ray.origin, ray.dir, tnear, ray.tmax, ray.time, false, only});
  rtcIntersect1(scene_, &closest.context, rh);
  return rh->hit.geomID != RTC_INVALID_GEOMETRY_ID;
}

void EmbreeScene::resolve(const Ray& ray, const RTCHit& h, float t, SurfaceHit* hit) const {
  if (h.geomID < mesh_of_cap_.size() && mesh_of_cap_[h.geomID] >= 0) {
    cap_hit(meshes_[static_cast<std::size_t>(mesh_of_cap_[h.geomID])].caps, ray, h, t, hit);
    return;
  }
  if (mesh_of_geometry_[h.geomID] <= -2) {
    // A hair strand: the tube's normal from Embree, the tangent from the curve.
    const Curves& c = curves_[static_cast<std::size_t>(-2 - mesh_of_geometry_[h.geomID])];
    hit->t = t;
    hit->p = ray.origin + ray.dir * t;
    hit->tangent = curve_tangent(c, h.primID, h.u, c.points_close ? ray.time : 0.0f);
    Vec3f n = Vec3f{h.Ng_x, h.Ng_y, h.Ng_z};
    n = length_squared(n) > 0 ? normalize(n) : -ray.dir;
    hit->ng = hit->ns = n;
    hit->material = c.material;
    hit->has_vertex_colour = false;
    hit->albedo_scale = Rgbf(1.0f);
    hit->wrinkles = nullptr;
    hit->geometry = h.geomID;
    hit->primitive = h.primID;
    hit->hair = true;
    return;
  }
  hit->hair = false;
  const Mesh& m = meshes_[mesh_of_geometry_[h.geomID]];
  const std::uint32_t prim = h.primID;
  const std::uint32_t* tri = m.triangles.data() + 3 * std::size_t{prim};
  const std::uint32_t i0 = tri[0], i1 = tri[1], i2 = tri[2];
  const float u = h.u, v = h.v, w = 1.0f - u - v;
  // A moving mesh is where it was at the ray's time (linear between the time steps).
  const float time = m.vertices_close ? ray.time : 0.0f;
  auto normal = [&](std::uint32_t i) {
    const Vec3f a{m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]};
    if (time == 0.0f) return a;
    const Vec3f b{m.normals_close[3 * i], m.normals_close[3 * i + 1], m.normals_close[3 * i + 2]};
    return a * (1.0f - time) + b * time;
  };
  hit->t = t;
  triangle_point(m.vertices, m.vertices_close, tri, time, u, v, &hit->p, &hit->ng);
  Vec3f ns = normalize(normal(i0) * w + normal(i1) * u + normal(i2) * v);
  if (!(dot(ns, ns) > 0.5f)) ns = hit->ng;
  hit->ns = ns;
  hit->material = m.materials[prim];
  hit->has_vertex_colour = !m.colours.empty();
  if (hit->has_vertex_colour) {
    auto colour = [&](std::uint32_t i) { return Vec3f{m.colours[3 * i], m.colours[3 * i + 1], m.colours[3 * i + 2]}; };
    hit->vertex_colour = colour(i0) * w + colour(i1) * u + colour(i2) * v;
  }
  hit->albedo_scale = Rgbf(1.0f);
  if (!m.albedo_scale.empty()) {
    auto scale = [&](std::uint32_t i) { return Vec3f{m.albedo_scale[3 * i], m.albedo_scale[3 * i + 1], m.albedo_scale[3 * i + 2]}; };
    hit->albedo_scale = scale(i0) * w + scale(i1) * u + scale(i2) * v;
  }
  hit->p_reference = hit->p;
  if (!m.reference.empty()) {
    auto ref = [&](std::uint32_t i) { return Vec3f{m.reference[3 * i], m.reference[3 * i + 1], m.reference[3 * i + 2]}; };
    hit->p_reference = ref(i0) * w + ref(i1) * u + ref(i2) * v;
  }
  hit->wrinkles = m.wrinkles.get();
  if (hit->wrinkles) {
    hit->wrinkle_activation = m.wrinkle_activation.data();
    hit->wrinkle_origin = m.wrinkle_origin;
  }
  hit->geometry = h.geomID;
  hit->primitive = prim;
}

bool EmbreeScene::occluded(const Vec3f& origin, const Vec3f& dir, float tmax, float time,
                           bool* crossed_transparent, unsigned skip_geometry, unsigned skip_primitive) const {
  if (meshes_.empty() && curves_.empty()) return false;
  ShadowContext shadow;
  rtcInitIntersectContext(&shadow.context);
  shadow.skip_geometry = skip_geometry;
  shadow.skip_primitive = skip_primitive;
  if (has_transparent_) shadow.transparent = &transparent_geometry_;
  if (has_transparent_ || skip_geometry != RTC_INVALID_GEOMETRY_ID) shadow.context.filter = &filter_shadow_hits;
  RTCIntersectContext& context = shadow.context;
  RTCRay r;
  r.org_x = origin.x; r.org_y = origin.y; r.org_z = origin.z;
  r.dir_x = dir.x; r.dir_y = dir.y; r.dir_z = dir.z;
  r.tnear = 0.0f;
  r.tfar = tmax;
  r.time = time;
  r.mask = kSceneMask;
  r.id = 0;
  r.flags = 0;
  if (query_log_) query_log_->push_back({origin, dir, 0.0f, tmax, time, true});
  rtcOccluded1(scene_, &context, &r);
  if (crossed_transparent) *crossed_transparent = shadow.crossed;
  return r.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
}

}  // namespace facefarm
