// The built-in head's auricles, measured on their limit surface (Catmull-Clark level 2):
// Farkas' length, width and inclination in a side view, the helix's protrusion from the
// head, and sections cast along the ear's normal through the concha's centre: the concha
// is deep below the antihelix, the scapha a groove between antihelix and helix, the rim
// thicker than the scapha. The shell is closed, outward, manifold, free of
// self-intersections, and enters the head only at its front edge and concha.
// Before this ear (the flat leaf of head_parts.cpp) the section gave: concha 2.3 mm
// below the "antihelix", scapha 0.0 mm below it (no ridge); see docs/face.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <unordered_map>

#include "anim/core/constants.h"
#include "anim/head/ear.h"
#include "anim/head/head_builder.h"
#include "anim/head/head_limit.h"
#include "tests/head/triangle_checks.h"
#include "anim/head/head_shape.h"

namespace facefarm::anim {
namespace {


const HeadShape& shape() {
  static const HeadShape s = make_head_shape(IdentitySpec{});
  return s;
}

const CageMesh& ears() {
  static const FaceModel model = build_default_head(IdentitySpec{});
  for (const auto& m : model.meshes)
    if (m.name == "ears") return m;
  throw std::runtime_error("no ears");
}

// The left ear's limit triangles (x > 0).
struct Tris {
  std::vector<Vec3> p;
  std::vector<std::array<int, 3>> t;
};
Tris left_ear_of(const CageMesh& ears_mesh) {
  Tris out;
  const RefinedMesh r = refine_to_limit(ears_mesh, 2);
  out.p = r.positions;
  for (std::size_t q = 0; q + 3 < r.quads.size(); q += 4) {
    if (r.positions[r.quads[q]].x <= 0) continue;
    out.t.push_back({r.quads[q], r.quads[q + 1], r.quads[q + 2]});
    out.t.push_back({r.quads[q], r.quads[q + 2], r.quads[q + 3]});
  }
  return out;
}
const Tris& left_ear() {
  static const Tris tris = left_ear_of(ears());
  return tris;
}

// Ray parameters of every crossing of the ray o + t d with the triangles, sorted.
std::vector<double> crossings(const Tris& m, const Vec3& o, const Vec3& d) {
  std::vector<double> ts;
  for (const auto& tri : m.t) {
    const Vec3 a = m.p[tri[0]], e1 = m.p[tri[1]] - a, e2 = m.p[tri[2]] - a;
    const Vec3 h = cross(d, e2);
    const double det = dot(e1, h);
    if (std::abs(det) < 1e-20) continue;
    const Vec3 s = o - a;
    const double u = dot(s, h) / det;
    if (u < 0 || u > 1) continue;
    const Vec3 q = cross(s, e1);
    const double v = dot(d, q) / det;
    if (v < 0 || u + v > 1) continue;
    const double t = dot(e2, q) / det;
    if (t > 0) ts.push_back(t);
  }
  std::sort(ts.begin(), ts.end());
  return ts;
}

// A section along `dir` (in the ear plane) from the concha's centre: per 0.25 mm step,
// the lateral surface's height above the ear plane and the shell's thickness there (mm),
// both seen along the ear's normal. NaN where the ray misses.
struct Section {
  std::vector<double> s, height, thickness;
};
Section section(const Vec3& dir, double from_mm, double to_mm) {
  const EarFrame f = left_ear_frame(shape());
  Section out;
  for (double s = from_mm; s <= to_mm; s += 0.25) {
    const Vec3 o = f.origin + dir * (s * 1e-3) + f.lateral * 0.04;
    const auto ts = crossings(left_ear(), o, -f.lateral);
    out.s.push_back(s);
    out.height.push_back(ts.empty() ? NAN : 40.0 - ts[0] * 1e3);
    out.thickness.push_back(ts.size() < 2 ? NAN : (ts[1] - ts[0]) * 1e3);
  }
  return out;
}

// Index of the extreme (max if `highest`, else min) height over s in [a, b] mm.
int extreme(const Section& x, double a, double b, bool highest) {
  int best = -1;
  for (std::size_t i = 0; i < x.s.size(); ++i) {
    if (x.s[i] < a || x.s[i] > b || std::isnan(x.height[i])) continue;
    if (best < 0 || (highest ? x.height[i] > x.height[best] : x.height[i] < x.height[best])) best = int(i);
  }
  return best;
}

TEST(Ear, SectionBackThroughTheConchaShowsConchaAntihelixScaphaAndHelix) {
  const EarFrame f = left_ear_frame(shape());
  const Section x = section(f.back, 0, 35);
  double rim = 0;
  for (std::size_t i = 0; i < x.s.size(); ++i)
    if (!std::isnan(x.height[i])) rim = x.s[i];
  const int helix = extreme(x, rim - 7, rim, true);
  ASSERT_GE(helix, 0);
  const int scapha = extreme(x, x.s[helix] - 7, x.s[helix] - 0.5, false);
  ASSERT_GE(scapha, 0);
  const int anti = extreme(x, 0, x.s[scapha] - 0.5, true);
  ASSERT_GE(anti, 0);
  const int floor = extreme(x, 0, x.s[anti] - 0.5, false);
  ASSERT_GE(floor, 0);
  std::printf("back section (mm from the concha's centre): floor %.1f at %.1f, antihelix %.1f at %.1f, "
              "scapha %.1f at %.1f, helix %.1f at %.1f, rim %.1f; thickness scapha %.2f helix %.2f\n",
              x.height[floor], x.s[floor], x.height[anti], x.s[anti], x.height[scapha], x.s[scapha],
              x.height[helix], x.s[helix], rim, x.thickness[scapha], x.thickness[helix]);
  EXPECT_GT(x.height[anti] - x.height[floor], 12.0) << "concha depth below the antihelix";
  EXPECT_GT(x.height[anti] - x.height[scapha], 1.5) << "antihelix ridge over the scapha";
  EXPECT_GT(x.height[helix] - x.height[scapha], 1.5) << "helix over the scapha";
  EXPECT_GT(x.thickness[helix], x.thickness[scapha] + 1.0) << "the helix's rim is rolled, thicker";
  EXPECT_GT(x.thickness[scapha], 1.5);
  EXPECT_LT(x.thickness[scapha], 4.5) << "cartilage thin enough to glow under a back light";
}

// Ridges along a section: heights that rise at least `step` mm above the groove before
// them and fall at least `step` mm after (hysteresis), from the concha outwards.
std::vector<double> ridges(const Section& x, double step) {
  std::vector<double> peaks;
  double low = 1e9, high = -1e9, at = 0;
  bool rising = true;
  for (std::size_t i = 0; i < x.s.size(); ++i) {
    const double h = x.height[i];
    if (std::isnan(h)) continue;
    if (rising) {
      low = std::min(low, h);
      if (h > high) { high = h; at = x.s[i]; }
      if (high - low >= step && high - h >= step) { peaks.push_back(at); rising = false; low = h; }
    } else {
      low = std::min(low, h);
      if (h - low >= step) { rising = true; high = h; at = x.s[i]; }
    }
  }
  if (rising && high - low >= step) peaks.push_back(at);  // the helix at the rim's end
  return peaks;
}

// Up through the cymba: the inferior and superior crura of the antihelix with the
// triangular fossa between them, then the helix; going back: antihelix, helix.
TEST(Ear, SectionsUpAndBackCrossTheRidgesOfTheAuricle) {
  const EarFrame f = left_ear_frame(shape());
  const auto up = ridges(section(f.up, 0, 40), 0.8), back = ridges(section(f.back, 0, 30), 0.8);
  std::printf("ridges up at");
  for (double s : up) std::printf(" %.1f", s);
  std::printf(" mm; back at");
  for (double s : back) std::printf(" %.1f", s);
  std::printf(" mm\n");
  EXPECT_EQ(up.size(), 3u) << "inferior crus, superior crus, helix";
  EXPECT_EQ(back.size(), 2u) << "antihelix, helix";
}

// Side view (the y-z plane): the longest extent of the ear's visible part and its
// direction, the width across it, and the helix's standing off the head along +x.
TEST(Ear, LengthWidthInclinationAndProtrusionAreAdultNorms) {
  const Tris& m = left_ear();
  std::vector<Vec3> visible;
  for (const Vec3& p : m.p)
    if (p.x > 0 && head_field(shape(), p) > 0.0005) visible.push_back(p);
  ASSERT_GT(visible.size(), 1000u);
  double length = 0, incline = 0;
  for (double deg = -40; deg <= 40; deg += 0.5) {
    const double a = deg * kPi / 180, dy = std::sin(a), dz = std::cos(a);
    double lo = 1, hi = -1;
    for (const Vec3& p : visible) {
      const double s = p.y * dy + p.z * dz;
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    if (hi - lo > length) { length = hi - lo; incline = deg; }
  }
  const double a = incline * kPi / 180;
  double wlo = 1, whi = -1, top = -1, bottom = 1, protrusion = 0;
  for (const Vec3& p : visible) {
    const double s = p.y * std::cos(a) - p.z * std::sin(a);
    wlo = std::min(wlo, s);
    whi = std::max(whi, s);
    top = std::max(top, p.z);
    bottom = std::min(bottom, p.z);
    if (head_field(shape(), {0, p.y, p.z}) >= 0) continue;  // behind the skull: no side to measure from
    double lo = 0, hi = p.x;
    for (int i = 0; i < 40; ++i) {
      const double mid = 0.5 * (lo + hi);
      (head_field(shape(), {mid, p.y, p.z}) < 0 ? lo : hi) = mid;
    }
    protrusion = std::max(protrusion, p.x - lo);
  }
  std::printf("ear: length %.1f mm, width %.1f mm, inclination %.1f deg back, protrusion %.1f mm, "
              "top z %.1f mm, bottom z %.1f mm\n",
              length * 1e3, (whi - wlo) * 1e3, incline, protrusion * 1e3, top * 1e3, bottom * 1e3);
  EXPECT_GT(length, 0.057);
  EXPECT_LT(length, 0.067);
  EXPECT_GT(whi - wlo, 0.032);
  EXPECT_LT(whi - wlo, 0.038);
  EXPECT_GT(incline, 12.0);
  EXPECT_LT(incline, 25.0);
  EXPECT_GT(protrusion, 0.015);
  EXPECT_LT(protrusion, 0.025);
  EXPECT_GT(top, 0.008) << "top of the ear near the brows";
  EXPECT_LT(top, 0.035);
  EXPECT_GT(bottom, -0.055) << "lobule near the subnasale";
  EXPECT_LT(bottom, -0.030);
}

TEST(Ear, EachAuricleIsAClosedOutwardManifold) {
  const CageMesh& m = ears();
  std::map<std::pair<int, int>, int> directed;
  for (std::size_t f = 0, o = 0; f < m.face_sizes.size(); o += m.face_sizes[f], ++f)
    for (int i = 0; i < m.face_sizes[f]; ++i)
      ++directed[{m.face_indices[o + i], m.face_indices[o + (i + 1) % m.face_sizes[f]]}];
  int bad = 0;
  for (const auto& [e, n] : directed)
    if (n != 1 || directed.count({e.second, e.first}) != 1) ++bad;
  EXPECT_EQ(bad, 0) << "edges used other than once each way";
  double left = 0, right = 0;
  for (std::size_t f = 0, o = 0; f < m.face_sizes.size(); o += m.face_sizes[f], ++f)
    for (int i = 1; i + 1 < m.face_sizes[f]; ++i) {
      const Vec3& p0 = m.positions[m.face_indices[o]];
      const double v = dot(p0, cross(m.positions[m.face_indices[o + i]], m.positions[m.face_indices[o + i + 1]])) / 6;
      (p0.x > 0 ? left : right) += v;
    }
  EXPECT_GT(left, 1e-6);  // > 1 cm³
  EXPECT_NEAR(left, right, 0.01 * left);  // mirror images (quads fan-split the other way)
}

using test::segment_hits_triangle;

TEST(Ear, LimitSurfaceHasNoSelfIntersections) {
  const Tris& m = left_ear();
  ASSERT_GT(m.t.size(), 10000u);
  // Triangles binned by a 2 mm grid over their bounding boxes.
  const double cell = 0.002;
  auto key = [&](long i, long j, long k) { return (i * 73856093) ^ (j * 19349663) ^ (k * 83492791); };
  std::unordered_map<long, std::vector<int>> grid;
  for (std::size_t t = 0; t < m.t.size(); ++t) {
    Vec3 lo = m.p[m.t[t][0]], hi = lo;
    for (int v : m.t[t]) {
      lo = {std::min(lo.x, m.p[v].x), std::min(lo.y, m.p[v].y), std::min(lo.z, m.p[v].z)};
      hi = {std::max(hi.x, m.p[v].x), std::max(hi.y, m.p[v].y), std::max(hi.z, m.p[v].z)};
    }
    for (long i = std::lround(std::floor(lo.x / cell)); i <= std::lround(std::floor(hi.x / cell)); ++i)
      for (long j = std::lround(std::floor(lo.y / cell)); j <= std::lround(std::floor(hi.y / cell)); ++j)
        for (long k = std::lround(std::floor(lo.z / cell)); k <= std::lround(std::floor(hi.z / cell)); ++k)
          grid[key(i, j, k)].push_back(int(t));
  }
  int hits = 0;
  for (const auto& [k, list] : grid)
    for (int a : list)
      for (int b : list) {
        if (a == b) continue;
        bool shares = false;
        for (int i : m.t[a])
          for (int j : m.t[b]) shares = shares || i == j || length(m.p[i] - m.p[j]) < 1e-12;
        if (shares) continue;
        for (int e = 0; e < 3; ++e)
          hits += segment_hits_triangle(m.p[m.t[a][e]], m.p[m.t[a][(e + 1) % 3]], m.p[m.t[b][0]], m.p[m.t[b][1]],
                                        m.p[m.t[b][2]]);
      }
  EXPECT_EQ(hits, 0);  // a pair sharing several cells is counted once per cell
}

// Inside the head only where the ear is attached: its front edge (the tragus' and the
// helix's roots) and the concha's cranial side; the back of the ear stands off the mastoid.
struct Attachment {
  int stray = 0, back_points = 0;
  double back_clearance = 1;  // metres, the least head_field over the ear's back half
  double deepest_stray = 0;   // metres, the most negative head_field of a stray point
};
Attachment attachment(const HeadShape& s, const Tris& ear) {
  const EarFrame f = left_ear_frame(s);
  Attachment a;
  for (const Vec3& p : ear.p) {
    if (p.x <= 0) continue;
    const Vec3 d = p - f.origin;
    const double u = dot(d, f.back), h = dot(d, f.lateral);
    const double field = head_field(s, p);
    // Attached: the front edge (u < -4 mm) and the concha's cranial side, deep under the
    // ear plane (h < -5 mm); free: everything at the plane's level (helix, scapha,
    // antihelix, lobule, tragus' top).
    if (field < -0.0005 && u > -0.004 && h > -0.005) {
      ++a.stray;
      a.deepest_stray = std::min(a.deepest_stray, field);
    }
    if (u > 0.012) {
      ++a.back_points;
      a.back_clearance = std::min(a.back_clearance, field);
    }
  }
  return a;
}

TEST(Ear, EntersTheHeadOnlyAtItsAttachment) {
  const Attachment a = attachment(shape(), left_ear());
  std::printf("ear: %d limit points inside the head away from the attachment; back of the ear "
              "(%d points) at least %.1f mm off the head\n",
              a.stray, a.back_points, a.back_clearance * 1e3);
  EXPECT_EQ(a.stray, 0);
  ASSERT_GT(a.back_points, 500);
  EXPECT_GT(a.back_clearance, 0.003);
}

// The front edge (tragus, helix root) where the auricle runs into the head, seen from
// the side: along lines parallel to that edge (6-11 mm in front of the concha's centre,
// 0.1 mm steps along the ear's long axis), the height of the ear off the head's skin
// must bend no more than the tragus and the crus of the helix do. Measured as the
// largest second derivative (1/mm) where the ear stands > 0.5 mm off the skin. With 56
// cage directions, 10-14° fades and a hard clamp under the skin it was 17.8 (the stepped
// strip in docs/head/ear_before_after.png); see docs/face.md.
TEST(Ear, FrontEdgeRunsSmoothlyIntoTheHead) {
  const EarFrame f = left_ear_frame(shape());
  // How far (mm) the ear's lateral surface stands off the head's skin at (u back, w up)
  // in the ear plane, both along the ear's normal.
  auto stand_off = [&](double u, double w) {
    const Vec3 foot = f.origin + f.back * (u * 1e-3) + f.up * (w * 1e-3);
    const auto ts = crossings(left_ear(), foot + f.lateral * 0.04, -f.lateral);
    if (ts.empty()) return 0.0;
    double lo = -40, hi = 25;
    for (int i = 0; i < 50; ++i) {
      const double mid = 0.5 * (lo + hi);
      (head_field(shape(), foot + f.lateral * (mid * 1e-3)) < 0 ? lo : hi) = mid;
    }
    return std::max(40.0 - ts[0] * 1e3 - lo, 0.0);
  };
  const double step = 0.1;
  double worst = 0;
  for (double u : {-6.0, -7.0, -8.0, -9.0, -10.0, -11.0}) {
    std::vector<double> h;
    for (double w = -14; w <= 12; w += step) h.push_back(stand_off(u, w));
    double line = 0;
    for (std::size_t i = 1; i + 1 < h.size(); ++i)
      if (std::min({h[i - 1], h[i], h[i + 1]}) > 0.5)
        line = std::max(line, std::abs(h[i + 1] - 2 * h[i] + h[i - 1]) / (step * step));
    std::printf("front edge %.0f mm in front of the concha: |d2h/dw2| up to %.1f /mm\n", -u, line);
    worst = std::max(worst, line);
  }
  EXPECT_LT(worst, 12.0);
}

// Nothing in front of the concha stands much further out than the helix behind it: the
// crus of the helix once kept its 9 mm rise out to the front rim and stood there as a horn
// seen from the front (docs/face.md). Heights (mm) of the lateral surface over the ear
// plane, on a 1 mm grid of the plane.
TEST(Ear, NothingInFrontOfTheConchaStandsFarBeyondTheHelix) {
  const EarFrame f = left_ear_frame(shape());
  auto height = [&](double u, double w) {
    const Vec3 foot = f.origin + f.back * (u * 1e-3) + f.up * (w * 1e-3);
    const auto ts = crossings(left_ear(), foot + f.lateral * 0.04, -f.lateral);
    return ts.empty() ? -1e9 : 40.0 - ts[0] * 1e3;
  };
  double front = -1e9, back = -1e9, fu = 0, fw = 0;
  for (double u = -14; u <= 24; u += 1.0)
    for (double w = -28; w <= 38; w += 1.0) {
      const double h = height(u, w);
      if (u < -3 && h > front) front = h, fu = u, fw = w;
      if (u > 8) back = std::max(back, h);
    }
  std::printf("highest point in front of the concha %.1f mm (%.0f mm back, %.0f mm up), behind it (helix) %.1f mm "
              "over the ear plane\n",
              front, fu, fw, back);
  // The tragus may stand a little proud of the helix (4.3 vs 2.7 mm); the horn stood 13.3.
  EXPECT_LT(front, back + 2.0);
}

// A narrower or wider head (face_width scales the cranium's half width): the ear finds
// the side of the head from the field, moves with it, and stays attached the same way.
TEST(Ear, FollowsTheSideOfTheHeadForOtherIdentities) {
  const double x0 = left_ear_frame(shape()).origin.x;
  for (double width : {0.8, 1.25}) {
    IdentitySpec id;
    id.face_width = width;
    const HeadShape s = make_head_shape(id);
    const double dx = left_ear_frame(s).origin.x - x0;
    const double dw = s.head_half_width - shape().head_half_width;
    const Attachment a = attachment(s, left_ear_of(build_ears(s)));
    std::printf("face_width %.2f: head half width %+.1f mm, ear %+.1f mm; stray %d (deepest %.2f mm), "
                "back clearance %.1f mm\n",
                width, dw * 1e3, dx * 1e3, a.stray, a.deepest_stray * 1e3, a.back_clearance * 1e3);
    EXPECT_GT(dx * dw, 0) << "the ear moves out with a wider head, in with a narrower one";
    EXPECT_GT(std::abs(dx), 0.3 * std::abs(dw));
    // A wider face brings the cheek to the lobule's front: it may touch (lobule attached),
    // never pass through.
    EXPECT_GT(a.deepest_stray, -0.001);
    EXPECT_GT(a.back_clearance, 0.003);
  }
}

}  // namespace
}  // namespace facefarm::anim
