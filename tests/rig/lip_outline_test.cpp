// The mouth's outline under the lip raisers and depressors (issue 8, anger and disgust).
// The hypothesis these tests were written to check: in the ICT light-stage scans the
// raised upper lip's edge rises nearly as much over the canines as at the midline (a
// flat-topped opening) while the built-in bones lift it most at the midline (a lens). They
// found the built-in profile within 0.15 of the scan's: they now hold it there. Both heads
// are measured the same way: the edge is the mouth opening's loop
// (find_mouth_opening: where the lips meet the mouth interior), sampled at fractions of
// the half mouth width (lip.corner landmarks' rest x) from the midline, the two sides
// averaged. Figures: docs/expressions/lip_outline.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "anim/calibrate/calibrate.h"
#include "anim/model/bones.h"
#include "anim/rig/face_model.h"
#include "anim/rig/face_pipeline.h"
#include "anim/rig/mouth_opening.h"
#include "rig_test_util.h"

namespace fa = facefarm::anim;
using facefarm::Vec3;

namespace {

namespace fs = std::filesystem;
using facefarm::test::ict_shapes;
#define REQUIRE_ICT_SHAPES() \
  FACEFARM_REQUIRE_ICT();    \
  FACEFARM_REQUIRE_ICT_SHAPES()

// The fractions of the half mouth width the profile is read at.
constexpr double kAt[] = {0.0, 0.25, 0.5, 0.75};

struct Head {
  explicit Head(const fa::FaceSpec& spec) : pipeline(spec, {}) {}
  fa::FacePipeline pipeline;
  std::vector<Vec3> rest = pipeline.cage_for_pose({})[0].positions;
  fa::MouthOpening opening = fa::find_mouth_opening(pipeline.model(), pipeline.model().meshes[0]);
  double mid = 0.5 * (corner(+1) + corner(-1)), half = 0.5 * (corner(+1) - corner(-1));
  double corner(int side) const {
    return pipeline.model().landmarks[*fa::bone_index(side > 0 ? "lip.corner.l" : "lip.corner.r")].x;
  }
};

Head& builtin() {
  static Head h(facefarm::test::builtin_face_spec(0));
  return h;
}
Head& builtin_level2() {
  static Head h(facefarm::test::builtin_face_spec(2));
  return h;
}
Head& ict() {
  static Head h(facefarm::test::ict_face_spec(0));
  return h;
}

// A lip edge's vertical motion (m) at fraction u of the half width: per side, linear
// between the loop's vertices on that side ordered by |x - mid|; the two sides averaged.
double motion_at(const Head& h, const std::vector<int>& loop, const std::vector<Vec3>& motion, double u) {
  double sum = 0;
  for (int side : {+1, -1}) {
    std::vector<std::pair<double, double>> pts;  // (u, dz)
    for (int v : loop) {
      const double s = side * (h.rest[v].x - h.mid) / h.half;
      if (s >= -0.02) pts.push_back({std::max(0.0, s), motion[v].z});
    }
    std::sort(pts.begin(), pts.end());
    double value = pts.back().second;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i)
      if (u <= pts[i + 1].first) {
        const double t = pts[i + 1].first > pts[i].first
                             ? std::clamp((u - pts[i].first) / (pts[i + 1].first - pts[i].first), 0.0, 1.0)
                             : 0.0;
        value = (1 - t) * pts[i].second + t * pts[i + 1].second;
        break;
      }
    sum += value;
  }
  return 0.5 * sum;
}

struct Outline {
  double upper[4], lower[4];  // each edge's motion up (m) at kAt
};

Outline outline_of(const Head& h, const std::vector<Vec3>& motion) {
  Outline o;
  for (int i = 0; i < 4; ++i) {
    o.upper[i] = motion_at(h, h.opening.upper, motion, kAt[i]);
    o.lower[i] = motion_at(h, h.opening.lower, motion, kAt[i]);
  }
  return o;
}

// The skin cage's motion from rest under a pose (metres, face frame).
std::vector<Vec3> rig_motion(Head& h, const fa::BonePose& pose) {
  const auto posed = h.pipeline.cage_for_pose(pose)[0].positions;
  std::vector<Vec3> d(posed.size());
  for (std::size_t v = 0; v < posed.size(); ++v) d[v] = posed[v] - h.rest[v];
  return d;
}

