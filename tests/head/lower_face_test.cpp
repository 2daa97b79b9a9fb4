// The built-in head's lower face (anim/head/head_field): the mentum, the mandible capsule
// and the face ellipsoid meet in a smooth surface, not a crease running from the mouth
// corner to the jaw line (issue 11). Measured on the skin's level-3 limit surface, the
// surface a render shows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "anim/head/head_builder.h"
#include "anim/head/head_limit.h"
#include "tests/head/head_measure.h"

namespace facefarm::anim {
namespace {

// The front-most (min y) point of the limit surface's section by the plane x = x0, per
// 0.5 mm of height, between z_lo and z_hi (metres): the profile a side light shades.
std::map<int, double> front_profile(const RefinedMesh& m, double x0, double z_lo, double z_hi) {
  std::map<int, double> front;
  auto add = [&](const Vec3& a, const Vec3& b) {
    if ((a.x - x0) * (b.x - x0) > 0 || a.x == b.x) return;
    const double t = (x0 - a.x) / (b.x - a.x);
    const Vec3 p = a + (b - a) * t;
    if (p.z < z_lo || p.z > z_hi || p.y > 0.03) return;
    const int bin = static_cast<int>(std::floor(p.z / 0.0005));
    auto it = front.find(bin);
    if (it == front.end() || p.y < it->second) front[bin] = p.y;
  };
  for (std::size_t q = 0; q + 3 < m.quads.size(); q += 4) {
    if (m.parts[q / 4] != SurfacePart::Skin) continue;
    for (int k = 0; k < 4; ++k) add(m.positions[m.quads[q + k]], m.positions[m.quads[q + (k + 1) % 4]]);
  }
  return front;
}

// How far the profile falls behind its front envelope (the convex hull seen from the
// front: the min-y side of the (z, y) points), metres, and where: a groove between the
// cheek and a bulging jaw. A convex profile has none.
double groove_depth(const std::map<int, double>& front, double* at_z, double* bottom_z) {
  // From the top down to where the surface turns under the jaw (steeper than 63° from
  // the vertical, y growing > 2 mm per mm of descent): below that the section runs
  // back under the mandible toward the neck, a concave angle that is no crease.
  std::vector<std::pair<double, double>> p;  // (z, y), z ascending
  for (auto it = front.rbegin(); it != front.rend(); ++it) {
    const double z = it->first * 0.0005, y = it->second;
    if (!p.empty() && (y - p.back().second) > 2.0 * (p.back().first - z)) break;
    p.push_back({z, y});
  }
  std::reverse(p.begin(), p.end());
  *bottom_z = p.front().first;
  std::vector<std::pair<double, double>> hull;  // lower hull (Andrew's monotone chain)
  for (const auto& q : p) {
    while (hull.size() >= 2) {
      const auto& a = hull[hull.size() - 2];
      const auto& b = hull.back();
      if ((b.first - a.first) * (q.second - a.second) - (b.second - a.second) * (q.first - a.first) <= 0)
        hull.pop_back();
      else
        break;
    }
    hull.push_back(q);
  }
  double worst = 0;
  std::size_t h = 0;
  for (const auto& q : p) {
    while (h + 1 < hull.size() && hull[h + 1].first < q.first) ++h;
    if (h + 1 >= hull.size()) break;
    const auto& a = hull[h];
    const auto& b = hull[h + 1];
    const double y_hull = a.second + (b.second - a.second) * (q.first - a.first) / (b.first - a.first);
    if (q.second - y_hull > worst) {
      worst = q.second - y_hull;
      *at_z = q.first;
    }
  }
  return worst;
}

TEST(LowerFace, ProfilesUnderTheMouthStayNearTheirFrontEnvelope) {
  const FaceModel model = build_default_head(IdentitySpec{});
  const test::HeadDimensions dims = test::measure_head(model.meshes[0]);
  const RefinedMesh fine = refine_to_limit(model.meshes[0], 3);
  for (double x_mm : {25.0, 30.0, 35.0, 40.0, 45.0}) {
    const auto front = front_profile(fine, x_mm * 1e-3, dims.gnathion.z, dims.stomion_z + 0.015);
    double z = 0;
    double bottom = 0;
    const double depth = groove_depth(front, &z, &bottom);
    // With the mentum blended into the face at 15 mm: 6.51, 7.44, 6.47, 3.35, 2.63 mm at
    // x = 25..45 mm, the groove 10-15 mm below the stomion (the crease running down from
    // the mouth corner in the renders, over a lit bulge); at 30 mm 2.12, 2.03, 1.70, 1.02,
    // 0.41 mm.
    EXPECT_LT(depth, 0.0025) << "x " << x_mm << " mm: the profile falls " << depth * 1e3
                             << " mm behind its front envelope at z " << z * 1e3 << " mm (profile down to z "
                             << bottom * 1e3 << " mm; stomion " << dims.stomion_z * 1e3 << " mm)";
  }
}

}  // namespace
}  // namespace facefarm::anim
