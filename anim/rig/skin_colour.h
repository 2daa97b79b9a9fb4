#pragma once
// The skin's colour variation made by code: a per-vertex RGB multiplier of the skin
// material's base colour, from the face's landmarks in its rest pose (face frame,
// metres, distances in inter-pupillary units so imported heads get the same map):
// redder cheeks, nose tip and the skin round the lips, a paler forehead, and an optional
// bluish-grey beard shadow on the upper lip, chin and jaw. The map is computed once per
// shot on the cage and refined with the surface, so it moves with the skin.
#include <array>
#include <vector>

#include "anim/rig/face_model.h"

namespace facefarm::anim {

struct SkinColourOptions {
  double variation = 1.0;     // strength of the regional colour variation, 0 = off
  double beard_shadow = 0.0;  // 0 = none, 1 = a dark five-o'clock shadow
};

// The sites the map is built around (rest pose, metres).
struct SkinColourSites {
  Vec3 cheek_l, cheek_r, nose_tip, mouth, brow;  // brow: midpoint of the inner brows
  double chin_z = 0;                            // the jaw landmark's height
  double unit = 0.063;                          // inter-pupillary distance
};

// Sites from the model's landmarks; the nose tip is the most anterior skin vertex of
// mesh 0 between the eyes and the mouth, near the midline.
SkinColourSites skin_colour_sites(const FaceModel& model);

// Multiplier at a rest position (1 = base colour), each channel in [0.5, 1.15].
std::array<float, 3> skin_colour_at(const SkinColourSites& sites, const Vec3& p, const SkinColourOptions& options);

// Per-vertex multipliers of cage mesh 0 (RGB interleaved); vertices that only touch
// non-skin faces (eyes, mouth interior, teeth) stay 1. Empty when the options are all 0.
std::vector<float> skin_colour_of_cage(const FaceModel& model, const SkinColourOptions& options);

}  // namespace facefarm::anim
