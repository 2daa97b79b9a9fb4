#pragma once
// The built-in head's auricles: a closed cartilage shell with the helix, scapha,
// antihelix and its crura round the triangular fossa, a deep concha split by the crus
// of the helix, tragus, antitragus, intertragic notch and a thick lobule. Metres, face
// frame (+X subject's left, -Y out of the face, +Z up).
#include "anim/rig/face_model.h"
#include "anim/head/head_shape.h"

namespace facefarm::anim {

// The left ear's own frame: `origin` is the concha's centre on the ear plane (the
// plane of the scapha), `back` and `up` span that plane (up = the long axis, leaning
// back from vertical), `lateral` is its outward normal. Unit vectors, metres.
struct EarFrame {
  Vec3 origin, back, up, lateral;
};

// The frame the left ear is built in; its origin sits on the side of the head found by
// bisecting head_field, so identity parameters (head width) move the ear with the skull.
EarFrame left_ear_frame(const HeadShape& shape);

// "ears" (Rigid, part Skin): both auricles as one cage (left, then its mirror image),
// each closed, outward wound and manifold, its front edge and the concha's back wall
// sunk into the side of the head.
CageMesh build_ears(const HeadShape& shape);

}  // namespace facefarm::anim
