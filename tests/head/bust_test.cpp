// The built-in bust and the skin's colour map: the garment's limit surface has no
// self-intersections and hides where the neck ends (every skin point below the collar
// is inside the collar's lip), and the colour-variation map has its values at known
// sites (redder cheeks and nose tip, paler forehead, untouched at the back of the head,
// the beard shadow only when asked for and never on the lips).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "anim/head/head_builder.h"
#include "anim/head/head_limit.h"
#include "tests/head/triangle_checks.h"
#include "anim/model/bones.h"
#include "anim/rig/skin_colour.h"

namespace facefarm::anim {
namespace {

const FaceModel& head() {
  static const FaceModel model = build_default_head(IdentitySpec{});
  return model;
}

const CageMesh& mesh_named(const std::string& name) {
  for (const auto& m : head().meshes)
    if (m.name == name) return m;
  throw std::runtime_error("no mesh " + name);
}

using test::segment_hits_triangle;

TEST(Bust, GarmentHasNoSelfIntersections) {
  const RefinedMesh r = refine_to_limit(mesh_named("garment"), 1);
  std::vector<std::array<int, 3>> tris;
  for (std::size_t q = 0; q + 3 < r.quads.size(); q += 4) {
    tris.push_back({r.quads[q], r.quads[q + 1], r.quads[q + 2]});
    tris.push_back({r.quads[q], r.quads[q + 2], r.quads[q + 3]});
  }
  ASSERT_GT(tris.size(), 500u);
  int hits = 0;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    for (std::size_t j = 0; j < tris.size(); ++j) {
      if (i == j) continue;
      const auto& A = tris[i];
      const auto& B = tris[j];
      bool shares = false;
      for (int a : A)
        for (int b : B) shares = shares || a == b || length(r.positions[a] - r.positions[b]) < 1e-12;
      if (shares) continue;
      for (int k = 0; k < 3; ++k) {
        if (segment_hits_triangle(r.positions[A[k]], r.positions[A[(k + 1) % 3]], r.positions[B[0]],
                                  r.positions[B[1]], r.positions[B[2]]))
          ++hits;
      }
    }
  }
  EXPECT_EQ(hits, 0);
}

// The neck's cut and the skin below the collar are inside the garment: every skin limit
// point below the collar's top lies inside the collar lip's cross-section.
TEST(Bust, GarmentHidesTheEndOfTheNeck) {
  const CageMesh& g = mesh_named("garment");
  const int segments = 32;
  // Ring 1 of the cage (after the top pole and ring 0) is the collar's lip.
  std::vector<Vec3> lip(g.positions.begin() + 1 + segments, g.positions.begin() + 1 + 2 * segments);
  const double collar_z = lip[0].z;
  auto inside_lip = [&](const Vec3& p) {  // point in polygon, (x, y) plane
    bool in = false;
    for (int i = 0, j = segments - 1; i < segments; j = i++) {
      const Vec3 &a = lip[i], &b = lip[j];
      if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
    }
    return in;
  };
  const auto limit = cage_limit_positions(head().meshes[0]);
  int below = 0;
  double lowest = 1;
  for (const Vec3& p : limit) {
    lowest = std::min(lowest, p.z);
    if (p.z > collar_z - 0.004) continue;
    ++below;
    EXPECT_TRUE(inside_lip(p)) << p.x << " " << p.y << " " << p.z;
  }
  EXPECT_GT(below, 20);              // the neck does reach under the collar
  EXPECT_LT(lowest, collar_z - 0.01);  // and ends well below it
  // And the garment reaches the shoulders: biacromial width 350-430 mm.
  double half_width = 0;
  for (const Vec3& p : g.positions) half_width = std::max(half_width, std::abs(p.x));
  EXPECT_GT(2 * half_width, 0.35);
  EXPECT_LT(2 * half_width, 0.43);
}

TEST(SkinColour, ValuesAtKnownSites) {
  const FaceModel& m = head();
  const SkinColourSites s = skin_colour_sites(m);
  const SkinColourOptions on{1.0, 0.0};
  auto redness = [](const std::array<float, 3>& t) { return t[0] / t[1]; };
  // Nose tip: the most anterior point, near the midline, between eyes and mouth.
  EXPECT_LT(s.nose_tip.y, -0.04);
  EXPECT_LT(std::abs(s.nose_tip.x), 0.005);
  const auto cheek = skin_colour_at(s, s.cheek_l, on);
  const auto nose = skin_colour_at(s, s.nose_tip, on);
  EXPECT_GT(redness(cheek), 1.15);
  EXPECT_GT(redness(nose), 1.15);
  EXPECT_LE(cheek[0], 1.1f);
  // Forehead, 40 mm above the inner brows: paler (every channel up, blue most).
  const auto forehead = skin_colour_at(s, s.brow + Vec3{0, 0.004, 0.040}, on);
  EXPECT_GT(forehead[1], 1.03f);
  EXPECT_GT(forehead[2], forehead[0]);
  // Back of the head: untouched.
  const auto back = skin_colour_at(s, Vec3{0, 0.17, 0.03}, on);
  for (float c : back) EXPECT_NEAR(c, 1.0f, 2e-3f);
  // Off: exactly 1 everywhere.
  for (float c : skin_colour_at(s, s.cheek_l, SkinColourOptions{0.0, 0.0})) EXPECT_EQ(c, 1.0f);
  EXPECT_TRUE(skin_colour_of_cage(m, SkinColourOptions{0.0, 0.0}).empty());
  // Beard shadow: the chin darkens (all channels, blue least), the lips do not, the
  // forehead does not.
  const Vec3 chin = m.landmarks[*bone_index("jaw")] + Vec3{0, 0, 0.004};
  const auto chin_off = skin_colour_at(s, chin, on);
  const auto chin_beard = skin_colour_at(s, chin, SkinColourOptions{1.0, 1.0});
  for (int c = 0; c < 3; ++c) EXPECT_LT(chin_beard[c], 0.85f * chin_off[c]);
  EXPECT_GT(chin_beard[2] / chin_off[2], chin_beard[0] / chin_off[0]);
  const auto lips_beard = skin_colour_at(s, s.mouth, SkinColourOptions{1.0, 1.0});
  const auto lips_off = skin_colour_at(s, s.mouth, on);
  EXPECT_GT(lips_beard[1], 0.95f * lips_off[1]);
  const auto fh_beard = skin_colour_at(s, s.brow + Vec3{0, 0.004, 0.040}, SkinColourOptions{1.0, 1.0});
  for (int c = 0; c < 3; ++c) EXPECT_EQ(fh_beard[c], forehead[c]);
}

}  // namespace
}  // namespace facefarm::anim
