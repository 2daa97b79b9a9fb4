#include "anim/rig/folds.h"

#include <algorithm>
#include <cmath>

#include "anim/model/bones.h"

namespace facefarm::anim {

namespace {

double smoothstep(double a, double b, double x) {
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Area-weighted vertex normals of a polygon cage (unit; zero for isolated vertices).
std::vector<Vec3> cage_normals(const CageMesh& cage) {
  std::vector<Vec3> n(cage.positions.size());
  std::size_t start = 0;
  for (std::size_t f = 0; f < cage.face_count(); ++f) {
    const int k = cage.face_sizes[f];
    Vec3 fn;
    const Vec3& p0 = cage.positions[cage.face_indices[start]];
    for (int i = 1; i + 1 < k; ++i)
      fn += cross(cage.positions[cage.face_indices[start + i]] - p0, cage.positions[cage.face_indices[start + i + 1]] - p0);
    for (int i = 0; i < k; ++i) n[cage.face_indices[start + i]] += fn;
    start += k;
  }
  for (auto& v : n)
    if (length(v) > 0) v = v / length(v);
  return n;
}

// A groove along the segment a -> b in the frontal (x, z) plane, at depth near the
// segment's own (y within `reach`): profile(s, t) with s = signed distance across
// (positive to `outside`), t = 0..1 along the segment.
template <class Profile>
std::vector<float> paint_segment(const CageMesh& skin, Vec3 a, Vec3 b, double outside_sign, double reach,
                                 const Profile& profile) {
  std::vector<float> d(skin.positions.size(), 0.0f);
  const double ax = b.x - a.x, az = b.z - a.z, len = std::hypot(ax, az);
  if (!(len > 1e-4)) return d;
  const double ux = ax / len, uz = az / len;
  for (std::size_t v = 0; v < skin.positions.size(); ++v) {
    const Vec3& p = skin.positions[v];
    const double t = ((p.x - a.x) * ux + (p.z - a.z) * uz) / len;
    if (t < -0.3 || t > 1.3) continue;
    const double yc = a.y + std::clamp(t, 0.0, 1.0) * (b.y - a.y);
    if (std::fabs(p.y - yc) > reach) continue;
    // Across: perpendicular (uz, -ux) oriented so that +s points to `outside_sign` in x.
    double s = (p.x - a.x) * uz - (p.z - a.z) * ux;
    if (uz * outside_sign < 0) s = -s;
    d[v] = static_cast<float>(profile(s, t));
  }
  return d;
}

}  // namespace

FoldSet paint_folds(const FaceModel& model, const ActionUnitTable& table) {
  FoldSet set;
  const CageMesh& skin = model.meshes.at(0);
  set.rest_normals = cage_normals(skin);
  const double ipd = model.reference_length_m;
  const auto L = [&](const char* name) { return model.landmarks[*bone_index(name)]; };
  const auto au_offset = [&](int au, const char* bone) {
    const ActionUnit* u = table.find(au);
    return u ? u->displacement[*bone_index(bone)] : Vec3{};
  };

  // Nasolabial folds: from beside the nose wing (0.27 IPD out, 0.17 IPD above the
  // upper lip) to 0.1 IPD outside and 0.06 below the lip corner; 1.2 mm deep at full
  // activation, the cheek bulging 1.0 mm just outside it. Driven by AU12 at the corner.
  for (int side : {+1, -1}) {
    const char* corner_name = side > 0 ? "lip.corner.l" : "lip.corner.r";
    const Vec3 corner = L(corner_name), upper = L("lip.upper");
    const Vec3 ala{side * 0.27 * ipd, upper.y + 0.05 * ipd, upper.z + 0.17 * ipd};
    const Vec3 end{corner.x + side * 0.10 * ipd, corner.y + 0.02 * ipd, corner.z - 0.06 * ipd};
    const auto profile = [&](double s, double t) {
      const double ends = smoothstep(-0.3, 0.05, t) * (1.0 - smoothstep(0.9, 1.3, t));
      const double groove = -0.0012 * std::exp(-(s * s) / (0.0022 * 0.0022));
      const double bulge = 0.0010 * std::exp(-((s - 0.0055) * (s - 0.0055)) / (0.0040 * 0.0040));
      return ends * (groove + bulge);
    };
    Fold f{side > 0 ? "nasolabial.l" : "nasolabial.r", paint_segment(skin, ala, end, side, 0.012, profile),
           *bone_index(corner_name), au_offset(12, corner_name)};
    if (length(f.au_offset) > 0) set.folds.push_back(std::move(f));
  }

  // Glabella: two vertical furrows 0.3 x the inner brows' half-distance off the
  // midline, from 4 mm below to 10 mm above the inner brow landmarks, 0.7 mm deep, the
  // procerus bunching 0.5 mm between them. Driven by AU4 at the inner brows.
  for (int side : {+1, -1}) {
    const char* brow_name = side > 0 ? "brow.inner.l" : "brow.inner.r";
    const Vec3 brow = L(brow_name);
    const double x = 0.3 * brow.x;
    const Vec3 a{x, brow.y - 0.002, brow.z - 0.004}, b{x, brow.y, brow.z + 0.010};
    const auto profile = [&](double s, double t) {
      const double ends = smoothstep(-0.3, 0.1, t) * (1.0 - smoothstep(0.8, 1.3, t));
      const double groove = -0.0007 * std::exp(-(s * s) / (0.0012 * 0.0012));
      const double bunch = 0.0005 * std::exp(-((s + std::fabs(x)) * (s + std::fabs(x))) / (0.0025 * 0.0025));
      return ends * (groove + 0.5 * bunch);  // each side paints half of the shared bunch
    };
    Fold f{side > 0 ? "glabella.l" : "glabella.r", paint_segment(skin, a, b, side, 0.010, profile),
           *bone_index(brow_name), au_offset(4, brow_name)};
    if (length(f.au_offset) > 0) set.folds.push_back(std::move(f));
  }
  return set;
}

double fold_activation(const Fold& fold, const BonePose& pose) {
  const double n2 = dot(fold.au_offset, fold.au_offset);
  if (!(n2 > 0)) return 0.0;
  return std::clamp(dot(pose.offset[fold.bone], fold.au_offset) / n2, 0.0, 1.0);
}

void apply_folds(const FoldSet& folds, const BonePose& pose, std::vector<Vec3>& skin) {
  for (const Fold& f : folds.folds) {
    const double a = fold_activation(f, pose);
    if (a <= 0) continue;
    for (std::size_t v = 0; v < skin.size() && v < f.depth_m.size(); ++v)
      if (f.depth_m[v] != 0.0f) skin[v] += folds.rest_normals[v] * (a * f.depth_m[v]);
  }
}

}  // namespace facefarm::anim
