#pragma once
// Short scalp hair (hair.scalp): a close men's crop grown on the rest skin above a
// hairline derived from the head itself, not placed by hand per head. The hairline
// follows the forehead a forehead-height above the brows (the rule of thirds: brow to
// hairline ≈ half of brow to upper lip), recedes a little at the temples, comes down in
// front of the ears to a short sideburn, arches over each ear (the auricle found in the
// skin as the most lateral skin behind the eyes) and drops to the nape below the lobes.
// Strands are rooted like brows (triangle + barycentrics, control points in the root's
// frame), follow the scalp (walked over the skin surface, a little above it), combed by
// one flow field: back on top, back and down at the sides, down at the nape; clumped by
// a shared direction and length per 7 mm cell. Units: metres, world space.
#include <cstdint>
#include <vector>

#include "anim/core/vec3.h"
#include "anim/head/hair_groom.h"
#include "anim/rig/frame_mesh.h"

namespace facefarm::anim {

struct FaceModel;
namespace hair {
class SkinGrid;
}

// The hairline of one head (world metres, face frame axes: +X left, -Y forward, +Z up).
struct Hairline {
  Vec3 centre;                 // between the ear centres
  Vec3 ear[2];                 // auricle centres, left then right (x: the most lateral point)
  double ear_half_y = 0, ear_half_z = 0;  // the auricle's half extents (front-back, up-down)
  double front_z = 0;          // the hairline over the forehead's middle
  double sideburn_z = 0;       // the lowest hair in front of the ear
  double nape_z = 0;           // the hairline at the back of the neck
  double top_z = 0;            // the skin's highest point (the crown)
  double corner_azimuth = 0;   // radians from the front about `centre`: the temple corner
  double ear_front_azimuth = 0, ear_back_azimuth = 0;
  Vec3 brows[4];               // brow.inner/outer l/r: kept bare around them
  // 0..1: how much hair grows at a rest-skin point; 0 on and below the hairline, 1 from
  // 3 mm inside it.
  double coverage(const Vec3& p) const;
  // Hairline height (world z) at an azimuth (radians, 0 = front, π = back).
  double height_at(double azimuth) const;
  double azimuth_of(const Vec3& p) const;
};

// The hairline of a head from its landmarks (brows, upper lip) and its rest skin (the
// crown; the ears, or in `rest_meshes` the skin-part meshes beside it such as the
// built-in head's separate auricles). `origin` is FaceSpec::position.
Hairline derive_hairline(const FaceModel& model, const FrameMesh& rest_skin, const std::vector<FrameMesh>& rest_meshes,
                         const Vec3& origin);

// Scalp strands on the rest skin at spec.scalp_density_per_cm2, appended to `out`;
// `grid` indexes rest_skin (anim/head/hair_strand.h).
void grow_scalp(const FrameMesh& rest_skin, const hair::SkinGrid& grid, const Hairline& line, const GroomSpec& spec,
                std::vector<HairGroom::Strand>* out);

// Per-vertex linear RGB multiplier of the skin albedo (3 floats per vertex): the scalp
// darkened where hair grows, so gaps between strands show hair-coloured skin.
std::vector<float> scalp_albedo_scale(const FrameMesh& rest_skin, const Hairline& line);

}  // namespace facefarm::anim
