#pragma once
// The ICT-FaceKit head's skin as level-2 limit-surface triangles, aligned to the built-in
// head's frame at the eyes: the eyeball centres' midpoint to the origin, scaled so the
// inter-pupillary distance is the built-in's 63 mm (metres, face frame). The reference
// the built-in head's shape tests measure against (a real head, scanned).
#include <vector>

#include "anim/rig/face_pipeline.h"
#include "tests/head/head_sections.h"
#include "tests/rig/rig_test_util.h"

namespace facefarm::anim::test {

inline std::vector<Tri> ict_skin_triangles() {
  FacePipeline p(facefarm::test::ict_face_spec(0), {});
  const FaceModel& model = p.model();
  const Vec3 mid = (model.eye_centre_l + model.eye_centre_r) * 0.5;
  const double scale = 0.063 / length(model.eye_centre_l - model.eye_centre_r);
  std::vector<Tri> all;
  for (const auto& c : model.meshes) {
    if (c.name != "skin") continue;
    const auto t = limit_triangles(c, 2, mid * -1.0, scale);
    all.insert(all.end(), t.begin(), t.end());
  }
  return all;
}

}  // namespace facefarm::anim::test
