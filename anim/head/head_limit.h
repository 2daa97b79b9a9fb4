#pragma once
// Catmull-Clark evaluation of a CageMesh with OpenSubdiv Far, for the head builder
// (landmarks on the limit surface), its tests and previews. Metres, the cage's space.
#include <vector>

#include "anim/rig/face_model.h"
#include "anim/core/vec3.h"

namespace facefarm::anim {

// Limit-surface position of every cage vertex (creases honoured), same indexing.
std::vector<Vec3> cage_limit_positions(const CageMesh& cage);

// Uniform Catmull-Clark refinement to `level`, vertices pushed to the limit surface:
// quads (4 indices each) into `positions`, with the part of the cage face each came from.
struct RefinedMesh {
  std::vector<Vec3> positions;
  std::vector<int> quads;
  std::vector<SurfacePart> parts;
};
RefinedMesh refine_to_limit(const CageMesh& cage, int level);

}  // namespace facefarm::anim
