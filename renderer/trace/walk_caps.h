#pragma once
// Caps over the openings of a mesh that a subsurface walk runs inside (an imported head
// is open at the neck). A cap is a fan of triangles from each boundary loop's vertices to
// the loop's centroid, so the mesh and its caps bound a closed volume: a walk ray that
// reaches a cap has reached a cut through the body, where the walk mirrors (skin.h), and
// one that is still inside can be told from one that left by its nearest hit (a ray run to
// infinity, skin.h's leak probe, meets the mesh or a cap from inside only while the caps
// close the mesh; with a gap they leave open, a walk still inside can be taken as leaked
// through it — the warnings below name such gaps). Caps are
// seen only by walk rays (Embree ray mask kWalkCapMask); camera, bounce and shadow rays
// never meet them. They follow the deforming mesh: their vertices are mesh vertices and
// the loops' centroids, recomputed per frame.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

namespace facefarm {

// Ray mask bits: every geometry answers kSceneMask; caps answer only kWalkCapMask.
constexpr unsigned kSceneMask = 1u, kWalkCapMask = 2u;

// What the caps of one mesh could not close as they should, for a one-line warning: a
// walk that leaks through such a gap is lost (skin.h), so the skin darkens there.
struct WalkCapProblems {
  std::size_t pinch_vertices = 0;  // vertices where two loops meet (each loop capped on its own)
  std::size_t open_chains = 0;     // boundary chains that do not close (capped across their gap)
  std::size_t short_loops = 0;     // loops of fewer than 3 edges (left open)
  bool unwelded = false;           // no weld positions (a deforming mesh without rest positions): every seam opens
  std::size_t crossing_loops = 0;  // loops whose centroid fan crosses the mesh (found by the scene)
  // "" when nothing is wrong (pinch vertices alone are not: they are capped right);
  // otherwise what was found, e.g. "2 open boundary chains (capped across their gaps)".
  std::string describe() const;
};

// The openings of one triangle mesh as cap triangles.
struct WalkCaps {
  // Cap vertex i < loop_vertices.size() is mesh vertex loop_vertices[i]; the loops are
  // consecutive: loop l holds cap vertices [loop_begin[l], loop_begin[l + 1]), in the
  // order the mesh's boundary edges run. Cap vertex loop_vertices.size() + l is loop l's
  // centroid.
  std::vector<std::uint32_t> loop_vertices;
  std::vector<std::uint32_t> loop_begin;
  std::vector<std::uint32_t> triangles;  // 3 cap vertex indices each, wound outward like the mesh
  WalkCapProblems problems;
  std::size_t loop_count() const { return loop_begin.empty() ? 0 : loop_begin.size() - 1; }
  std::size_t vertex_count() const { return loop_vertices.size() + loop_count(); }
};

// The boundary loops of a mesh of `vertex_count` vertices (triangles: 3 indices each,
// counter-clockwise seen from outside); an edge is a boundary when exactly one triangle
// uses it. Vertices at exactly the same `weld_positions` (xyz per vertex, metres; empty:
// none) are one point, so a mesh split at normal or UV seams is closed where its faces
// meet. Weld by positions that never change (a static mesh's, a deforming one's rest
// pose), so the caps depend on the mesh alone, not on the frame that built the scene.
// Where two loops share a vertex (a pinch) each loop goes on along the next boundary edge
// round the vertex across its own hole (turning about the surface normal there), so each
// hole gets its own cap.
// No triangles for a closed mesh (problems may still say why, e.g. only short loops).
WalkCaps find_walk_caps(std::span<const std::uint32_t> triangles, std::size_t vertex_count,
                        std::span<const float> weld_positions);

// Writes the caps' vertices for mesh positions `positions` (xyz per vertex) into `out`
// (Embree's layout: xyz + pad per cap vertex, caps.vertex_count() of them).
void place_walk_cap_vertices(const WalkCaps& caps, std::span<const float> positions, float* out);

struct Ray;
struct SurfaceHit;
struct WalkCapGeometry;
// Loops whose fan crosses their own mesh (a slit or arched loop): a segment from the
// loop's centroid to a loop vertex, short of the vertex by 0.1 %, meets a triangle of
// Embree geometry `mesh_geometry`. `intersect` is the scene's closest hit for camera rays
// (caps unseen), placed caps (their vertices) in metres, world space.
std::size_t count_crossing_cap_fans(const WalkCapGeometry& caps, unsigned mesh_geometry,
                                    const std::function<bool(const Ray&, SurfaceHit*)>& intersect);

// The Embree triangle geometry of one mesh's caps (mask kWalkCapMask), attached to
// `scene`; `close_positions` (may be empty) is the shutter-close pose of a moving mesh.
struct WalkCapGeometry {
  WalkCaps caps;
  RTCGeometry geometry = nullptr;
  unsigned id = RTC_INVALID_GEOMETRY_ID;
  float* vertices = nullptr;        // Embree-owned, time step 0
  float* vertices_close = nullptr;  // time step 1 when moving, else null
  bool deforming = false;

  // Builds and attaches the geometry; false (nothing attached) when the mesh is closed.
  bool build(RTCDevice device, RTCScene scene, WalkCaps mesh_caps, std::span<const float> positions,
             std::span<const float> close_positions, bool deforming_mesh);
  // Follows the mesh to its new pose (refit at the next scene commit).
  void update(std::span<const float> positions, std::span<const float> close_positions);
  void release(RTCScene scene);
};

}  // namespace facefarm
