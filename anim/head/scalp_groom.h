#pragma once
// Short scalp hair (hair.scalp): a close men's crop grown on the rest skin above a
// hairline derived from the head itself, not placed by hand per head. The hairline
// follows the forehead a forehead-height above the brows (the rule of thirds: brow to
// hairline ≈ half of brow to upper lip) with a few mm of irregular wobble and a density
// ramp instead of an edge, recedes a little at the temples, comes down in
// front of the ears to a short sideburn, arches over each ear (the auricle found in the
// skin as the most lateral skin behind the eyes) and drops to the nape below the lobes.
// Strands are rooted like brows (triangle + barycentrics, control points in the root's
// frame), follow the scalp (walked over the skin surface, a little above it), combed by
// one flow field: back on top, back and down at the sides, down at the nape (a side
// parting as an option); gathered in clumps (hair.scalp_clump_radius) whose strands
// converge toward the clump's guide strand toward the tips. Units: metres, world space.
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
  double front_z = 0;          // the hairline over the forehead's middle (before the wobble)
  double sideburn_z = 0;       // the lowest hair in front of the ear
  double nape_z = 0;           // the hairline at the back of the neck
  double top_z = 0;            // the skin's highest point (the crown)
  double corner_azimuth = 0;   // radians from the front about `centre`: the temple corner
  double ear_front_azimuth = 0, ear_back_azimuth = 0;
  double half_width = 0;       // half the distance between the auricles
  double widows_peak = 0;      // how far the line dips at the forehead's middle (hair.scalp_widows_peak)
  double parting_x = 0;        // world x of a side parting on the front of the top; 0 with none
  bool parting = false;
  std::uint64_t seed = 1;      // the line's irregularity (hair.seed)
  Vec3 brows[4];               // brow.inner/outer l/r: kept bare around them
  // The front's density ramp: sparse fine hairs from 2.5 mm below the line, then density
  // rising to full over kRamp above it (a real hairline thins out, it has no edge).
  static constexpr double kRamp = 0.010, kBabyHairs = 0.0025, kBabyDensity = 0.06;  // metres, fraction
  // 0..1: how much hair grows at a rest-skin point (the fraction of full density).
  double coverage(const Vec3& p) const;
  // Height of p over the hairline below it (metres; negative under it).
  double depth(const Vec3& p) const;
  // Hairline height (world z) at a signed azimuth (radians, 0 = front, ±π = back, + the
  // head's left): the smooth line of the landmarks, a few mm of wobble, the widow's peak.
  double height_at(double azimuth) const;
  double smooth_height_at(double azimuth) const;  // the same without wobble and peak
  double azimuth_of(const Vec3& p) const;          // signed, as height_at takes it
};

// The hairline of a head from its landmarks (brows, upper lip) and its rest skin (the
// crown; the ears, or in `rest_meshes` the skin-part meshes beside it such as the
// built-in head's separate auricles). `origin` is FaceSpec::position; `spec` gives the
// widow's peak, the parting and the seed of the line's wobble.
Hairline derive_hairline(const FaceModel& model, const FrameMesh& rest_skin, const std::vector<FrameMesh>& rest_meshes,
                         const Vec3& origin, const GroomSpec& spec);

// Scalp strands on the rest skin at spec.scalp_density_per_cm2, appended to `out`;
// `grid` indexes rest_skin (anim/head/hair_strand.h).
void grow_scalp(const FrameMesh& rest_skin, const hair::SkinGrid& grid, const Hairline& line, const GroomSpec& spec,
                std::vector<HairGroom::Strand>* out);

// The linear RGB multiplier of the skin albedo under full hair of this melanin
// (materials.scalp_hair, Chiang et al.'s eumelanin / pheomelanin per fibre radius): the
// light that reaches the scalp passed through the hair, exp(−σa·d), over a grey floor of
// the hair's shadow. Dark brown (2.5, 0.5) ≈ (0.26, 0.18, 0.15), blond (0.3, 0.2) ≈
// (0.78, 0.66, 0.43), black (8, 0) ≈ 0.15.
Vec3 scalp_tint(double eumelanin, double pheomelanin);

// Per-vertex linear RGB multiplier of the skin albedo (3 floats per vertex): the scalp
// darkened where hair grows toward `tint` (scalp_tint), so gaps between strands show
// hair-coloured skin.
std::vector<float> scalp_albedo_scale(const FrameMesh& rest_skin, const Hairline& line, const Vec3& tint);

}  // namespace facefarm::anim
