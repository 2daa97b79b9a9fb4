#pragma once
// AU-driven folds: the skin creases that carry an expression and that 21 translating
// bones cannot make, as displacement of the skin cage along its rest normals (the way
// production rigs drive wrinkle maps by AU activation), refined with the surface so the
// limit normals shade them:
// - the nasolabial fold (AU12 lip corner puller, AU10 upper lip raiser, AU9 via the
//   cheek): a groove from beside the nose wing to beside the lip corner with the cheek
//   bulging over it;
// - the glabella (AU4 brow lowerer): two vertical furrows between the inner brows with
//   the procerus bunching between them.
// Each fold's activation is its AU's activation recovered from the pose: the key bone's
// offset projected on that AU's own displacement of the bone in the AU table (0..1).
#include <vector>

#include "anim/model/facs.h"
#include "anim/model/timeline.h"
#include "anim/rig/face_model.h"

namespace facefarm::anim {

// One fold painted on the rest skin cage: per-vertex displacement (metres, along the
// rest normal: negative = into the face) at full activation, and what activates it.
struct Fold {
  std::string name;               // "nasolabial.l", "glabella", ...
  std::vector<float> depth_m;     // per skin-cage vertex; 0 outside the fold
  int bone = -1;                  // key bone whose offset activates the fold
  Vec3 au_offset;                 // that bone's displacement at full AU intensity, face units
};

struct FoldSet {
  std::vector<Fold> folds;
  std::vector<Vec3> rest_normals;  // unit, per skin-cage vertex
};

// Paints the folds on model.meshes[0] from its landmarks; `table` gives the AUs' own
// displacements (AU12, AU10 and AU4). Folds whose AU is missing are left out.
FoldSet paint_folds(const FaceModel& model, const ActionUnitTable& table);

// A fold's activation 0..1 in `pose`.
double fold_activation(const Fold& fold, const BonePose& pose);

// Adds every fold's displacement at its activation to the skinned skin positions
// (metres; `skin` holds model.meshes[0] deformed).
void apply_folds(const FoldSet& folds, const BonePose& pose, std::vector<Vec3>& skin);

}  // namespace facefarm::anim
