#pragma once
// The raised upper lip rolls outward (issue 8, disgust): in the ICT light-stage scans,
// under each lip raiser (AU9 noseSneer, AU10 mouthShrugUpper, AU11 mouthUpperUp) the
// upper lip turns about its labrale: the lip's lower edge over the teeth comes forward
// against the labrale (3.8-5.4 degrees at the midline at E, 9.6 for AU9 + AU10) and the
// red's front-view height grows 5-17 %. Translating bones lift the built-in head's lip as
// a block (or tip it back), so the full red stays a rim round an oval opening. After
// skinning, per frame, the lip below the labrale line is turned about that line (its
// posed position) by an angle that grows with the lip's rise at that lateral position:
// the rotation the scan's lip shows per millimetre of rise, less what the bones already
// turned. The rise that counts is the raisers' (the upper lip rising and leaving the lower
// lip: min(upper rise, upper rise - lower rise)): a smile lifts both lips together (AU12
// raises lip.bottom more than lip.upper), a jaw drop lowers the upper lip, and neither
// rolls it. Driven by the lips' motion, not a bone. On by default (FaceSpec::lip_roll,
// scene key face.lip_roll).
#include <array>
#include <vector>

#include "anim/rig/face_model.h"
#include "anim/rig/rig.h"

namespace facefarm::anim {

struct LipRoll {
  // The skin vertices at the three upper-lip landmarks (lip.upper.r, lip.upper,
  // lip.upper.l): the pivot line, whose vertical motion is the lip's rise; each one's
  // red edge vertex below it (the lip's lowest upper-lip vertex in its column), whose
  // angle to the landmark is the lip's roll; their rest X (metres, face frame), increasing.
  std::array<int, 3> lip_vertex{}, edge_vertex{};
  // The lower-lip landmarks' vertices (lip.bottom.r, lip.bottom, lip.bottom.l), whose rise
  // tells a raised upper lip from a lifted mouth.
  std::array<int, 3> lower_vertex{};
  std::array<double, 3> lip_x{};
  // The turned skin vertices and how much of the turn each takes (0..1]: 1 below the
  // labrale line, fading above it, behind the lip's body and toward the corners.
  std::vector<int> vertex;
  std::vector<float> weight;
  // Eversion per metre of lip rise (radians / m).
  double roll_per_rise = 0;
  bool empty() const { return vertex.empty(); }
};

// Painted on the rest skin (model.meshes[0]); empty without a skin cage or mouth.
LipRoll paint_lip_roll(const FaceModel& model, const Rig& rig);

// Turns the skinned skin positions (metres, face frame) in place; `rest` = the rest cage.
void apply_lip_roll(const LipRoll& roll, const std::vector<Vec3>& rest, std::vector<Vec3>& skin);

}  // namespace facefarm::anim
