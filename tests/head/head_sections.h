#pragma once
// Head proportions measured on plane sections of a skin surface (the built-in head's
// limit surface, or an imported head aligned to the built-in frame). Metres, face frame
// (+X subject's left, -Y out of the face, +Z up), origin midway between the eyeball
// centres. Definitions (Farkas 1994 landmarks, located by rule so a mesh without
// landmarks can be measured the same way):
//  g-op   head length: the back-most midline point (op, above the nape, z > -0.03) minus
//         the front-most midline point of the forehead above the eyes (g, 5 < z < 45 mm).
//  v      vertex: the top of the midline section (its height above the eyes).
//  eu-eu  head width: twice the largest |x| of the sections 40..100 mm above the eyes.
//  ft-ft  minimum frontal breadth: the width of the 30 mm section where it crosses the
//         coronal plane 10 mm behind the eyeball centres (the temporal crest lies ~1 cm
//         behind the lateral orbital rim, which is near the eyes' coronal plane).
//  zy-zy  bizygomatic width: twice the largest |x| of the sections 5..30 mm below the
//         eyes, in front of the ear (y < 35 mm).
//  go-go  bigonial width: twice the largest |x| of the sections 95..105 mm below the
//         eyes (the jaw's angle) in front of the neck (y < 35 mm).
//  neck   circumference: the length of the section 145 mm below the eyes; inclination:
//         how far the midline midpoint (front + back)/2 moves forward per height between
//         the sections 170 and 130 mm below the eyes, in degrees from vertical.
//  cervicomental angle: on the midline section, the angle at the deepest point of the
//         throat (c, furthest inside the line me-N) between c->me (me the lowest midline
//         point within 15 mm behind the chin's front) and c->N (N the front of the neck 40 mm below me).
#include <algorithm>
#include <cmath>
#include <vector>

#include "anim/head/head_limit.h"
#include "anim/rig/face_model.h"

