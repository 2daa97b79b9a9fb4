#pragma once
// The mouth opening of a skin cage (issue 8, rig defect 2): the loop of cage edges where
// the lips meet the mouth interior (an edge between a MouthInterior face and any other),
// split at its two lateral ends into the upper and the lower lip's inner edge. The rig
// splits the lips by which edge is nearer over the surface, and fades the lip barrier
// out towards the two ends, where the lips of a scanned head are one surface for the
// last millimetres before the corners.
#include <array>
#include <vector>

#include "anim/rig/face_model.h"
#include "anim/rig/rig.h"

namespace facefarm::anim {

struct MouthOpening {
  std::vector<int> upper, lower;  // cage vertices of each lip's inner edge, both ends included
  double end_r_x = 0, end_l_x = 0;  // x of the right (-X) and left (+X) ends, metres, face frame
  bool found() const { return !upper.empty() && !lower.empty(); }
};

// The loop nearest the midpoint of the lip.upper and lip.bottom landmarks that spans the
// midline; not found() when the cage has no MouthInterior faces around the mouth.
MouthOpening find_mouth_opening(const FaceModel& model, const CageMesh& skin);

// Strength of the lip barrier at lateral position x (metres, face frame), in [0, 1]:
// 1 over the opening's middle, falling smoothly to 0 over the last kLipBarrierFade of
// its half-width before each end, 0 beyond the ends. 1 everywhere when not found().
inline constexpr double kLipBarrierFade = 0.45;
// The upper-lip bones reach the opening's upper edge through the lip (rig.cpp), except over
// this much (metres) before each end, where the lips join.
inline constexpr double kUpperLipSeedCornerGap = 0.003;
double lip_barrier_strength(const MouthOpening& opening, double x);

// The lip bones' weights over the mouth interior (vertices on MouthInterior faces only),
// relaxed towards the mean of their neighbours in kMouthInteriorSweeps Jacobi sweeps, the
// lips and skin held fixed: the lining behind each corner then follows the corner
// instead of folding under it when a smile pulls the corner back. A bone's forbidden
// seam side (forbidden[bone]) is neither changed nor averaged in; `skip_bone` (the jaw,
// whose interior field is its mandible tissue) is left alone; vertices with held[v] keep
// their upper-lip bones' weights (bones barred from the lower lip) and count as fixed
// neighbours for them (gums on the skull).
inline constexpr int kMouthInteriorSweeps = 200;
void relax_mouth_interior_weights(const CageMesh& skin, const MeshGraph& graph, const std::vector<SeamSide>& sides,
                                  const std::array<SeamSide, kBoneCount>& forbidden, int skip_bone,
                                  const std::vector<char>& held, std::vector<float>& w);

}  // namespace facefarm::anim
