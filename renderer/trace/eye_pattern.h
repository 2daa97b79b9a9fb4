#pragma once
// Procedural eye detail made by code: the iris's radial pattern (fibres, collarette,
// crypts, a dark limbal ring) and the sclera's faint veins, as albedo multipliers of the
// material's colour, evaluated in each eye's own frame so they turn with the eye. The
// frames are found from the meshes' parts (pupil, iris, sclera), so imported heads get
// them too. World space, metres.
#include <vector>

#include "anim/rig/frame_mesh.h"
#include "renderer/core/math.h"

namespace facefarm {

enum class EyePattern { None, Iris, Sclera };

struct EyeFrame {
  Vec3f centre;           // eyeball centre
  Vec3f axis;             // optical axis, unit, out of the eye (centre -> pupil)
  Vec3f up;               // unit, perpendicular to axis (world +Z projected)
  float iris_radius = 0;  // limbus radius about the axis, metres
  float globe_radius = 0; // mean sclera distance from the centre, metres
};

// One frame per eye (at most two: split at the mean x of the pupil vertices), from the
// pupil (or iris) vertices' centroid and the centre of the sclera vertices' bounding box.
// Empty when the geometry has no pupil/iris triangles.
std::vector<EyeFrame> find_eye_frames(const anim::FrameGeometry& geometry);

// Albedo of the iris at `p` (world) in `eye`: `base` times the pattern; never above 1
// per channel and never below 0.25 × base (no black iris).
Rgbf iris_albedo(const Rgbf& base, const EyeFrame& eye, const Vec3f& p);
// The pattern on its own: radial position r (0 = axis, 1 = limbus), angle in radians.
float iris_pattern(float r, float angle);

// Albedo of the sclera at `p`: `base` with faint reddish veins, denser away from the
// cornea (towards the canthi).
Rgbf sclera_albedo(const Rgbf& base, const EyeFrame& eye, const Vec3f& p);
// Vein strength in [0, 1] at angle theta from the optical axis (radians), azimuth phi.
float sclera_veins(float theta, float phi, float limbus_theta);

// The eye frame nearest `p` (by distance to the centre); null when there is none.
const EyeFrame* nearest_eye(const std::vector<EyeFrame>& eyes, const Vec3f& p);

}  // namespace facefarm
