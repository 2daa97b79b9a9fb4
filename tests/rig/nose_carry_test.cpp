// The nose base rises with the upper lip (anim/rig/nose_carry.h), on the built-in head's
// rest skin with only the three upper-lip landmark vertices moved: the profile's values
// where they are specified, and no effect when the lip does not rise far enough to fold.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "anim/head/head_builder.h"
#include "anim/rig/nose_carry.h"
#include "anim/rig/rig.h"

namespace fa = facefarm::anim;
using facefarm::Vec3;

namespace {

struct Fixture {
  fa::FaceModel model = fa::build_default_head(fa::IdentitySpec{});
  fa::Rig rig{model, fa::default_bone_radii()};
  fa::NoseCarry carry = fa::paint_nose_carry(model, rig);
  const std::vector<Vec3>& rest() const { return model.meshes[0].positions; }
  // The rest skin with the upper-lip landmark vertices raised by `rise` metres, carried.
  std::vector<Vec3> carried(double rise) const {
    std::vector<Vec3> skin = rest();
    for (int v : carry.lip_vertex) skin[v].z += rise;
    fa::apply_nose_carry(carry, rest(), skin);
    return skin;
  }
  // The midline skin vertex (within 2 mm of x = 0, at most 1 cm behind the lip landmark)
  // nearest in height to h above the lip.upper landmark, when within 2 mm of it.
  int midline_at(double h) const {
    const Vec3 lip = model.landmarks[*fa::bone_index("lip.upper")];
    int best = -1;
    for (std::size_t v = 0; v < rest().size(); ++v) {
      const Vec3& p = rest()[v];
      if (std::abs(p.x - lip.x) > 0.002 || std::abs(p.z - lip.z - h) > 0.002 || p.y > lip.y + 0.01) continue;
      if (best < 0 || std::abs(p.z - lip.z - h) < std::abs(rest()[best].z - lip.z - h)) best = static_cast<int>(v);
    }
    return best;
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

}  // namespace

TEST(NoseCarry, FindsTheSubnasaleAndTipOnTheBuiltInProfile) {
  const Fixture& f = fixture();
  // Adult proportions: subnasale 10-15 mm above the upper lip's vermilion, tip 20-30 mm.
  EXPECT_GT(f.carry.subnasale_height, 0.008);
  EXPECT_LT(f.carry.subnasale_height, 0.015);
  EXPECT_GT(f.carry.nose_tip_height, 0.020);
  EXPECT_LT(f.carry.nose_tip_height, 0.030);
  EXPECT_GT(f.carry.vertex.size(), 50u);
}

TEST(NoseCarry, SubnasaleRisesByTheScansShareOfTheLip) {
  const Fixture& f = fixture();
  const double rise = 0.2 * f.model.reference_length_m;  // past full_rise: the whole profile
  ASSERT_GT(rise, f.carry.full_rise);
  const std::vector<Vec3> skin = f.carried(rise);
  const double lip_z = f.model.landmarks[*fa::bone_index("lip.upper")].z;
  // The painted profile at the subnasale and half way up the philtrum (linear from 1 at the
  // lip to 0.65 at the subnasale, then smoothstep down over twice the subnasale-to-tip
  // height), and the rise it gives: share x blend (the synthetic skin has no own rise).
  for (double at : {1.0, 0.5}) {
    const int v = f.midline_at(at * f.carry.subnasale_height);
    ASSERT_GE(v, 0) << at;
    const auto it = std::find(f.carry.vertex.begin(), f.carry.vertex.end(), v);
    ASSERT_NE(it, f.carry.vertex.end()) << at;
    const std::size_t k = it - f.carry.vertex.begin();
    const double h = f.rest()[v].z - lip_z;
    const double above = (h - f.carry.subnasale_height) / (2 * (f.carry.nose_tip_height - f.carry.subnasale_height));
    const double expected = h <= f.carry.subnasale_height ? 1 - 0.35 * h / f.carry.subnasale_height
                                                          : 0.65 * (1 - above * above * (3 - 2 * above));
    EXPECT_NEAR(f.carry.share[k], expected, 1e-6) << "at " << 1e3 * h << " mm above the lip";
    EXPECT_GT(f.carry.blend[k], 0.5) << at;  // the front of the philtrum: mostly replaced
    EXPECT_NEAR((skin[v].z - f.rest()[v].z) / rise, f.carry.blend[k] * f.carry.share[k], 1e-6) << at;
  }
  // Never more than the lip itself, and only vertically.
  for (std::size_t v = 0; v < skin.size(); ++v) {
    EXPECT_LE(skin[v].z - f.rest()[v].z, rise + 1e-12);
    EXPECT_EQ(skin[v].x, f.rest()[v].x);
    EXPECT_EQ(skin[v].y, f.rest()[v].y);
  }
}

TEST(NoseCarry, DoesNothingBelowTheFoldingRiseOrWhenTheLipIsLowered) {
  const Fixture& f = fixture();
  for (double rise : {0.0, -0.01, 0.9 * f.carry.start_rise}) {
    const std::vector<Vec3> skin = f.carried(rise);
    int moved = 0;
    for (std::size_t v = 0; v < skin.size(); ++v) moved += skin[v].z != f.rest()[v].z;
    EXPECT_EQ(moved, rise == 0 ? 0 : 3) << "lip rise " << rise;  // only the three landmark vertices
  }
}
