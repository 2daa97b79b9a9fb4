#pragma once
// The anatomical numbers of the built-in head and its analytic surface field.
// Metres, face frame (+X subject's left, -Y out of the face, +Z up), origin midway
// between the eyeball centres. Values are adult norms (Farkas 1994, Farkas et al. 2005),
// scaled by the IdentitySpec factors (1.0 = the norm).
#include "anim/rig/face_spec.h"
#include "anim/core/vec3.h"

namespace facefarm::anim {

struct HeadShape {
  // Eyes: eyeball centre (left; right is mirrored), sclera radius, lid margins.
  double eye_x = 0.0315;          // half the inter-pupillary distance (63 mm)
  double eye_radius = 0.012;      // 24 mm globe
  double iris_radius = 0.0059;
  double pupil_radius = 0.0019;
  double cornea_radius = 0.0078;  // radius of curvature of the corneal cap
  double en_x = 0.016;            // endocanthion (en-en 32 mm)
  double ex_x = 0.045;            // exocanthion (ex-ex 90 mm)
  double en_z = 0.0, ex_z = 0.002;
  double en_y = -0.0065, ex_y = -0.0015;
  // Upper margin over the pupil: its visible edge covers the top ~1.5 mm of the iris
  // (FACS neutral; at 4.6 mm it covered 0.9 mm and the rest face stared, issue 8).
  double upper_lid_z = 0.0040;
  double lower_lid_z = -0.0056;   // lower margin, near the lower limbus
  // Head and face.
  double head_half_width = 0.0745;   // eu-eu 149 mm (the cranium; ears excluded)
  double face_width = 1.0;           // lateral scale of the face skeleton
  double face_height = 1.0;          // vertical scale below the nasion
  double jaw_width = 1.0;
  double brow_ridge = 1.0;
  double nasion_z = 0.010;           // n sits ~10 mm above the pupils
  // Nose: al-al 35 mm, n-sn 53 mm, tip protrusion sn-prn ~20 mm.
  double nose_length = 1.0;
  double nose_width = 1.0;
  double alar_half_width = 0.0165;
  // Mouth: ch-ch 50 mm; stomion ~22 mm under subnasale; lips' fullness.
  double mouth_half_width = 0.025;
  double stomion_y = -0.0335;
  double stomion_z = -0.066;
  double arch_depth = 0.0125;        // how far the corners sit behind the stomion
  double lip_fullness = 1.0;
  // Chin: gnathion at n-gn = 120 mm under the nasion.
  double gnathion_z = -0.1135;

  // Neck: an elliptic cylinder (circumference ~375 mm, deeper than wide as the ICT
  // scan's) whose axis leans forward 15 deg (its top ahead of its base), through
  // neck_axis_y at z = -0.13 (the ICT-FaceKit neck aligned at the eyes); the garment's
  // collar follows it.
  double neck_half_width = 0.056;
  double neck_half_depth = 0.066;
  double neck_axis_y = 0.082;        // axis depth 130 mm below the eyes
  double neck_lean = 0.268;          // tan(15 deg): axis depth gained per metre of drop

  // The point the cage is projected from (rays from it meet the surface once).
  Vec3 ray_origin{0, 0.090, -0.005};
};

HeadShape make_head_shape(const IdentitySpec& identity);

// Signed field of the skin's outer surface: < 0 inside the head, roughly metres.
double head_field(const HeadShape& shape, const Vec3& p);

// Depth (y, metres) of the neck's axis at height z (metres, face frame).
inline double neck_axis_y_at(const HeadShape& s, double z) { return s.neck_axis_y + (-0.13 - z) * s.neck_lean; }

// Mouth seam (lips closed) at lateral parameter u in [-1, 1] (u = x / half width).
Vec3 mouth_seam_point(const HeadShape& shape, double u);

// Centre of the nasal tip lobule (a sphere of radius ~9 mm in the field).
Vec3 nose_tip_centre(const HeadShape& shape);

}  // namespace facefarm::anim