// The ICT scans' motion of the skin cage for a sum of AUs (file displacement per cage vertex).
std::vector<Vec3> scan_motion(Head& h, const std::vector<int>& aus) {
  static const std::vector<fa::ScannedActionUnit> scans = [] {
    fa::CalibrationOptions o;
    o.face = facefarm::test::ict_face_spec(0);
    o.shapes = ict_shapes();
    return fa::scanned_action_units(o);
  }();
  const auto& src = h.pipeline.model().meshes[0].source_vertices;
  std::vector<Vec3> d(h.rest.size());
  for (int au : aus)
    for (const auto& s : scans)
      if (s.number == au)
        for (std::size_t v = 0; v < d.size(); ++v) d[v] += s.displacement_m[src[v]];
  return d;
}

// The corner landmarks' vertices' x motion: the mouth's width change (m).
double width_change(Head& h, const std::vector<Vec3>& motion) {
  int best[2] = {-1, -1};
  for (int k = 0; k < 2; ++k) {
    const Vec3 l = h.pipeline.model().landmarks[*fa::bone_index(k ? "lip.corner.l" : "lip.corner.r")];
    for (std::size_t v = 0; v < h.rest.size(); ++v)
      if (best[k] < 0 || length(h.rest[v] - l) < length(h.rest[best[k]] - l)) best[k] = static_cast<int>(v);
  }
  return motion[best[1]].x - motion[best[0]].x;
}

// The mouth's opening as the front view sees it, in the column at fraction u of the half
// width (both sides averaged): the longest run of rays straight back (+Y, 0.25 mm apart,
// 14 mm below to 20 mm above the rest stomion) whose first hit on the skin cage is not
// lip or skin (the mouth interior or nothing: the teeth are not part of the cage), as its
// top and bottom height over the rest stomion (m); 0 / 0 where the lips are closed.
struct Opening {
  double top = 0, bottom = 0;
  double height() const { return top - bottom; }
};

// The rest stomion of a head: between the lip.upper and lip.bottom landmarks (face frame).
Vec3 stomion_of(const Head& h) {
  const Vec3 upper = h.pipeline.model().landmarks[*fa::bone_index("lip.upper")];
  const Vec3 lower = h.pipeline.model().landmarks[*fa::bone_index("lip.bottom")];
  return {h.mid, std::min(upper.y, lower.y), 0.5 * (upper.z + lower.z)};
}

Opening opening_in(const std::vector<facefarm::test::Triangle>& tris, const Head& h, double u) {
  const Vec3 centre = stomion_of(h);
  Opening sum;
  for (int side : {+1, -1}) {
    const double x = h.mid + side * u * h.half;
    int best_len = 0, best_end = -1, run = 0;
    const int steps = 136;  // 34 mm in 0.25 mm
    for (int i = 0; i <= steps; ++i) {
      const Vec3 o{x, centre.y - 0.05, centre.z - 0.014 + 0.00025 * i};
      double nearest = std::numeric_limits<double>::infinity();
      fa::SurfacePart part = fa::SurfacePart::MouthInterior;
      for (const auto& t : tris) {
        const double d = facefarm::test::hit(t, o, {0, 1, 0});
        if (d < nearest) nearest = d, part = t.part;
      }
      const bool open = part != fa::SurfacePart::Lips && part != fa::SurfacePart::Skin;
      run = open ? run + 1 : 0;
      if (run > best_len) best_len = run, best_end = i;
    }
    if (best_len > 0) {
      sum.top += 0.5 * (-0.014 + 0.00025 * best_end);
      sum.bottom += 0.5 * (-0.014 + 0.00025 * (best_end - best_len + 1));
    }
  }
  return sum;
}

// The skin's triangles around the mouth: of the cage moved by `motion`...
std::vector<facefarm::test::Triangle> cage_triangles(const Head& h, const std::vector<Vec3>& motion) {
  fa::CageMesh posed = h.pipeline.model().meshes[0];
  for (std::size_t v = 0; v < posed.positions.size(); ++v) posed.positions[v] = h.rest[v] + motion[v];
  const Vec3 c = stomion_of(h);
  return facefarm::test::triangles_in_box({posed}, c + Vec3{-0.035, -0.05, -0.03}, c + Vec3{0.035, 0.08, 0.035});
}

// ... or of the rendered (subdivided) skin surface in `pose`.
std::vector<facefarm::test::Triangle> surface_triangles(Head& h, const fa::BonePose& pose) {
  const fa::FrameMesh m = h.pipeline.geometry_for_pose(pose).meshes[0];
  const Vec3 c = stomion_of(h), lo = c + Vec3{-0.035, -0.05, -0.03}, hi = c + Vec3{0.035, 0.08, 0.035};
  std::vector<facefarm::test::Triangle> out;
  auto at = [&](std::uint32_t v) { return Vec3{m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]}; };
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const Vec3 a = at(m.triangles[3 * t]), b = at(m.triangles[3 * t + 1]), d = at(m.triangles[3 * t + 2]);
    const Vec3 q = (1.0 / 3) * (a + b + d);
    if (q.x < lo.x || q.x > hi.x || q.y < lo.y || q.y > hi.y || q.z < lo.z || q.z > hi.z) continue;
    out.push_back({a, b, d, m.parts[t]});
  }
  return out;
}

