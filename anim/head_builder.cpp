// PLACEHOLDER until issue 4's head lands: an ellipsoidal quad-sphere with the 21
// landmarks projected onto it, so the rest of the pipeline has a closed cage to use.
#include "anim/head_builder.h"

#include <cmath>
#include <map>

namespace facefarm::anim {

FaceModel build_default_head(const IdentitySpec& id) {
  FaceModel model;
  CageMesh skin;
  skin.name = "skin";
  const int n = 8;
  const Vec3 radii{0.075 * id.face_width, 0.095, 0.11 * id.face_height};
  std::map<std::tuple<long, long, long>, int> index;
  auto vertex = [&](Vec3 c) {
    const auto key = std::make_tuple(std::lround(c.x * 1e6), std::lround(c.y * 1e6), std::lround(c.z * 1e6));
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const Vec3 d = normalize(c);
    skin.positions.push_back({d.x * radii.x, d.y * radii.y, d.z * radii.z});
    return index[key] = static_cast<int>(skin.positions.size()) - 1;
  };
  // Six cube faces, each n x n quads, outward orientation.
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          auto corner = [&](int a, int b) {
            Vec3 c;
            c[axis] = sign;
            c[(axis + 1) % 3] = -1 + 2.0 * a / n;
            c[(axis + 2) % 3] = -1 + 2.0 * b / n;
            return vertex(c);
          };
          int q[4] = {corner(i, j), corner(i + 1, j), corner(i + 1, j + 1), corner(i, j + 1)};
          if (sign < 0) std::swap(q[1], q[3]);
          skin.face_sizes.push_back(4);
          skin.face_indices.insert(skin.face_indices.end(), q, q + 4);
          skin.face_parts.push_back(SurfacePart::Skin);
        }
      }
    }
  }
  model.meshes.push_back(std::move(skin));
  // Rough landmark directions (x lateral, z up), projected onto the ellipsoid front.
  const std::map<std::string, std::pair<double, double>> dirs = {
      {"brow.inner.l", {0.015, 0.035}}, {"brow.inner.r", {-0.015, 0.035}},
      {"brow.outer.l", {0.045, 0.035}}, {"brow.outer.r", {-0.045, 0.035}},
      {"upperlid.l", {0.032, 0.008}},   {"upperlid.r", {-0.032, 0.008}},
      {"lowerlid.l", {0.032, -0.008}},  {"lowerlid.r", {-0.032, -0.008}},
      {"cheek1.l", {0.045, -0.025}},    {"cheek1.r", {-0.045, -0.025}},
      {"cheek2.l", {0.040, -0.055}},    {"cheek2.r", {-0.040, -0.055}},
      {"lip.corner.l", {0.025, -0.070}}, {"lip.corner.r", {-0.025, -0.070}},
      {"lip.upper.l", {0.010, -0.063}}, {"lip.upper", {0.0, -0.062}},
      {"lip.upper.r", {-0.010, -0.063}}, {"lip.bottom.l", {0.010, -0.077}},
      {"lip.bottom", {0.0, -0.078}},    {"lip.bottom.r", {-0.010, -0.077}},
      {"jaw", {0.0, -0.100}}};
  for (const auto& [name, xz] : dirs) {
    const double x = xz.first / radii.x, z = xz.second / radii.z;
    const double y = -std::sqrt(std::max(0.0, 1 - x * x - z * z));
    model.landmarks[*bone_index(name)] = {x * radii.x, y * radii.y, z * radii.z};
  }
  model.reference_length_m = 0.063;
  model.eye_centre_l = {0.0315, -0.07, 0};
  model.eye_centre_r = {-0.0315, -0.07, 0};
  return model;
}

}  // namespace facefarm::anim
