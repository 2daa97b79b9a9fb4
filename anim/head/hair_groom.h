#pragma once
// Eyebrows, eyelashes and (hair.scalp) short scalp hair grown on the skin. Roots are placed once per shot on the
// neutral pose's subdivided skin (a triangle and barycentric weights), from the face's
// landmarks (brows: brow.inner → brow.outer) and lid margins (the built-in head's
// eye.*.margin.* vertex sets; imported heads: the skin ring nearest the eyeball in front
// of it). Each strand is a cubic Bézier stored in its root's local frame (normal, and a
// tangent carried by the root triangle's edges), so every frame rebuilds it on the
// deformed skin: the root stays on the surface and the strand turns with it (brows
// follow AU1/2/4, lashes the lids). Units: metres, world space (the face frame placed at
// FaceSpec::position). No renderer code here: the output is CurveSets.
#include <cstdint>
#include <memory>
#include <vector>

#include "anim/core/vec3.h"
#include "anim/rig/frame_mesh.h"

namespace facefarm::anim {

struct FaceModel;
struct Hairline;

// The scene's [hair] section.
struct GroomSpec {
  bool enabled = false;
  bool brows = true, lashes = true;
  double brow_density_per_cm2 = 120;    // roots per cm² of the brow band
  double brow_length_mm = 8.0;          // mean strand length
  double brow_thickness_mm = 0.08;      // root diameter (tips taper to 30 %)
  int lash_count = 160;                 // upper lid, per eye (the lower lid gets 40 %)
  double lash_length_mm = 9.0;          // longest upper lash (lower: 55 %)
  double lash_thickness_mm = 0.12;      // root diameter (tips taper to 30 %)
  bool scalp = false;                   // short scalp hair (anim/head/scalp_groom.h)
  double scalp_density_per_cm2 = 80;    // strands per cm² (each stands for ~2 hairs)
  double scalp_length_mm = 25;          // on top; the sides and nape 30 % of it (≥ 4 mm)
  double scalp_thickness_mm = 0.1;      // root diameter (tips taper to 50 %)
  double scalp_widows_peak_mm = 0;      // the front hairline's dip at the midline (0: none)
  double scalp_clump_radius_mm = 3;     // strands gather in clumps about this radius (0: none)
  double scalp_clump_tightness = 0.5;   // 0..1: how far a tip moves toward its clump's guide tip
  int scalp_parting = 0;                // side parting: +1 the head's left (+X), −1 its right, 0 none
  // The scalp hair's melanin (materials.scalp_hair, copied by the scene parser): the
  // scalp's tint under the hair follows it.
  double scalp_eumelanin = 2.5, scalp_pheomelanin = 0.5;
  std::uint64_t seed = 1;               // placement jitter
};

// One eye's lid margins, each a polyline from the medial to the lateral canthus (world
// metres): the built-in head's named cage rows eye.{l,r}.margin.{upper,lower}; on a head
// without them (imported meshes) the rim of the eye's aperture on the rest skin, nearest
// the gaze axis per azimuth on or just over the globe. Empty when neither exists.
struct LidMargins {
  std::vector<Vec3> upper, lower;
  bool on_globe = false;  // derived: the rim where the lid rests on the eye (posterior edge)
};
LidMargins lid_margins(const FaceModel& model, const FrameMesh& rest_skin, const Vec3& origin, bool left_eye);

class HairGroom {
 public:
  // rest_skin: the skin mesh (FrameGeometry::meshes[0]) of the neutral pose, world
  // space; every later skin passed to strands() must have its topology. `origin` is
  // FaceSpec::position (the model's face frame → world). `rest_meshes`: every mesh of the
  // neutral pose (the scalp's hairline looks for the ears there too).
  HairGroom(const FaceModel& model, const FrameMesh& rest_skin, const Vec3& origin, const GroomSpec& spec,
            const std::vector<FrameMesh>& rest_meshes = {});
  ~HairGroom();

  // The strands on a deformed skin of the rest skin's topology: one CurveSet per kind.
  std::vector<CurveSet> strands(const FrameMesh& skin) const;
  // Root of strand i (in strands()' order: brows, lashes, scalp) on `skin`, world metres.
  Vec3 root(const FrameMesh& skin, std::size_t i) const;
  std::size_t strand_count() const { return strands_.size(); }
  std::size_t brow_count() const { return brow_count_; }
  std::size_t scalp_count() const { return scalp_count_; }
  // The scalp's hairline (hair.scalp); null when the groom grows no scalp hair.
  const Hairline* hairline() const { return hairline_.get(); }

  struct Strand {
    std::uint32_t triangle = 0;
    double w1 = 0, w2 = 0;        // barycentric weights of the triangle's 2nd and 3rd vertex
    double edge_a = 0, edge_b = 0;  // rest tangent = a·(p1 − p0) + b·(p2 − p0), in the plane
    Vec3 local[3];                // control points 1..3 − root in (tangent, bitangent, normal)
    float radius[4] = {};
    SurfacePart part = SurfacePart::Eyebrow;
  };

 private:
  std::vector<Strand> strands_;
  std::size_t brow_count_ = 0, scalp_count_ = 0;
  std::shared_ptr<const Hairline> hairline_;
};

}  // namespace facefarm::anim