std::string profile(const double* m) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%5.2f mm | %.2f %.2f %.2f", m[0] * 1000, m[1] / m[0], m[2] / m[0], m[3] / m[0]);
  return buf;
}

std::vector<int> au_numbers(const std::vector<const char*>& aus) {
  std::vector<int> n;
  for (const char* a : aus) n.push_back(std::atoi(a));
  return n;
}

}  // namespace

TEST(LipOutline, OpeningIsFoundOnBothHeads) {
  ASSERT_TRUE(builtin().opening.found());
  std::printf("built-in: opening upper %zu / lower %zu vertices, corners at %.1f / %.1f mm\n",
              builtin().opening.upper.size(), builtin().opening.lower.size(), builtin().corner(-1) * 1000,
              builtin().corner(1) * 1000);
  FACEFARM_REQUIRE_ICT();
  ASSERT_TRUE(ict().opening.found());
  std::printf("ICT: opening upper %zu / lower %zu vertices, corners at %.1f / %.1f mm\n", ict().opening.upper.size(),
              ict().opening.lower.size(), ict().corner(-1) * 1000, ict().corner(1) * 1000);
}

// The edges' motion on the scan and the built-in rig (the ICT rig printed beside them):
// midline value and the profile at 0.25 / 0.5 / 0.75 of the half width relative to the
// midline, and the mouth's width change (docs/expressions/lip_outline.md). The task's
// hypothesis was that the built-in bones lift the edge most at the midline and fall off
// toward the corners; measured, the built-in profile is the scan's within 0.15 (its edge
// rises 3-11 % more at the midline), so this test passed when it was written.
TEST(LipOutline, BuiltinLipEdgesMoveAcrossTheMouthAsTheScansDo) {
  REQUIRE_ICT_SHAPES();
  struct Case {
    std::vector<const char*> aus;
    bool upper;  // the raisers: the upper edge; the depressors: the lower edge
  };
  const std::vector<Case> cases = {{{"10"}, true},  {{"11"}, true},  {{"9"}, true},        {{"9", "10"}, true},
                                   {{"10", "11"}, true}, {{"15"}, false}, {{"16"}, false}, {{"15", "16"}, false}};
  for (const Case& c : cases) {
    std::string name;
    for (const char* a : c.aus) name += std::string(name.empty() ? "AU" : "+") + a;
    const auto scan = scan_motion(ict(), au_numbers(c.aus));
    const auto ict_rig = rig_motion(ict(), facefarm::test::aus_pose(c.aus));
    const auto built = rig_motion(builtin(), facefarm::test::aus_pose(c.aus));
    const Outline s = outline_of(ict(), scan), r = outline_of(ict(), ict_rig), b = outline_of(builtin(), built);
    std::printf("%-8s upper: scan %s | built-in %s | ICT rig midline %.2f mm\n", name.c_str(), profile(s.upper).c_str(),
                profile(b.upper).c_str(), r.upper[0] * 1000);
    std::printf("%-8s lower: scan %s | built-in %s | ICT rig midline %.2f mm\n", name.c_str(), profile(s.lower).c_str(),
                profile(b.lower).c_str(), r.lower[0] * 1000);
    const double ws = width_change(ict(), scan), wb = width_change(builtin(), built);
    std::printf("%-8s width: scan %+.2f mm | built-in %+.2f | ICT rig %+.2f\n", name.c_str(), ws * 1000, wb * 1000,
                width_change(ict(), ict_rig) * 1000);
    const double* want = c.upper ? s.upper : s.lower;
    const double* got = c.upper ? b.upper : b.lower;
    // Measured within 0.12 mm; 0.5 mm is a fifth of the built-in cage spacing at the corner.
    EXPECT_NEAR(wb, ws, 0.0005) << name << " width";
    if (name == "AU15") {
      // The corner depressor barely moves the lower edge's middle (scan 0.52 mm): compared
      // in millimetres, within 1 mm (measured worst 0.82 mm at 0.75: 3.91 against 3.09 down).
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(got[i], want[i], 0.001) << name << " at " << kAt[i];
      continue;
    }
    // Midline within 15 % of the scan (measured 3-11 %), the profile within 0.2 of the
    // scan's (worst 0.15: AU11 at 0.25, 1.15 against 1.00).
    EXPECT_NEAR(got[0] / want[0], 1.0, 0.15) << name << " midline";
    for (int i = 1; i < 4; ++i) EXPECT_NEAR(got[i] / got[0], want[i] / want[0], 0.2) << name << " at " << kAt[i];
  }
}

