// The built-in head's resting eye opening as a viewer sees it from the front: FACS's
// neutral face has the upper lid margin over the top 1-2 mm of the iris and no white of
// the eye above the iris (superior scleral show is the "stare" of AU5, which a viewer -
// and a classifier - reads as surprise or fear), the lower lid near the lower limbus.
// Measured by casting rays along +Y (into the face) at the limit surfaces of the skin
// and the globe (the cornea is transparent and not hit): which is met first.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "anim/head/head_builder.h"
#include "anim/head/head_limit.h"
#include "anim/head/head_shape.h"

namespace facefarm::anim {
namespace {

struct Hit {
  double y;
  SurfacePart part;
};

// Nearest hit (smallest y) of the ray (x, -inf, z) -> +Y with the quads of `m`: each quad
// split into two triangles, the test done in the XZ plane (barycentric), y interpolated.
std::optional<Hit> first_hit_along_y(const RefinedMesh& m, double x, double z) {
  std::optional<Hit> best;
  auto tri = [&](const Vec3& a, const Vec3& b, const Vec3& c, SurfacePart part) {
    const double d = (b.x - a.x) * (c.z - a.z) - (c.x - a.x) * (b.z - a.z);
    if (std::abs(d) < 1e-18) return;
    const double u = ((x - a.x) * (c.z - a.z) - (c.x - a.x) * (z - a.z)) / d;
    const double v = ((b.x - a.x) * (z - a.z) - (x - a.x) * (b.z - a.z)) / d;
    if (u < 0 || v < 0 || u + v > 1) return;
    const double y = a.y + u * (b.y - a.y) + v * (c.y - a.y);
    if (!best || y < best->y) best = Hit{y, part};
  };
  for (std::size_t q = 0; q < m.parts.size(); ++q) {
    const Vec3& a = m.positions[m.quads[4 * q]];
    const Vec3& b = m.positions[m.quads[4 * q + 1]];
    const Vec3& c = m.positions[m.quads[4 * q + 2]];
    const Vec3& e = m.positions[m.quads[4 * q + 3]];
    // Only the front half of each mesh faces the viewer's ray.
    if (std::max({a.y, b.y, c.y, e.y}) > 0.0) continue;
    tri(a, b, c, m.parts[q]);
    tri(a, c, e, m.parts[q]);
  }
  return best;
}

struct Opening {
  double iris_top = 0, iris_bottom = 0;  // iris extent on the pupil's vertical line, m (z from the eye centre)
  double lid_upper = 0, lid_lower = 0;   // lowest visible upper-lid skin / highest lower-lid skin there
  int sclera_above_iris = 0;             // rays over the iris's width that see sclera above it
};

// The left eye's opening at rest, seen from the front on the pupil's vertical line
// (steps of 0.05 mm), and the sclera visible above the iris over its width.
Opening measure_left_eye(const FaceModel& m) {
  const RefinedMesh* skin = nullptr;
  RefinedMesh skin_mesh, eye_mesh;
  for (const auto& mesh : m.meshes) {
    if (mesh.name == "skin") skin_mesh = refine_to_limit(mesh, 3);
    if (mesh.name == "eye.l") eye_mesh = refine_to_limit(mesh, 3);
  }
  skin = &skin_mesh;
  const Vec3 c = m.eye_centre_l;
  auto is_iris = [](SurfacePart p) { return p == SurfacePart::Iris || p == SurfacePart::Pupil; };
  Opening o;
  const double step = 0.00005;
  // Iris extent on the globe alone.
  for (double dz = 0; dz < 0.010; dz += step) {
    const auto h = first_hit_along_y(eye_mesh, c.x, c.z + dz);
    if (h && is_iris(h->part)) o.iris_top = dz;
    const auto l = first_hit_along_y(eye_mesh, c.x, c.z - dz);
    if (l && is_iris(l->part)) o.iris_bottom = -dz;
  }
  // Lid edges: the first skin met walking up (down) from the pupil.
  o.lid_upper = o.lid_lower = 0;
  for (double dz = 0; dz < 0.012; dz += step) {
    const auto e = first_hit_along_y(eye_mesh, c.x, c.z + dz);
    const auto s = first_hit_along_y(*skin, c.x, c.z + dz);
    if (s && (!e || s->y < e->y)) { o.lid_upper = dz; break; }
  }
  for (double dz = 0; dz < 0.012; dz += step) {
    const auto e = first_hit_along_y(eye_mesh, c.x, c.z - dz);
    const auto s = first_hit_along_y(*skin, c.x, c.z - dz);
    if (s && (!e || s->y < e->y)) { o.lid_lower = -dz; break; }
  }
  // Sclera above the iris: over the iris's central half-width (beside it, lateral to
  // where the lid crosses the limbus, real eyes show white too), rays above the iris line
  // of the globe that still meet the globe's sclera before any skin.
  for (double dx = -0.5 * o.iris_top; dx <= 0.5 * o.iris_top; dx += 0.0005) {
    const double top = std::sqrt(std::max(o.iris_top * o.iris_top - dx * dx, 0.0));
    for (double dz = top + step; dz < 0.012; dz += step) {
      const auto e = first_hit_along_y(eye_mesh, c.x + dx, c.z + dz);
      const auto s = first_hit_along_y(*skin, c.x + dx, c.z + dz);
      if (s && (!e || s->y < e->y)) break;
      if (e && e->part == SurfacePart::Sclera) ++o.sclera_above_iris;
    }
  }
  return o;
}

TEST(EyeAperture, RestingUpperLidCoversTheTopOfTheIrisAndShowsNoScleraAboveIt) {
  const FaceModel m = build_default_head(IdentitySpec{});
  const Opening o = measure_left_eye(m);
  const HeadShape s = make_head_shape(IdentitySpec{});
  // The globe's iris is the shape's (the sanity of the measurement itself).
  EXPECT_NEAR(o.iris_top, s.iris_radius, 0.0003);
  EXPECT_NEAR(o.iris_bottom, -s.iris_radius, 0.0003);
  const double cover_top = o.iris_top - o.lid_upper;
  const double lower_show = o.lid_lower - o.iris_bottom;  // > 0: the lid over the iris
  std::printf("iris %.2f / %.2f mm; upper lid edge %.2f mm (covers %.2f mm of the iris); "
              "lower lid edge %.2f mm (%.2f mm %s the lower limbus); sclera rays above the iris %d\n",
              o.iris_top * 1e3, o.iris_bottom * 1e3, o.lid_upper * 1e3, cover_top * 1e3,
              o.lid_lower * 1e3, std::abs(lower_show) * 1e3, lower_show >= 0 ? "above" : "below",
              o.sclera_above_iris);
  // FACS neutral: the upper lid margin over the top 1-2 mm of the iris.
  EXPECT_GE(cover_top, 0.0010);
  EXPECT_LE(cover_top, 0.0025);
  EXPECT_EQ(o.sclera_above_iris, 0);
  // The lower lid at the lower limbus: within 1 mm above it, no white below the iris
  // wider than 0.5 mm.
  EXPECT_GE(lower_show, -0.0005);
  EXPECT_LE(lower_show, 0.0010);
  // An open eye: the fissure at the pupil 8-11 mm (Farkas: ~10 mm).
  EXPECT_GT(o.lid_upper - o.lid_lower, 0.008);
  EXPECT_LT(o.lid_upper - o.lid_lower, 0.011);
}

}  // namespace
}  // namespace facefarm::anim
