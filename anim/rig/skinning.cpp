#include "anim/rig/skinning.h"

#include <algorithm>
#include <cmath>

namespace facefarm::anim {

JawTransform jaw_transform(const FaceModel& model, const BonePose& pose, const SkinningOptions& options) {
  const int jaw = *bone_index("jaw");
  const Vec3 delta = pose.offset[jaw] * model.reference_length_m;
  JawTransform t;
  t.identity = delta == Vec3{};
  if (!options.jaw_hinge) {
    t.translation = delta;
    return t;
  }
  // Hinge: the smallest rotation about the condyle axis that lowers (raises) the chin
  // landmark by the offset's Z, as the paper's jaw bone does; the arc then decides the
  // chin's depth (the offset's Y is not used) and the lateral X stays a translation.
  t.pivot = options.condyle_set ? options.condyle : Vec3{0, 1.0, -0.4} * model.reference_length_m;
  const Vec3 a = model.landmarks[jaw] - t.pivot;
  const double r = std::hypot(a.y, a.z);
  // Rotated z = a.y sin(angle) + a.z cos(angle) = r cos(angle - psi).
  const double psi = std::atan2(a.y, a.z);
  const double c = std::acos(std::clamp((a.z + delta.z) / std::max(r, 1e-12), -1.0, 1.0));
  auto wrap = [](double x) { return std::remainder(x, 2 * M_PI); };
  const double a1 = wrap(psi + c), a2 = wrap(psi - c);
  const double angle = std::abs(a1) < std::abs(a2) ? a1 : a2;
  t.cos_a = std::cos(angle);
  t.sin_a = std::sin(angle);
  t.translation = {delta.x, 0, 0};
  return t;
}

void skin_mesh(const FaceModel& model, const Rig& rig, int m, const BonePose& pose,
               const SkinningOptions& options, std::vector<Vec3>& out) {
  const CageMesh& mesh = model.meshes[m];
  const std::size_t n = mesh.positions.size();
  out.resize(n);
  const int jaw = *bone_index("jaw");
  std::array<Vec3, kBoneCount> delta;
  for (int b = 0; b < kBoneCount; ++b) delta[b] = pose.offset[b] * model.reference_length_m;
  const JawTransform jt = jaw_transform(model, pose, options);
  switch (mesh.motion) {
    case CageMesh::Motion::Rigid:
      out = mesh.positions;
      return;
    case CageMesh::Motion::Jaw:
      for (std::size_t v = 0; v < n; ++v) out[v] = jt.apply(mesh.positions[v]);
      return;
    case CageMesh::Motion::Skinned:
    case CageMesh::Motion::JawBlend: {
      const std::vector<float>& w = rig.weights(m);
      for (std::size_t v = 0; v < n; ++v) {
        const Vec3& p = mesh.positions[v];
        const float* wv = &w[v * kBoneCount];
        Vec3 d;
        for (int b = 0; b < kBoneCount; ++b)
          if (wv[b] != 0.f && b != jaw) d += delta[b] * wv[b];
        // The jaw's share: its translation, or the hinge's displacement of this point.
        if (wv[jaw] != 0.f) d += (options.jaw_hinge ? jt.apply(p) - p : delta[jaw]) * wv[jaw];
        out[v] = p + d;
      }
      return;
    }
  }
}

}  // namespace facefarm::anim
