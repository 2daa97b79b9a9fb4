#pragma once
// The Embree 3 scene of the frame's triangle meshes: one triangle geometry per FrameMesh
// (face, eyes, static props). Deforming meshes are refit when only their vertices move;
// any topology change rebuilds every geometry. Robust intersection is on (no cracks at
// shared edges, which a deforming face must not show).
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include "anim/rig/frame_mesh.h"
#include "renderer/core/math.h"
#include "renderer/trace/eye_pattern.h"
#include "renderer/trace/walk_caps.h"

namespace facefarm {

// A ray hit resolved to what shading needs; world space, metres.
struct SurfaceHit {
  float t = 0;
  Vec3f p;              // hit position
  Vec3f ng;             // unit geometric normal, outward (CCW side)
  Vec3f ns;             // unit shading normal (interpolated vertex normal), outward
  int material = -1;    // index into the renderer's material table
  bool has_vertex_colour = false;
  Rgbf vertex_colour;   // interpolated FrameMesh::vertex_colours
  Rgbf albedo_scale{1.0f};  // interpolated FrameMesh::albedo_scale (1 without one)
  Vec3f p_reference;        // interpolated FrameMesh::reference_positions (= p without them), metres
  // The mesh's fine wrinkles when any is active this frame (null otherwise), their
  // activations and the face frame's origin in the world (FrameMesh::wrinkles).
  const anim::WrinkleField* wrinkles = nullptr;
  const float* wrinkle_activation = nullptr;
  Vec3f wrinkle_origin;
  unsigned geometry = 0, primitive = 0;
  // A hair strand (round Bézier curve): ng = ns = the tube's surface normal at the hit,
  // tangent = unit direction along the strand (root to tip).
  bool hair = false;
  Vec3f tangent;
};

// A walk segment's nearest boundary hit before its resolution into a SurfaceHit: what
// the subsurface walk tests at every step (world space, metres). resolve_walk_hit turns
// the one where the walk leaves into the SurfaceHit intersect_geometry would give.
struct WalkHit {
  float t = 0;
  Vec3f p;   // hit position (barycentric, as SurfaceHit::p)
  Vec3f ng;  // unit geometric normal, outward (CCW side)
  unsigned geometry = 0, primitive = 0;
  float u = 0, v = 0;  // Embree's barycentric coordinates in the triangle
};

// One ray query as the renderer issued it (benchmarks replay them through bare Embree).
struct TracedQuery {
  Vec3f origin, dir;  // world, metres; dir unit
  float tnear = 0, tfar = INFINITY, time = 0;
  bool occlusion = false;  // rtcOccluded1 (shadow ray) rather than a closest hit
  unsigned only = 0xffffffffu;  // closest hit on this Embree geometry only (the skin walk), else any
};

class EmbreeScene {
 public:
  // Embree errors reported by the device's callback are collected and raised as
  // std::runtime_error from the next call that checks (construction, update).
  EmbreeScene();
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // material_of(mesh, part) gives the material index of a triangle's part.
  using MaterialLookup = std::function<int(const anim::FrameMesh&, anim::SurfacePart)>;
  // Replaces the geometry: vertex update + BVH refit where every mesh keeps its
  // topology, otherwise a full rebuild. Returns true when it refit.
  bool set_geometry(const anim::FrameGeometry& geometry, const MaterialLookup& material_of);
  // Deformation motion blur: the deforming meshes at shutter open and close as two Embree
  // time steps (linear in between; rays carry their time in [0, 1]); `close` must have
  // the topology of `open`. Static meshes use `open`. Returns true when it refit.
  bool set_motion_geometry(const anim::FrameGeometry& open, const anim::FrameGeometry& close,
                           const MaterialLookup& material_of);

  // Closest hit along the ray in (0, ray.tmax); thread-safe.
  bool intersect(const Ray& ray, SurfaceHit* hit) const;
  // Closest hit on Embree geometry `geometry` only (the others are passed through), or
  // on the caps over its openings (walk_caps.h; then hit->geometry differs from
  // `geometry`, and only t, p, ng = ns and primitive are set): the subsurface walk's
  // boundary; hits before tnear are skipped. Thread-safe.
  bool intersect_geometry(const Ray& ray, unsigned geometry, SurfaceHit* hit, float tnear = 0) const;
  // The same query for a walk's steps, unresolved: `caps` = walk_caps_of(geometry), looked
  // up once per walk. A walk step that meets nothing (most do) costs the traversal alone.
  bool intersect_walk(const Ray& ray, unsigned geometry, unsigned caps, float tnear, WalkHit* hit) const;
  // The Embree geometry of the caps over mesh `geometry`'s openings, or
  // RTC_INVALID_GEOMETRY_ID (a closed mesh, or not a mesh).
  unsigned walk_caps_of(unsigned geometry) const;
  // What intersect_geometry gives for the query intersect_walk answered with `hit`
  // (`ray` is that query's; only its time and direction are read).
  void resolve_walk_hit(const Ray& ray, const WalkHit& hit, SurfaceHit* out) const;
  // Any hit in (0, tmax) that is not on a shadow-transparent triangle nor on primitive
  // (skip_geometry, skip_primitive) (the strand a ray leaves from); thread-safe.
  // *crossed_transparent (if given) tells whether the segment passed through one.
  bool occluded(const Vec3f& origin, const Vec3f& dir, float tmax, float time = 0,
                bool* crossed_transparent = nullptr, unsigned skip_geometry = 0xffffffffu,
                unsigned skip_primitive = 0xffffffffu) const;
  // Materials (by index) that shadow rays pass through (the cornea: a deliberate rule so
  // that irises are lit by next-event estimation instead of by caustic paths). Applies
  // from the next geometry rebuild; per triangle (by its material).
  void set_shadow_transparent_materials(std::vector<bool> by_material);
  // Materials (by index) that subsurface walks run under: a mesh with a triangle of one
  // gets caps over its openings (walk_caps.h). Applies from the next geometry rebuild.
  void set_subsurface_materials(std::vector<bool> by_material);
  // The eyes' frames of the current geometry (eye_pattern.h); empty without eyes.
  const std::vector<EyeFrame>& eyes() const { return eyes_; }