namespace facefarm::anim::test {

struct Tri { Vec3 a, b, c; };
struct Seg2 { double u0, v0, u1, v1; };  // a section segment in the plane's (u, v)

// Triangles of the skin faces of `cage` after `level` Catmull-Clark refinements, on the
// limit surface, moved by `offset` and then scaled by `scale` (to align an imported head).
inline std::vector<Tri> limit_triangles(const CageMesh& cage, int level, Vec3 offset = {}, double scale = 1) {
  RefinedMesh r = refine_to_limit(cage, level);
  for (auto& p : r.positions) p = (p + offset) * scale;
  std::vector<Tri> t;
  for (std::size_t q = 0; q + 3 < r.quads.size(); q += 4) {
    if (r.parts[q / 4] != SurfacePart::Skin) continue;
    const auto& P = r.positions;
    t.push_back({P[r.quads[q]], P[r.quads[q + 1]], P[r.quads[q + 2]]});
    t.push_back({P[r.quads[q]], P[r.quads[q + 2]], P[r.quads[q + 3]]});
  }
  return t;
}

// Section by the plane coord(axis) = c; (u, v) = the other two coordinates in order
// (axis 0: (y, z); axis 2: (x, y)).
inline std::vector<Seg2> section(const std::vector<Tri>& tris, int axis, double c) {
  auto get = [](const Vec3& p, int k) { return k == 0 ? p.x : k == 1 ? p.y : p.z; };
  const int ua = axis == 0 ? 1 : 0, va = axis == 2 ? 1 : 2;
  std::vector<Seg2> out;
  for (const auto& t : tris) {
    const Vec3 v[3] = {t.a, t.b, t.c};
    double pts[2][2];
    int n = 0;
    for (int e = 0; e < 3 && n < 2; ++e) {
      const Vec3& p = v[e];
      const Vec3& q = v[(e + 1) % 3];
      const double dp = get(p, axis) - c, dq = get(q, axis) - c;
      if ((dp < 0) == (dq < 0)) continue;
      const double s = dp / (dp - dq);
      pts[n][0] = get(p, ua) + s * (get(q, ua) - get(p, ua));
      pts[n][1] = get(p, va) + s * (get(q, va) - get(p, va));
      ++n;
    }
    if (n == 2) out.push_back({pts[0][0], pts[0][1], pts[1][0], pts[1][1]});
  }
  return out;
}

// The farthest crossing of the ray from (u0, v0) along (du, dv) with the section;
// -1 when it meets nothing.
inline double ray_reach(const std::vector<Seg2>& s, double u0, double v0, double du, double dv) {
  double best = -1;
  for (const auto& g : s) {
    const double eu = g.u1 - g.u0, ev = g.v1 - g.v0;
    const double den = du * ev - dv * eu;
    if (std::abs(den) < 1e-15) continue;
    const double t = ((g.u0 - u0) * ev - (g.v0 - v0) * eu) / den;
    const double w = ((g.u0 - u0) * dv - (g.v0 - v0) * du) / den;
    if (t > 0 && w >= 0 && w <= 1) best = std::max(best, t);
  }
  return best;
}

struct HeadProportions {
  double vertex_z = 0, g_op = 0, eu_eu = 0, ft_ft = 0, zy_zy = 0, go_go = 0;
  double neck_circumference = 0, neck_inclination_deg = 0, cervicomental_deg = 0;
};

inline HeadProportions measure_proportions(const std::vector<Tri>& tris) {
  HeadProportions m;
  auto max_abs_x = [&](double z0, double z1, double y_max) {
    double w = 0;
    for (double z = z0; z <= z1 + 1e-9; z += 0.0025)
      for (const auto& g : section(tris, 2, z)) {
        if (g.v0 < y_max) w = std::max(w, std::abs(g.u0));
        if (g.v1 < y_max) w = std::max(w, std::abs(g.u1));
      }
    return 2 * w;
  };
  m.eu_eu = max_abs_x(0.04, 0.10, 1.0);
  m.zy_zy = max_abs_x(-0.030, -0.005, 0.035);
  m.go_go = max_abs_x(-0.105, -0.095, 0.035);
  m.ft_ft = 2 * ray_reach(section(tris, 2, 0.030), 0.0, 0.010, 1.0, 0.0);

  // Midline: (u, v) = (y, z).
  const auto mid = section(tris, 0, 0.0);
  std::vector<std::pair<double, double>> pts;  // (y, z)
  for (const auto& g : mid) { pts.push_back({g.u0, g.v0}); pts.push_back({g.u1, g.v1}); }
  double g_y = 1, op_y = -1;
  for (const auto& [y, z] : pts) {
    if (z > 0.005 && z < 0.045 && y < 0) g_y = std::min(g_y, y);
    if (z > -0.03) op_y = std::max(op_y, y);
    m.vertex_z = std::max(m.vertex_z, z);
  }
  m.g_op = op_y - g_y;

  // Neck.
  for (const auto& g : section(tris, 2, -0.145)) m.neck_circumference += std::hypot(g.u1 - g.u0, g.v1 - g.v0);
  auto mid_centre = [&](double z) {
    const double front = -ray_reach(mid, 0.3, z, -1.0, 0.0) + 0.3;   // min y at z
    const double back = ray_reach(mid, -0.3, z, 1.0, 0.0) - 0.3;     // max y at z
    return 0.5 * (front + back);
  };
  m.neck_inclination_deg = std::atan2(mid_centre(-0.170) - mid_centre(-0.130), 0.040) * 180 / M_PI;

  // Cervicomental angle: me = the lowest midline point within 15 mm behind the front
  // of the chin (its front-most point 100 mm below the eyes).
  const double axis_y = mid_centre(-0.130);
  const double chin_front_y = 0.3 - ray_reach(mid, 0.3, -0.100, -1.0, 0.0);
  std::pair<double, double> me{0, 1};
  for (const auto& p : pts)
    if (p.first < chin_front_y + 0.015 && p.second < me.second && p.second > -0.16) me = p;
  const double nz = me.second - 0.040;
  const std::pair<double, double> N{0.3 - ray_reach(mid, 0.3, nz, -1.0, 0.0), nz};
  // Deepest throat point: the front profile between me and N furthest behind the chord.
  const double cu = N.first - me.first, cv = N.second - me.second, cl = std::hypot(cu, cv);
  std::pair<double, double> c = me;
  double deepest = 0;
  for (const auto& p : pts) {
    if (p.second > me.second || p.second < N.second || p.first > axis_y) continue;
    const double side = (cu * (p.second - me.second) - cv * (p.first - me.first)) / cl;  // > 0: behind
    if (side > deepest) { deepest = side; c = p; }
  }
  const double a1 = std::atan2(me.second - c.second, me.first - c.first);
  const double a2 = std::atan2(N.second - c.second, N.first - c.first);
  double ang = std::abs(a1 - a2) * 180 / M_PI;
  if (ang > 180) ang = 360 - ang;
  m.cervicomental_deg = ang;
  return m;
}

// The temple-to-cheek bump: along horizontal sections, the radius r(theta) of the outline
// seen from (0, 50 mm, z), theta from straight ahead towards +x, 50..100 degrees (clear of the eye
// openings), 1-degree
// samples; returns the largest second difference r(t - 4) - 2 r(t) + r(t + 4) in metres
// (> 0 where the outline dents inwards between two bulges, a step or a groove).
inline double temple_cheek_dent(const std::vector<Tri>& tris, double z, int deg0 = 50, int deg1 = 100) {
  const auto s = section(tris, 2, z);
  std::vector<double> r;
  for (int deg = deg0; deg <= deg1; ++deg) {
    const double t = deg * M_PI / 180;
    r.push_back(ray_reach(s, 0.0, 0.050, std::sin(t), -std::cos(t)));
  }
  double worst = 0;
  for (std::size_t i = 4; i + 4 < r.size(); ++i) worst = std::max(worst, r[i - 4] - 2 * r[i] + r[i + 4]);
  return worst;
}

// Half the width of the head seen from the front at height z: the largest |x| of the
// horizontal section (metres; 0 when the plane misses the head).
inline double half_width_at(const std::vector<Tri>& tris, double z) {
  double w = 0;
  for (const auto& g : section(tris, 2, z)) w = std::max({w, std::abs(g.u0), std::abs(g.u1)});
  return w;
}

}  // namespace facefarm::anim::test
