#pragma once
// Pieces shared by the brow/lash groom (hair_groom.cpp) and the scalp groom
// (scalp_groom.cpp): deterministic jitter, the nearest skin point, the local frame on a
// skin triangle, and a strand stored in its root's frame. Units: metres, world space.
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "anim/core/vec3.h"
#include "anim/head/hair_groom.h"
#include "anim/rig/frame_mesh.h"

namespace facefarm::anim::hair {

// Placement jitter: splitmix64, so the groom is the same on every platform.
struct Jitter {
  std::uint64_t state;
  double next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1p-53;
  }
  double in(double lo, double hi) { return lo + (hi - lo) * next(); }
};

inline Vec3 vertex(const FrameMesh& m, std::uint32_t i) {
  return {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]};
}
inline Vec3 vertex_normal(const FrameMesh& m, std::uint32_t i) {
  return {m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]};
}

// The point of the skin (triangles of SurfacePart::Skin) nearest a query: its triangle,
// barycentric weights (of the triangle's vertices 0, 1, 2; sum 1) and position.
struct SkinPoint {
  std::uint32_t triangle = 0;
  Vec3 weights, point;
  double distance = std::numeric_limits<double>::infinity();  // metres; infinite: no skin
};

// Nearest-skin-point queries for every groom: skin triangles binned in 8 mm cells by
// their bounding boxes. Exact: the search widens ring by ring until the nearest point
// found lies inside the searched block, and ties go to the lowest triangle index (the
// result of a linear scan over all skin triangles in index order).
class SkinGrid {
 public:
  static constexpr double kCell = 0.008;  // metres
  explicit SkinGrid(const FrameMesh& skin);
  bool empty() const { return cells_.empty(); }
  SkinPoint nearest(const Vec3& p) const;
  // The interpolated vertex normal at a skin point (unit, world).
  Vec3 normal_at(const SkinPoint& s) const;

 private:
  static int cell(double x);
  static std::int64_t key(int i, int j, int k);
  const FrameMesh& skin_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells_;
  int lo_[3] = {0, 0, 0}, hi_[3] = {-1, -1, -1};  // the occupied cells' index range
};

// A point on one triangle of a mesh and the local frame there: normal (interpolated
// vertex normals) and the tangent the triangle's edges carry (a·e1 + b·e2).
struct SurfaceFrame {
  Vec3 p, t, b, n;
};
SurfaceFrame frame_at(const FrameMesh& m, std::uint32_t tri, double w1, double w2, double ea, double eb);

// A strand rooted at (tri, w1, w2) whose control points 1..3 are root + offsets[k]
// (world, rest skin), stored in the root's frame; `direction` (world, along the skin)
// fixes the tangent the edges carry. Radii taper linearly to tip_scale at the tip.
HairGroom::Strand strand_on_triangle(const FrameMesh& skin, std::uint32_t tri, double w1, double w2,
                                     const Vec3& direction, const Vec3 offsets[3], double root_radius,
                                     double tip_scale, SurfacePart part);

}  // namespace facefarm::anim::hair