// The front view's opening under the raisers on the scan (ICT skin cage: dense, close to
// its limit surface) and on the built-in head's rendered surface (level 2; the cage
// printed beside it): top / bottom over the rest stomion in mm at 0 / 0.25 / 0.5 / 0.75 /
// 0.9 of the half width. The built-in opening is not a lens next to the scan's: its top at
// three quarters of the half width is 0.77 of its midline height (AU10 + AU11), the scan's
// 0.55; the built-in opening reaches 0.9 of the half width, the scan's closes before.
TEST(LipOutline, BuiltinOpeningUnderTheRaisersIsNoNarrowerThanTheScans) {
  REQUIRE_ICT_SHAPES();
  const std::vector<std::vector<const char*>> cases = {{"10"}, {"10", "11"}, {"9", "10"}, {"9", "10", "15"},
                                                       {"10", "11", "16"}, {"9", "10", "15", "16"}};
  auto row = [](Head& h, const std::vector<facefarm::test::Triangle>& tris, std::vector<Opening>* out) {
    std::string text;
    for (double u : {0.0, 0.25, 0.5, 0.75, 0.9}) {
      const Opening o = opening_in(tris, h, u);
      if (out) out->push_back(o);
      char buf[64];
      std::snprintf(buf, sizeof buf, " %5.1f/%5.1f", o.top * 1000, o.bottom * 1000);
      text += buf;
    }
    return text;
  };
  for (const auto& aus : cases) {
    std::string name;
    for (const char* a : aus) name += std::string(name.empty() ? "AU" : "+") + a;
    const fa::BonePose pose = facefarm::test::aus_pose(aus);
    std::vector<Opening> scan, built;
    std::printf("%-12s scan cage     %s\n", name.c_str(),
                row(ict(), cage_triangles(ict(), scan_motion(ict(), au_numbers(aus))), &scan).c_str());
    std::printf("%-12s built-in cage %s\n", name.c_str(),
                row(builtin(), cage_triangles(builtin(), rig_motion(builtin(), pose)), nullptr).c_str());
    std::printf("%-12s built-in L2   %s\n", name.c_str(),
                row(builtin_level2(), surface_triangles(builtin_level2(), pose), &built).c_str());
    // Open at the midline, within 2 mm of the scan's top there, and at 0.75 of the half
    // width at least the scan's share of its midline top, less 0.05.
    ASSERT_GT(built[0].height(), 0.003) << name;
    EXPECT_NEAR(built[0].top, scan[0].top, 0.002) << name;
    EXPECT_GE(built[3].top / built[0].top, scan[3].top / scan[0].top - 0.05) << name;
  }
  for (const char* e : {"anger", "disgust"})
    std::printf("%-12s built-in L2   %s\n", e,
                row(builtin_level2(), surface_triangles(builtin_level2(), facefarm::test::prototype_pose(e)), nullptr)
                    .c_str());
}

// The ICT rig's upper lip edge rises with the lip under the raisers, as the scans' does.
// The lip.upper landmark sits on the vermilion border, 10.7 mm straight from the inner
// edge but 18.4 mm round the lip's roll, beyond the bone's 17.7 mm radius: the edge had
// no lip weight and stayed on the gums (0.00 mm at the midline under AU9/10/11 against the
// scans' 4.6-6.7 mm) while the outer lip rose and rolled. The lip bones now reach their
// lip's inner edge through the flesh (rig.cpp).
TEST(LipOutline, IctUpperLipEdgeRisesWithTheLipAsTheScansDoes) {
  REQUIRE_ICT_SHAPES();
  for (const char* au : {"9E", "10E", "11E"}) {
    const Outline s = outline_of(ict(), scan_motion(ict(), au_numbers({au})));
    const Outline r = outline_of(ict(), rig_motion(ict(), facefarm::test::aus_pose({au})));
    std::printf("AU%s upper edge rise at 0 / 0.25 / 0.5 of the half width: rig %.2f %.2f %.2f mm, scan %.2f %.2f %.2f mm\n",
                au, r.upper[0] * 1000, r.upper[1] * 1000, r.upper[2] * 1000, s.upper[0] * 1000, s.upper[1] * 1000,
                s.upper[2] * 1000);
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(r.upper[i] / s.upper[i], 0.75) << "AU" << au << " at " << kAt[i];
      EXPECT_LE(r.upper[i] / s.upper[i], 1.25) << "AU" << au << " at " << kAt[i];
    }
  }
}
