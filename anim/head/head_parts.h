#pragma once
// Pieces of the built-in head besides the skin grid: mirror symmetrisation, UVs, and the
// separate eyeball, cornea and teeth meshes. Metres, face frame.
#include <vector>

#include "anim/rig/face_model.h"
#include "anim/head/head_shape.h"

namespace facefarm::anim {

// Index of each vertex's mirror partner (x -> -x) within `tolerance` metres; -1 where
// none. A vertex on the midline is its own partner.
std::vector<int> mirror_partners(const CageMesh& mesh, double tolerance);

// Makes the cage exactly symmetric: partners get mirrored average positions, midline
// vertices x = 0. Throws std::logic_error if a vertex has no partner (a builder bug).
void symmetrize(CageMesh& mesh);

// Face-varying cylindrical UVs about the vertical axis through `centre` (u wraps at the
// back of the head, v from the neck cut to the crown).
void add_cylindrical_uvs(CageMesh& mesh, const Vec3& centre);

// Appends eye.l, eye.r (sclera, iris, pupil), cornea.l, cornea.r (closed lenses over the
// irises), teeth.upper (Rigid) and teeth.lower (Jaw).
void add_eyes_and_teeth(const HeadShape& shape, FaceModel* model);

// Appends "garment" (Rigid): a closed crew-neck top over the shoulders and upper chest,
// its collar closing flat onto the neck above the neck's cut, so a bust is framed
// without the cut showing. Lofted from superellipse rings; widths follow the head's
// width (biacromial ~390 mm at the norm).
void add_garment(const HeadShape& shape, FaceModel* model);

// Appends "ears" (Rigid, part Skin): both auricles (anim/head/ear.h).
void add_ears(const HeadShape& shape, FaceModel* model);

}  // namespace facefarm::anim
