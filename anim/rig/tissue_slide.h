#pragma once
// The soft tissue slides instead of turning over (issue 8, fear): the landmarks follow
// their bones exactly (skinning.h, landmarks_follow_bones), which for a lip corner pulled
// out and back by AU20 at full size solves its bone to about twice the corner's own
// motion, so the skin a few millimetres lateral of and below the corner moves more than
// the corner itself and is driven onto the still cheek: on the built-in head fear's
// 1E 2C 4C 5E 7B 16E 20E 25E 26B turned 99 level-2 triangles inside out (6 without the
// solve). After skinning, per frame, the skin's displacement is relaxed where the skin
// is squeezed: each free skin vertex moves towards the mean displacement of its edge
// neighbours by how much its corner triangles have shrunk (none at kSlideStart of their
// rest area or more, fully at kSlideFull or less, and fully when turned over), for
// kSlideSweeps Jacobi sweeps. The squeezed skin is carried along with the tissue that
// pushes it, as real skin slides over the fat below it. Landmark vertices, the upper
// lip, skin that the eye region's bones move more than the mouth's, and every vertex on a
// face that is not Skin (lips, mouth lining, eyes) are held, so the landmarks still move
// by their bones and unsqueezed skin is untouched. A corrective driven by the
// deformation, not a bone: head-independent, deterministic, linear in the cage's size.
#include <vector>

#include "anim/rig/face_model.h"
#include "anim/rig/rig.h"

namespace facefarm::anim {

// Corner-area ratios (deformed / rest, signed) where the slide starts and is complete.
inline constexpr double kSlideStart = 0.75, kSlideFull = 0.35;
inline constexpr int kSlideSweeps = 40;

struct TissueSlide {
  // The free vertices (skin cage indices), their edge neighbours (CSR into skin indices)
  // and their corner triangles (the two other corners of each face corner at v, CCW).
  std::vector<int> vertex;
  std::vector<int> neighbour_offsets, neighbours;
  std::vector<int> corner_offsets;
  std::vector<std::pair<int, int>> corners;
  // Per corner, its rest triangle's (unnormalised) normal and that normal's squared
  // length (0: degenerate, skipped): fixed by the rest cage, so painted once, not per sweep.
  std::vector<Vec3> corner_rest_normal;
  std::vector<double> corner_rest_norm2;
  bool empty() const { return vertex.empty(); }
};

// Painted on the rest skin (model.meshes[0]) with the rig's weights and seam sides.
// Empty without a skinned skin cage.
TissueSlide paint_tissue_slide(const FaceModel& model, const Rig& rig);

// Relaxes the skinned skin positions (metres, face frame) in place; `rest` = the rest cage
// the slide was painted on (its corner areas are painted; `rest` gives the displacements).
void apply_tissue_slide(const TissueSlide& slide, const std::vector<Vec3>& rest, std::vector<Vec3>& skin);

}  // namespace facefarm::anim
