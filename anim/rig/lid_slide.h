#pragma once
// Lids slide on the globe (issue 8, defect 3): the lid bones translate, but the lids
// lie on a round eyeball, so a translated lid sinks into the cornea (lower lid pushed up
// by the cheek) or lifts off the globe (upper lid raised). After skinning, each lid
// vertex is put back at its rest distance from its eye's centre (never less than the
// globe's radius + 0.2 mm), fading out towards the orbit rim: the lid moves over the
// globe as if rotated about the eye centre.
#include <vector>

#include "anim/rig/face_model.h"

namespace facefarm::anim {

struct LidSlide {
  struct Eye {
    Vec3 centre;          // metres, face frame
    double radius = 0;    // globe radius from its sclera (or whole eye cage), metres
  };
  Eye eyes[2];
  std::vector<int> vertex;          // skin-cage vertices that slide
  std::vector<int> eye;             // 0 left, 1 right, per entry of `vertex`
  std::vector<float> weight;        // 1 on the lid, fading to 0 at the globe radius + 5 mm
  std::vector<double> rest_radius;  // metres from the eye centre at rest
};

// From model.meshes[0] and the eye cages; empty when the head has no eye parts.
LidSlide paint_lid_slide(const FaceModel& model);

// Corrects the skinned skin positions (metres) of model.meshes[0] in place.
void apply_lid_slide(const LidSlide& slide, std::vector<Vec3>& skin);

// The limit surface of a cage is not the cage: Catmull-Clark pulls a lid lining that
// hugs the globe inward, by up to ~1 mm. The refined skin vertices in front of an eye
// (rest limit positions in front of its centre, within 20 mm of the globe) are pushed out to the globe's radius
// + 0.1 mm after refinement, where they are inside. Positions: xyz floats, metres, face frame.
std::vector<int> globe_clearance_candidates(const LidSlide& slide, const std::vector<float>& rest_limit);
void apply_globe_clearance(const LidSlide& slide, const std::vector<int>& candidates, std::vector<float>& limit);

// Globe radius of one eye: median distance of the eye cages' sclera vertices (all eye
// vertices without a sclera) from `centre`, within 20 mm of it; 0 when none.
double globe_radius(const FaceModel& model, const Vec3& centre);

}  // namespace facefarm::anim
