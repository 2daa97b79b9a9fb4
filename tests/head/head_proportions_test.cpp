// The built-in head's proportions as a bust (issue 11): head length, the cranium's and
// the face's widths, the neck's circumference, inclination and the chin-neck angle
// within adult male norms (Farkas 1994), and no step where the face meets the skull
// between the temple and the cheek, measured against the ICT-FaceKit scan (a real head)
// the same way. Measured on the skin's level-2 limit surface (tests/head/head_sections.h).
#include <gtest/gtest.h>

#include <cstdio>

#include "anim/head/head_builder.h"
#include "anim/rig/face_pipeline.h"
#include "tests/head/head_sections.h"
#include "tests/head/ict_head.h"
#include "tests/rig/rig_test_util.h"

namespace facefarm::anim {
namespace {

using test::Tri;

const CageMesh& skin_of(const FaceModel& m) {
  for (const auto& c : m.meshes)
    if (c.name == "skin") return c;
  throw std::runtime_error("no skin mesh");
}

const std::vector<Tri>& builtin_tris() {
  static const std::vector<Tri> t = [] {
    const FaceModel model = build_default_head(IdentitySpec{});
    return test::limit_triangles(skin_of(model), 2);
  }();
  return t;
}

void print(const char* who, const test::HeadProportions& m) {
  std::printf("%s: v %.1f above the eyes, g-op %.1f eu-eu %.1f ft-ft %.1f zy-zy %.1f go-go %.1f mm, neck %.1f mm around, "
              "inclined %.1f deg, cervicomental %.1f deg\n",
              who, m.vertex_z * 1e3, m.g_op * 1e3, m.eu_eu * 1e3, m.ft_ft * 1e3, m.zy_zy * 1e3, m.go_go * 1e3,
              m.neck_circumference * 1e3, m.neck_inclination_deg, m.cervicomental_deg);
}

double worst_dent(const std::vector<Tri>& t) {
  double worst = 0;
  for (double z = 0.025; z >= -0.0251; z -= 0.005) {
    const double d = test::temple_cheek_dent(t, z);
    std::printf("  dent at z %+.0f mm: %.2f mm\n", z * 1e3, d * 1e3);
    worst = std::max(worst, d);
  }
  return worst;
}

TEST(HeadProportions, BuiltInHeadWithinAdultNorms) {
  const auto m = test::measure_proportions(builtin_tris());
  print("built-in", m);
  // Head height v-gn 231 +- 8 mm (Farkas) with gn 113.5 mm under the eyes.
  EXPECT_GE(m.vertex_z, 0.105); EXPECT_LE(m.vertex_z, 0.123);
  EXPECT_GE(m.g_op, 0.188); EXPECT_LE(m.g_op, 0.199);
  EXPECT_NEAR(m.eu_eu, 0.149, 0.003);
  EXPECT_GE(m.ft_ft, 0.108); EXPECT_LE(m.ft_ft, 0.117);
  EXPECT_GE(m.zy_zy, 0.133); EXPECT_LE(m.zy_zy, 0.142);
  EXPECT_GE(m.go_go, 0.095); EXPECT_LE(m.go_go, 0.107);
  EXPECT_GE(m.neck_circumference, 0.365); EXPECT_LE(m.neck_circumference, 0.405);
  EXPECT_GE(m.neck_inclination_deg, 8.0); EXPECT_LE(m.neck_inclination_deg, 22.0);
  EXPECT_GE(m.cervicomental_deg, 105.0); EXPECT_LE(m.cervicomental_deg, 125.0);
}


// The reference the built-in is held to, measured the same way (ICT at IPD 63 mm:
// g-op 193.5, eu-eu 155.7, ft-ft 120.1, zy-zy 143.9, go-go 100.5 mm, neck 397 mm around,
// cervicomental 129 deg; its scan leans the neck 26 deg, the head a little chin-down).
TEST(HeadProportions, IctHeadMeasuresAsARealHead) {
  FACEFARM_REQUIRE_ICT();
  const auto t = test::ict_skin_triangles();
  ASSERT_GT(t.size(), 1000u);
  const auto m = test::measure_proportions(t);
  print("ICT", m);
  EXPECT_NEAR(m.g_op, 0.1935, 0.002);
  EXPECT_NEAR(m.go_go, 0.1005, 0.002);
  EXPECT_NEAR(m.cervicomental_deg, 129.0, 2.0);
  const double dent = worst_dent(t);
  std::printf("ICT worst dent %.2f mm\n", dent * 1e3);
  EXPECT_NEAR(dent, 1.03e-3, 0.05e-3);
}

// The bound is the ICT scan's: 1.03 mm at worst over the same sections (at the cheek,
// 25 mm under the eyes; 0.28-0.92 mm elsewhere). The built-in head measured 1.09 mm at
// 15 mm above the eyes where its face ellipsoid met the skull with a 20 mm blend.
TEST(HeadProportions, NoStepFromTheTempleToTheCheek) {
  const double worst = worst_dent(builtin_tris());
  std::printf("built-in worst dent %.2f mm\n", worst * 1e3);
  EXPECT_LT(worst, 1.0e-3);
}

}  // namespace
}  // namespace facefarm::anim
