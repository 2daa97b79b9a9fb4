#pragma once
// The nose base rises with the upper lip (issue 8, rig defect list item "philtrum"): AU9,
// AU10 and AU11 raise the upper lip by 6-8 mm each, and disgust/anger sum two of them
// (13.5 mm on the ICT head), while no bone carries the nose base 11 mm above the lip:
// the lip bones' falloff crushed the philtrum against the nose and folded it over. In
// the ICT light-stage scans the subnasale rises with the upper lip's midline by 65 %
// (AU9 noseSneer), 54 % (AU10 mouthShrugUpper) and 52 % (AU11 mouthUpperUp), the alar
// base by 47-100 %, the nose tip by 0 (AU10, AU11). So after skinning, per frame, the
// vertical rise of the skin between the upper-lip landmark and the nose tip is replaced
// by a profile of the upper lip's rise at its lateral position: 1 at the lip landmark's
// height, kNoseBaseShare at the subnasale, fading to 0 over twice the subnasale-to-tip
// height above it (the tip rises by about half the share), blended
// out away from the midline beyond the alar base. (The lip bones' summed weights stay at
// 1 for 5 mm above the landmark and then fall 13 mm over the next 10: steeper than 1, so
// raising only what rose too little still folded the philtrum.) A corrective driven by
// the lip's motion, not a bone: it does nothing until the upper lip rises 0.06 face
// units. On by default (FaceSpec::nose_carry, scene key face.nose_carry).
#include <array>
#include <vector>

#include "anim/rig/face_model.h"
#include "anim/rig/rig.h"

namespace facefarm::anim {

struct NoseCarry {
  // The skin vertices at the three upper-lip landmarks (lip.upper.r, lip.upper,
  // lip.upper.l), whose vertical motion is the lip's rise, and their rest X (metres,
  // face frame), increasing.
  std::array<int, 3> lip_vertex{};
  std::array<double, 3> lip_x{};
  // The carried skin vertices, their share (0..1] of the lip's rise in the profile, and
  // how much of their skinned rise the profile replaces (0..1].
  std::vector<int> vertex;
  std::vector<float> share, blend;
  // Heights above the lip.upper landmark (metres) found on the rest skin's midline profile.
  double subnasale_height = 0, nose_tip_height = 0;
  // The lip rise (metres) from which the profile is phased in, and where it is complete.
  double start_rise = 0, full_rise = 0;
  bool empty() const { return vertex.empty(); }
};

// Painted on the rest skin (model.meshes[0]); empty without a skin cage.
NoseCarry paint_nose_carry(const FaceModel& model, const Rig& rig);

// Raises the skinned skin positions (metres, face frame) in place; `rest` = the rest cage.
void apply_nose_carry(const NoseCarry& carry, const std::vector<Vec3>& rest, std::vector<Vec3>& skin);

}  // namespace facefarm::anim
