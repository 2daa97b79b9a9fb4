// The built-in head's skin grid (head_grid.h): where its rows and columns fall.
#include "anim/head/head_grid.h"

#include <array>
#include <cmath>
#include <utility>

#include "anim/core/constants.h"

namespace facefarm::anim {

namespace {

constexpr double kDeg = kPi / 180.0;

// Elevation (radians) of point (0, y, z) seen from the projection origin.
double elevation(const HeadShape& s, double y, double z) {
  return std::atan2(z - s.ray_origin.z, s.ray_origin.y - y);
}

// Anchor elevations of the lower face: nose tip, nostrils, stomion, gnathion. Rows of the
// norm grid between the eyes and the neck are remapped piecewise-linearly from the norm
// head's anchors to this head's, so the nostril and lip rows stay on their features
// whatever the identity.
std::array<double, 4> lower_face_anchors(const HeadShape& s) {
  const Vec3 tip = nose_tip_centre(s);
  return {elevation(s, tip.y - 0.0093, tip.z), elevation(s, -0.036, tip.z - 0.009),
          elevation(s, s.stomion_y, s.stomion_z), elevation(s, -0.020, s.gnathion_z)};
}

double remap_elevation(double phi, const std::array<double, 4>& from, const std::array<double, 4>& to) {
  // Fixed ends: the lower lid rows and the neck.
  const std::array<double, 6> a = {-1.9 * kDeg, from[0], from[1], from[2], from[3], -62 * kDeg};
  const std::array<double, 6> b = {-1.9 * kDeg, to[0], to[1], to[2], to[3], -62 * kDeg};
  if (phi >= a[0] || phi <= a[5]) return phi;
  for (int k = 0; k < 5; ++k) {
    if (phi <= a[k] && phi >= a[k + 1]) {
      const double t = (phi - a[k]) / (a[k + 1] - a[k]);
      return b[k] + t * (b[k + 1] - b[k]);
    }
  }
  return phi;
}

}  // namespace

HeadGrid make_head_grid(const HeadShape& shape) {
  HeadGrid g;
  // Left-half azimuths in degrees: mouth and nose (0..en), eye fissure (en..ex), then
  // widening steps round to the back midline.
  std::vector<double> half;
  for (int k = 0; k <= 7; ++k) half.push_back(9.5 * k / 7.0);       // cols 0..7 (7 = en)
  for (int k = 1; k <= 8; ++k) half.push_back(9.5 + 16.5 * k / 8.0);  // cols 8..15 (15 = ex)
  // Then steps widening towards the back midline, with a denser band over the ear.
  for (double th : {28.7, 31.6, 34.8, 38.3, 42.1, 46.2, 50.6, 55.3, 60.2, 65.0, 69.0, 72.5, 75.8,
                    79.0, 82.2, 85.4, 88.6, 91.8, 95.0, 98.5, 102.5, 107.5, 114.0, 122.0, 131.0,
                    141.0, 152.0, 165.0, 180.0}) {
    half.push_back(th);
  }
  half.back() = 180.0;
  const int nhalf = static_cast<int>(half.size()) - 1;  // index of the back midline
  g.nu = 2 * nhalf;
  g.theta.assign(g.nu, 0);
  for (int j = 0; j <= nhalf; ++j) g.theta[j] = half[j] * kDeg;
  for (int j = nhalf + 1; j < g.nu; ++j) g.theta[j] = -half[g.nu - j] * kDeg;
  g.col_ch = 9;

  std::vector<std::pair<double, int*>> rows = {
      {-75, nullptr}, {-68, nullptr}, {-62, nullptr}, {-57, nullptr}, {-53, nullptr},
      {-49.5, nullptr}, {-46.5, nullptr}, {-44, nullptr}, {-41.5, nullptr}, {-39.5, nullptr},
      {-37.5, nullptr}, {-35.5, nullptr}, {-33.5, nullptr},
      {-31.5, &g.row_lip_lo2}, {-29.8, &g.row_lip_lo1}, {-28.0, &g.row_seam_lo},
      {-25.8, &g.row_seam_up}, {-24.2, &g.row_lip_up1}, {-22.6, &g.row_lip_up2},
      {-21.0, nullptr}, {-19.4, nullptr}, {-18.0, nullptr},
      {-16.6, &g.row_nostril0}, {-15.1, nullptr}, {-13.6, &g.row_nostril1},
      {-12.6, nullptr}, {-11.7, nullptr}, {-10.8, nullptr}, {-9.9, nullptr}, {-8.9, nullptr},
      {-7.3, nullptr}, {-5.4, nullptr},
      {-3.6, nullptr}, {-1.9, &g.row_lid_lo1}, {-0.4, &g.row_lid_lo0},
      {5.2, &g.row_lid_up0}, {6.4, &g.row_lid_up1}, {8.0, &g.row_lid_up2},
      {9.8, nullptr}, {11.8, nullptr}, {14.0, &g.row_brow}, {16.5, nullptr}, {19.5, nullptr},
      {23, nullptr}, {27, nullptr}, {31.5, nullptr}, {36.5, nullptr}, {42, nullptr},
      {48, nullptr}, {54, nullptr}, {60, nullptr}, {66, nullptr}};
  const auto norm_anchors = lower_face_anchors(make_head_shape(IdentitySpec{}));
  const auto anchors = lower_face_anchors(shape);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    g.phi.push_back(remap_elevation(rows[i].first * kDeg, norm_anchors, anchors));
    if (rows[i].second) *rows[i].second = static_cast<int>(i);
  }
  g.nv = static_cast<int>(g.phi.size());
  return g;
}

}  // namespace facefarm::anim