  Vec3f bounds_min() const { return bounds_min_; }
  Vec3f bounds_max() const { return bounds_max_; }
  bool empty() const { return meshes_.empty(); }
  std::size_t triangle_count() const;
  std::size_t strand_count() const;
  RTCScene handle() const { return scene_; }
  // Benchmarks: while set, every query (closest hit, occlusion) is appended to *log.
  // Not thread-safe: record with one rendering thread. nullptr stops recording.
  void record_queries(std::vector<TracedQuery>* log) { query_log_ = log; }
  // Centre of the triangles of a part over all meshes (e.g. the pupils, for autofocus);
  // false if no triangle has that part.
  bool part_centroid(anim::SurfacePart part, Vec3f* centre) const;
  // What the last build found wrong with walked meshes' caps, one line per mesh (also
  // printed as warnings): e.g. "mesh 'skin': skin walk caps: 1 open boundary chain ...".
  const std::vector<std::string>& walk_cap_warnings() const { return walk_cap_warnings_; }

 private:
  struct Mesh {
    RTCGeometry geometry = nullptr;
    unsigned id = 0;
    bool deforming = true;
    std::vector<std::uint32_t> triangles;
    std::vector<float> normals, colours, albedo_scale, reference;
    std::shared_ptr<const anim::WrinkleField> wrinkles;  // null unless one is active this frame
    std::vector<float> wrinkle_activation;
    Vec3f wrinkle_origin;
    std::vector<int> materials;  // per triangle
    float* vertices = nullptr;   // Embree-owned vertex buffer, xyz + pad per vertex
    float* vertices_close = nullptr;  // time step 1 (shutter close) when moving, else null
    std::vector<float> normals_close;
    std::size_t vertex_count = 0;
    std::vector<anim::SurfacePart> parts;
    WalkCapGeometry caps;  // over the openings of a subsurface mesh (walk rays only)
    WalkCapProblems cap_problems;
    std::string name;
  };
  // Hair strands: one round cubic Bézier geometry per CurveSet (x y z r per point).
  struct Curves {
    RTCGeometry geometry = nullptr;
    unsigned id = 0;
    int material = 0;
    bool deforming = true;
    std::size_t point_count = 0;
    float* points = nullptr;        // Embree-owned, time step 0
    float* points_close = nullptr;  // time step 1 when moving
  };
  // Where strand `primitive` of `c` runs at `time` and the hit's curve parameter u.
  Vec3f curve_tangent(const Curves& c, unsigned primitive, float u, float time) const;
  bool update(const anim::FrameGeometry& geometry, const anim::FrameGeometry* close,
              const MaterialLookup& material_of);
  void rebuild(const anim::FrameGeometry& geometry, const anim::FrameGeometry* close,
               const MaterialLookup& material_of);
  void build_curves(const anim::FrameGeometry& geometry, const anim::FrameGeometry* close,
                    const MaterialLookup& material_of);
  void release_meshes();
  void check_errors(const char* what);
  void update_bounds();
  void check_walk_caps();  // fills walk_cap_warnings_ and prints them
  // Keeps a mesh's wrinkles only when one is active this frame (no cost otherwise).
  static void set_wrinkles(Mesh& m, const anim::FrameMesh& in);
  // Closest hit in (0, ray.tmax), on `only` if it is a geometry id (else on any).
  bool closest_hit(const Ray& ray, unsigned only, float tnear, SurfaceHit* hit) const;
  // The Embree query of closest_hit: on `only` and its caps `only_cap` (walk rays), or on
  // any geometry (only = RTC_INVALID_GEOMETRY_ID); false when nothing is met.
  bool nearest(const Ray& ray, unsigned only, unsigned only_cap, float tnear, RTCRayHit* rh) const;
  // The SurfaceHit of Embree hit `h` at distance t along `ray`.
  void resolve(const Ray& ray, const RTCHit& h, float t, SurfaceHit* hit) const;

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<Mesh> meshes_;
  std::vector<Curves> curves_;
  std::vector<int> mesh_of_geometry_;  // Embree geometry id -> index in meshes_, or -2 - curve index
  std::vector<bool> shadow_transparent_materials_, subsurface_materials_;
  std::vector<std::string> walk_cap_warnings_;
  std::vector<int> mesh_of_cap_;  // Embree geometry id -> index in meshes_ of the mesh it caps, or -1
  std::vector<std::vector<char>> transparent_geometry_;  // [geometry id][primitive]: 1 = shadow-transparent
  bool has_transparent_ = false;
  std::vector<EyeFrame> eyes_;
  std::vector<TracedQuery>* query_log_ = nullptr;
  Vec3f bounds_min_, bounds_max_;
  mutable std::mutex error_mutex_;
  std::string pending_error_;
  static void error_callback(void* user, RTCError code, const char* message);
};

}  // namespace facefarm
