#pragma once
// Pieces shared by the brow/lash groom (hair_groom.cpp) and the scalp groom
// (scalp_groom.cpp): deterministic jitter, the local frame on a skin triangle, and a
// strand stored in its root's frame. Units: metres, world space.
#include <cstdint>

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
