// The built-in head: topology (closed, 2-manifold, oriented outwards, no degenerate
// faces), exact mirror symmetry, parts, landmarks on the limit surface, Farkas
// dimensions, identity parameters, and lips/lids that are separate at their seams.
#include <gtest/gtest.h>

#include "anim/core/geometry.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "anim/head/head_builder.h"
#include "anim/head/head_limit.h"
#include "anim/head/head_shape.h"
#include "tests/head/head_measure.h"

namespace facefarm::anim {
namespace {

const FaceModel& default_head() {
  static const FaceModel model = build_default_head(IdentitySpec{});
  return model;
}

const CageMesh& mesh_named(const FaceModel& m, const std::string& name) {
  for (const auto& mesh : m.meshes) {
    if (mesh.name == name) return mesh;
  }
  throw std::runtime_error("no mesh " + name);
}

// Faces as vertex lists.
std::vector<std::vector<int>> faces_of(const CageMesh& m) {
  std::vector<std::vector<int>> out;
  std::size_t off = 0;
  for (int n : m.face_sizes) {
    out.emplace_back(m.face_indices.begin() + off, m.face_indices.begin() + off + n);
    off += n;
  }
  return out;
}

TEST(HeadBuilder, HasTheExpectedMeshesAndMotions) {
  const auto& m = default_head();
  ASSERT_GE(m.meshes.size(), 7u);
  EXPECT_EQ(m.meshes[0].name, "skin");
  EXPECT_EQ(m.meshes[0].motion, CageMesh::Motion::Skinned);
  EXPECT_EQ(mesh_named(m, "eye.l").motion, CageMesh::Motion::Rigid);
  EXPECT_EQ(mesh_named(m, "eye.r").motion, CageMesh::Motion::Rigid);
  EXPECT_EQ(mesh_named(m, "cornea.l").motion, CageMesh::Motion::Rigid);
  EXPECT_EQ(mesh_named(m, "teeth.upper").motion, CageMesh::Motion::Rigid);
  EXPECT_EQ(mesh_named(m, "teeth.lower").motion, CageMesh::Motion::Jaw);
  // Quad-dominant skin: fewer than 1 % non-quads.
  const auto& skin = m.meshes[0];
  const auto quads = std::count(skin.face_sizes.begin(), skin.face_sizes.end(), 4);
  EXPECT_GT(double(quads), 0.99 * skin.face_sizes.size());
}

TEST(HeadBuilder, EveryMeshIsClosedTwoManifoldAndConsistentlyOriented) {
  for (const auto& mesh : default_head().meshes) {
    SCOPED_TRACE(mesh.name);
    std::map<std::pair<int, int>, int> directed;
    std::map<std::pair<int, int>, int> undirected;
    std::vector<int> used(mesh.positions.size(), 0);
    for (const auto& f : faces_of(mesh)) {
      for (std::size_t k = 0; k < f.size(); ++k) {
        const int a = f[k], b = f[(k + 1) % f.size()];
        ASSERT_GE(a, 0);
        ASSERT_LT(a, int(mesh.positions.size()));
        ++directed[{a, b}];
        ++undirected[{std::min(a, b), std::max(a, b)}];
        used[a] = 1;
      }
    }
    for (const auto& [e, n] : undirected) EXPECT_EQ(n, 2) << "edge " << e.first << "-" << e.second;
    for (const auto& [e, n] : directed) EXPECT_EQ(n, 1) << "directed edge " << e.first << "->" << e.second;
    EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0) << "unused vertices";
  }
}

TEST(HeadBuilder, EveryMeshEnclosesPositiveVolume) {
  // Divergence theorem over fan triangles: outward orientation gives V > 0.
  for (const auto& mesh : default_head().meshes) {
    SCOPED_TRACE(mesh.name);
    double volume = 0;
    for (const auto& f : faces_of(mesh)) {
      for (std::size_t k = 1; k + 1 < f.size(); ++k) {
        volume += dot(mesh.positions[f[0]], cross(mesh.positions[f[k]], mesh.positions[f[k + 1]])) / 6.0;
      }
    }
    EXPECT_GT(volume, 0.0);
  }
  // The skin volume of an adult head and neck stub: roughly 4-6 litres.
  double v = 0;
  const auto& skin = default_head().meshes[0];
  for (const auto& f : faces_of(skin)) {
    for (std::size_t k = 1; k + 1 < f.size(); ++k)
      v += dot(skin.positions[f[0]], cross(skin.positions[f[k]], skin.positions[f[k + 1]])) / 6.0;
  }
  EXPECT_GT(v, 0.0035);
  EXPECT_LT(v, 0.0065);
}

TEST(HeadBuilder, NoDegenerateFaces) {
  for (const auto& mesh : default_head().meshes) {
    SCOPED_TRACE(mesh.name);
    for (const auto& f : faces_of(mesh)) {
      std::set<int> distinct(f.begin(), f.end());
      ASSERT_EQ(distinct.size(), f.size());
      Vec3 area2{};
      for (std::size_t k = 1; k + 1 < f.size(); ++k) {
        area2 += cross(mesh.positions[f[k]] - mesh.positions[f[0]], mesh.positions[f[k + 1]] - mesh.positions[f[0]]);
      }
      EXPECT_GT(0.5 * length(area2), 1e-9) << "face area below 0.001 mm^2";  // m^2
      for (std::size_t k = 0; k < f.size(); ++k) {
        EXPECT_GT(length(mesh.positions[f[k]] - mesh.positions[f[(k + 1) % f.size()]]), 2e-5)
            << "edge shorter than 0.02 mm";
      }
    }
  }
}

// Brute-force mirror partner of each vertex of `a` among `b`'s vertices (x -> -x), or -1.
std::vector<int> partners(const CageMesh& a, const CageMesh& b, double tol) {
  std::vector<int> out(a.positions.size(), -1);
  for (std::size_t i = 0; i < a.positions.size(); ++i) {
    const Vec3 q{-a.positions[i].x, a.positions[i].y, a.positions[i].z};
    for (std::size_t j = 0; j < b.positions.size(); ++j) {
      if (length(b.positions[j] - q) <= tol) { out[i] = int(j); break; }
    }
  }
  return out;
}

void expect_mirror(const CageMesh& a, const CageMesh& b) {
  SCOPED_TRACE(a.name + " <-> " + b.name);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  const auto p = partners(a, b, 1e-6);
  ASSERT_EQ(std::count(p.begin(), p.end(), -1), 0) << "vertices without a mirror partner within 1e-6 m";
  // Faces map to faces (reversed winding) with the same part.
  std::map<std::set<int>, SurfacePart> faces_b;
  for (std::size_t f = 0; const auto& face : faces_of(b)) {
    faces_b[std::set<int>(face.begin(), face.end())] = b.face_parts[f++];
  }
  std::size_t f = 0;
  for (const auto& face : faces_of(a)) {
    std::set<int> mapped;
    for (int v : face) mapped.insert(p[v]);
    auto it = faces_b.find(mapped);
    ASSERT_NE(it, faces_b.end()) << "face " << f << " has no mirror face";
    EXPECT_EQ(it->second, a.face_parts[f]) << "face " << f;
    ++f;
  }
}

TEST(HeadBuilder, ExactlyMirrorSymmetric) {
  const auto& m = default_head();
  expect_mirror(m.meshes[0], m.meshes[0]);
  expect_mirror(mesh_named(m, "eye.l"), mesh_named(m, "eye.r"));
  expect_mirror(mesh_named(m, "cornea.l"), mesh_named(m, "cornea.r"));
  expect_mirror(mesh_named(m, "teeth.upper"), mesh_named(m, "teeth.upper"));
  expect_mirror(mesh_named(m, "teeth.lower"), mesh_named(m, "teeth.lower"));
  for (int b = 0; b < kBoneCount; ++b) {
    const Vec3 p = m.landmarks[b], q = m.landmarks[mirror_bone(b)];
    EXPECT_NEAR(p.x, -q.x, 1e-9) << kBoneNames[b];
    EXPECT_NEAR(p.y, q.y, 1e-9) << kBoneNames[b];
    EXPECT_NEAR(p.z, q.z, 1e-9) << kBoneNames[b];
  }
}

TEST(HeadBuilder, EveryPartIsPresent) {
  const auto& m = default_head();
  std::set<SurfacePart> skin(m.meshes[0].face_parts.begin(), m.meshes[0].face_parts.end());
  EXPECT_TRUE(skin.count(SurfacePart::Skin));
  EXPECT_TRUE(skin.count(SurfacePart::Lips));
  EXPECT_TRUE(skin.count(SurfacePart::MouthInterior));
  const auto& eye = mesh_named(m, "eye.l");
  std::set<SurfacePart> eye_parts(eye.face_parts.begin(), eye.face_parts.end());
  EXPECT_EQ(eye_parts, (std::set<SurfacePart>{SurfacePart::Sclera, SurfacePart::Iris, SurfacePart::Pupil}));
  const auto& cornea = mesh_named(m, "cornea.l");
  EXPECT_TRUE(std::all_of(cornea.face_parts.begin(), cornea.face_parts.end(),
                          [](SurfacePart p) { return p == SurfacePart::Cornea; }));
  for (const char* t : {"teeth.upper", "teeth.lower"}) {
    const auto& teeth = mesh_named(m, t);
    EXPECT_TRUE(std::all_of(teeth.face_parts.begin(), teeth.face_parts.end(),
                            [](SurfacePart p) { return p == SurfacePart::Teeth; }));
  }
  for (const auto& mesh : m.meshes) {
    EXPECT_EQ(mesh.face_parts.size(), mesh.face_sizes.size()) << mesh.name;
  }
}

TEST(HeadBuilder, SkinHasFaceVaryingUvsAndValidCreases) {
  const auto& skin = default_head().meshes[0];
  ASSERT_EQ(skin.face_uv_indices.size(), skin.face_indices.size());
  const int n_uv = int(skin.uvs.size() / 2);
  for (int i : skin.face_uv_indices) {
    ASSERT_GE(i, 0);
    ASSERT_LT(i, n_uv);
  }
  for (float u : skin.uvs) {
    EXPECT_GE(u, 0.0f);
    EXPECT_LE(u, 2.0f);
  }
  ASSERT_EQ(skin.crease_edges.size(), skin.crease_sharpness.size());
  EXPECT_GT(skin.crease_edges.size(), 50u);
}


TEST(HeadBuilder, LandmarksLieOnTheLimitSurface) {
  const auto& m = default_head();
  // Level-3 limit mesh: its facets deviate from the limit surface by far less than 0.1 mm.
  const RefinedMesh fine = refine_to_limit(m.meshes[0], 3);
  for (int b = 0; b < kBoneCount; ++b) {
    const Vec3 p = m.landmarks[b];
    double best = 1e9;
    for (std::size_t q = 0; q < fine.parts.size(); ++q) {
      const int* v = &fine.quads[q * 4];
      const Vec3& a = fine.positions[v[0]];
      if (length(a - p) > 0.005) continue;
      best = std::min(best, point_triangle_distance(p, a, fine.positions[v[1]], fine.positions[v[2]]));
      best = std::min(best, point_triangle_distance(p, a, fine.positions[v[2]], fine.positions[v[3]]));
    }
    EXPECT_LT(best, 0.0005) << kBoneNames[b] << " is " << best * 1e3 << " mm off the surface";
  }
}

TEST(HeadBuilder, LandmarksAreAtTheirAnatomicalPlaces) {
  const auto& m = default_head();
  auto L = [&](const char* name) { return m.landmarks[*bone_index(name)]; };
  for (int b = 0; b < kBoneCount; ++b) {
    if (bone_side(b) > 0) {
      EXPECT_GT(m.landmarks[b].x, 0.003) << kBoneNames[b];
    }
    if (bone_side(b) == 0) {
      EXPECT_NEAR(m.landmarks[b].x, 0.0, 1e-9) << kBoneNames[b];
    }
    EXPECT_LT(m.landmarks[b].y, 0.0) << kBoneNames[b] << " should be on the face (y < 0)";
  }
  // Vertical order down the face (metres, z up).
  EXPECT_GT(L("brow.inner.l").z, L("upperlid.l").z + 0.008);
  EXPECT_GT(L("brow.outer.l").z, L("upperlid.l").z + 0.005);
  EXPECT_GT(L("upperlid.l").z, L("lowerlid.l").z + 0.007);  // open fissure ~10 mm
  EXPECT_GT(L("lowerlid.l").z, L("cheek1.l").z + 0.008);
  EXPECT_GT(L("cheek1.l").z, L("cheek2.l").z + 0.015);
  EXPECT_GT(L("lip.upper").z, L("lip.bottom").z + 0.004);
  EXPECT_GT(L("lip.bottom").z, L("jaw").z + 0.02);
  // Lateral order: brow head medial of its tail; the lids over the pupil.
  EXPECT_LT(L("brow.inner.l").x, L("brow.outer.l").x - 0.015);
  EXPECT_NEAR(L("upperlid.l").x, m.eye_centre_l.x, 0.004);
  EXPECT_NEAR(L("lowerlid.l").x, m.eye_centre_l.x, 0.004);
  EXPECT_GT(L("lip.corner.l").x, L("lip.upper.l").x + 0.005);
  // The lids lie in front of the globe; the eyes are a pupil distance apart.
  EXPECT_LT(L("upperlid.l").y, -0.009);
  EXPECT_NEAR(m.reference_length_m, 0.063, 1e-9);
  EXPECT_NEAR(length(m.eye_centre_l - m.eye_centre_r), m.reference_length_m, 1e-12);
}

TEST(HeadBuilder, FarkasDimensionsOfTheNormHead) {
  // Norms (adult, Farkas): eu-eu 150, n-gn 120, ex-ex 90, en-en 32, ch-ch 50, al-al 35 mm.
  const auto d = test::measure_head(default_head().meshes[0]);
  EXPECT_NEAR(d.eu_eu, 0.150, 0.005);
  EXPECT_NEAR(d.n_gn, 0.120, 0.005);
  EXPECT_NEAR(d.ex_ex, 0.090, 0.003);
  EXPECT_NEAR(d.en_en, 0.032, 0.003);
  EXPECT_NEAR(d.ch_ch, 0.050, 0.003);
  EXPECT_NEAR(d.al_al, 0.035, 0.004);
}

TEST(HeadBuilder, IdentityParametersChangeTheFaceInTheirDirection) {
  const auto base = test::measure_head(default_head().meshes[0]);
  auto with = [](auto set) {
    IdentitySpec id;
    set(id);
    return build_default_head(id);
  };
  {
    const auto m = with([](IdentitySpec& id) { id.face_width = 1.15; });
    const auto d = test::measure_head(m.meshes[0]);
    EXPECT_GT(d.eu_eu, base.eu_eu + 0.004);
    EXPECT_GT(d.ch_ch, base.ch_ch + 0.003);
  }
  {
    const auto m = with([](IdentitySpec& id) { id.face_height = 1.1; });
    EXPECT_GT(test::measure_head(m.meshes[0]).n_gn, base.n_gn + 0.006);
  }
  {
    const auto m = with([](IdentitySpec& id) { id.eye_spacing = 1.1; });
    const auto d = test::measure_head(m.meshes[0]);
    EXPECT_GT(d.ex_ex, base.ex_ex + 0.004);
    EXPECT_GT(d.en_en, base.en_en + 0.004);
    EXPECT_NEAR(m.reference_length_m, 0.0693, 1e-9);
  }
  {
    const auto m = with([](IdentitySpec& id) { id.nose_width = 1.25; });
    EXPECT_GT(test::measure_head(m.meshes[0]).al_al, base.al_al + 0.004);
  }
  const auto& b0 = default_head();
  auto lm = [](const FaceModel& m, const char* n) { return m.landmarks[*bone_index(n)]; };
  {
    // Fuller lips protrude further and are taller.
    const auto m = with([](IdentitySpec& id) { id.lip_fullness = 1.4; });
    EXPECT_LT(lm(m, "lip.upper").y, lm(b0, "lip.upper").y - 0.001);
    EXPECT_LT(lm(m, "lip.bottom").y, lm(b0, "lip.bottom").y - 0.001);
  }
  // Skin points of the limit surface: the frontmost midline point (pronasale), the widest
  // point at the jaw angle, the frontmost point of the brow.
  auto extreme = [](const FaceModel& m, auto score, auto keep) {
    const RefinedMesh fine = refine_to_limit(m.meshes[0], 2);
    Vec3 best{};
    double s_best = -1e9;
    for (const auto& p : fine.positions) {
      if (!keep(p)) continue;
      if (score(p) > s_best) { s_best = score(p); best = p; }
    }
    return best;
  };
  {
    // Nasal length n-prn: nasion to pronasale (the frontmost midline point of the nose).
    auto nasal_length = [&](const FaceModel& m) {
      const Vec3 prn = extreme(m, [](const Vec3& p) { return -p.y; },
                               [](const Vec3& p) { return std::abs(p.x) < 1e-9 && p.z > -0.05 && p.z < 0.0; });
      return length(prn - test::measure_head(m.meshes[0]).nasion);
    };
    const auto m = with([](IdentitySpec& id) { id.nose_length = 1.2; });
    EXPECT_GT(nasal_length(m), nasal_length(b0) + 0.0012);
  }
  {
    auto jaw_half_width = [&](const FaceModel& m) {
      return extreme(m, [](const Vec3& p) { return p.x; },
                     [](const Vec3& p) { return p.z < -0.08 && p.z > -0.095 && p.y > 0.02 && p.y < 0.06; }).x;
    };
    const auto m = with([](IdentitySpec& id) { id.jaw_width = 1.2; });
    EXPECT_GT(jaw_half_width(m), jaw_half_width(b0) + 0.003);
  }
  {
    auto brow_front = [&](const FaceModel& m) {
      return extreme(m, [](const Vec3& p) { return -p.y; },
                     [](const Vec3& p) { return std::abs(p.x - 0.03) < 0.003 && p.z > 0.012 && p.z < 0.03; }).y;
    };
    const auto m = with([](IdentitySpec& id) { id.brow_ridge = 1.5; });
    EXPECT_LT(brow_front(m), brow_front(b0) - 0.001);
  }
}

// Vertices of the sharp (>= 2) crease loops inside a height band: the rims of the eye
// fissures or the mouth.
std::vector<int> rim_vertices(const CageMesh& skin, double zmin, double zmax, double xsign) {
  std::set<int> out;
  for (std::size_t k = 0; k < skin.crease_edges.size(); ++k) {
    if (skin.crease_sharpness[k] < 1.99f) continue;
    for (int v : {skin.crease_edges[k].first, skin.crease_edges[k].second}) {
      const Vec3& p = skin.positions[v];
      if (p.z > zmin && p.z < zmax && p.x * xsign >= 0) out.insert(v);
    }
  }
  return {out.begin(), out.end()};
}

// The rim is one loop whose two rows (upper, lower) are separate vertices: every rim vertex
// has a partner on the other row within `gap` metres, and no face outside the pocket
// joins the rows (the opening can part).
void expect_separate_rows(const CageMesh& skin, const std::vector<int>& rim, double gap,
                          std::size_t min_vertices) {
  ASSERT_GE(rim.size(), min_vertices);
  ASSERT_EQ(rim.size() % 2, 0u);
  const std::set<int> rim_set(rim.begin(), rim.end());
  // Each rim vertex has exactly two rim neighbours along crease edges: a single cycle.
  std::map<int, int> degree;
  for (std::size_t k = 0; k < skin.crease_edges.size(); ++k) {
    const auto [a, b] = skin.crease_edges[k];
    if (skin.crease_sharpness[k] >= 1.99f && rim_set.count(a) && rim_set.count(b)) { ++degree[a]; ++degree[b]; }
  }
  for (int v : rim) EXPECT_EQ(degree[v], 2) << "rim vertex " << v;
  // Pair across the seam: nearest other rim vertex that is not a crease neighbour along the row.
  for (int v : rim) {
    double best = 1e9;
    for (int w : rim) {
      if (w == v) continue;
      const Vec3 d = skin.positions[w] - skin.positions[v];
      // Across the seam means mostly vertical separation.
      if (std::abs(d.z) < 1e-7 || std::abs(d.x) > 0.0015) continue;
      best = std::min(best, length(d));
    }
    EXPECT_LT(best, gap) << "rim vertex " << v << " has no partner across the seam";
    EXPECT_GT(best, 0.0) << "rim vertex " << v << " is shared";
  }
}

TEST(HeadBuilder, LipsAreSeparateRowsMeetingAtTheSeam) {
  const auto& skin = default_head().meshes[0];
  const auto rim = rim_vertices(skin, -0.09, -0.05, 0);
  // Upper and lower rows of 19 vertices each, nearly coincident (lips closed).
  expect_separate_rows(skin, rim, 0.0006, 30);
}

TEST(HeadBuilder, NamedSeamRowsAreDisjointAndMeet) {
  const auto& skin = default_head().meshes[0];
  for (const auto& [upper_name, lower_name, gap] :
       {std::tuple{"mouth.seam.upper", "mouth.seam.lower", 0.0005},
        std::tuple{"eye.l.margin.upper", "eye.l.margin.lower", 0.0125},
        std::tuple{"eye.r.margin.upper", "eye.r.margin.lower", 0.0125}}) {
    SCOPED_TRACE(upper_name);
    ASSERT_TRUE(skin.vertex_sets.count(upper_name));
    ASSERT_TRUE(skin.vertex_sets.count(lower_name));
    const auto& up = skin.vertex_sets.at(upper_name);
    const auto& lo = skin.vertex_sets.at(lower_name);
    ASSERT_EQ(up.size(), lo.size());
    ASSERT_GE(up.size(), 9u);
    std::set<int> u(up.begin(), up.end());
    for (int v : lo) EXPECT_FALSE(u.count(v)) << "vertex " << v << " shared by both rows";
    // Row k above meets row k below at the corners (< 1 mm) and is never farther apart
    // than `gap` (lips: closed; lids: the open fissure).
    EXPECT_LT(length(skin.positions[up.front()] - skin.positions[lo.front()]), 0.001);
    EXPECT_LT(length(skin.positions[up.back()] - skin.positions[lo.back()]), 0.001);
    for (std::size_t k = 0; k < up.size(); ++k) {
      EXPECT_LT(length(skin.positions[up[k]] - skin.positions[lo[k]]), gap) << k;
      EXPECT_GT(length(skin.positions[up[k]] - skin.positions[lo[k]]), 5e-5) << k;
    }
  }
}

TEST(HeadBuilder, ClosedLipsTouchWithoutCrossing) {
  // Limit surface at the seam: the upper lip's row stays above the lower lip's, < 0.3 mm.
  const auto& skin = default_head().meshes[0];
  const auto lim = cage_limit_positions(skin);
  const auto& up = skin.vertex_sets.at("mouth.seam.upper");
  const auto& lo = skin.vertex_sets.at("mouth.seam.lower");
  for (std::size_t k = 0; k < up.size(); ++k) {
    const double gap = lim[up[k]].z - lim[lo[k]].z;
    EXPECT_GT(gap, 0.0) << k;
    EXPECT_LT(gap, 0.0003) << k;
  }
}

TEST(HeadBuilder, LidMarginsHugTheGlobeWithoutGaps) {
  // Limit surfaces: the lid margins over the globe (within 8 mm of the pupil axis) lie
  // within 0.6 mm of the sclera or cornea and never inside them.
  const auto& m = default_head();
  const auto& skin = m.meshes[0];
  const auto lim = cage_limit_positions(skin);
  std::vector<Vec3> globe = refine_to_limit(mesh_named(m, "eye.l"), 3).positions;
  for (const auto& p : refine_to_limit(mesh_named(m, "cornea.l"), 3).positions) globe.push_back(p);
  int checked = 0;
  for (const char* set : {"eye.l.margin.upper", "eye.l.margin.lower"}) {
    for (int v : skin.vertex_sets.at(set)) {
      const Vec3 p = lim[v];
      if (std::abs(p.x - m.eye_centre_l.x) > 0.008) continue;
      const Vec3* nearest = &globe[0];
      for (const auto& q : globe) {
        if (length(q - p) < length(*nearest - p)) nearest = &q;
      }
      EXPECT_LT(length(*nearest - p), 0.0006) << set << " vertex " << v;
      EXPECT_GT(length(p - m.eye_centre_l), length(*nearest - m.eye_centre_l) - 0.00005)
          << set << " vertex " << v << " inside the eye";
      ++checked;
    }
  }
  EXPECT_GE(checked, 8);
}

TEST(HeadBuilder, LidMarginsAreSeparateAboveAndBelowTheFissure) {
  const auto& m = default_head();
  const auto& skin = m.meshes[0];
  const auto rim = rim_vertices(skin, -0.012, 0.012, 1);
  ASSERT_GE(rim.size(), 14u);
  // Open eye: the rows are ~10 mm apart over the pupil, and meet (< 1 mm) at the canthi.
  double max_gap = 0;
  for (int v : rim) {
    for (int w : rim) {
      const Vec3 a = skin.positions[v], b = skin.positions[w];
      if (std::abs(a.x - b.x) < 1e-9 && v != w) max_gap = std::max(max_gap, std::abs(a.z - b.z));
    }
  }
  EXPECT_GT(max_gap, 0.008);
  // The margins rest on the globe: every rim vertex within 1 mm of the eyeball sphere or
  // outside it (never inside the eye).
  const double R = 0.012;
  for (int v : rim) {
    const double r = length(skin.positions[v] - m.eye_centre_l);
    EXPECT_GT(r, R) << "rim vertex " << v << " inside the eyeball";
  }
}


TEST(HeadBuilder, ExtremeIdentitiesStayClosedSymmetricAndInside) {
  // Corners of the scene parser's identity bounds (renderer/scene/face_section.cpp).
  IdentitySpec small{0.7, 0.7, 1.5, 0.6, 0.7, 1.8, 1.15, 2.0};
  IdentitySpec large{1.3, 1.3, 0.6, 1.5, 1.3, 0.5, 0.85, 0.0};
  // Interiors may graze the outer surface by this much (the norm: 0.3 mm; at the extreme
  // corners the narrowest noses let the nostril canals come within ~1.2 mm outside).
  for (const auto& [id, interior_tolerance] :
       {std::pair{IdentitySpec{}, 0.0003}, std::pair{small, 0.0015}, std::pair{large, 0.0015}}) {
    const FaceModel m = build_default_head(id);
    const auto& skin = m.meshes[0];
    // Closed and consistently oriented.
    std::map<std::pair<int, int>, int> directed;
    for (const auto& f : faces_of(skin)) {
      for (std::size_t k = 0; k < f.size(); ++k) ++directed[{f[k], f[(k + 1) % f.size()]}];
    }
    for (const auto& [e, n] : directed) {
      ASSERT_EQ(n, 1);
      ASSERT_EQ(directed.count({e.second, e.first}), 1u);
    }
    const auto p = partners(skin, skin, 1e-6);
    EXPECT_EQ(std::count(p.begin(), p.end(), -1), 0);
    // The mouth bag and nostril canals stay inside the head.
    const HeadShape shape = make_head_shape(id);
    std::size_t off = 0;
    for (std::size_t f = 0; f < skin.face_sizes.size(); ++f) {
      if (skin.face_parts[f] == SurfacePart::MouthInterior) {
        for (int k = 0; k < skin.face_sizes[f]; ++k) {
          const Vec3& v = skin.positions[skin.face_indices[off + k]];
          EXPECT_LT(head_field(shape, v), interior_tolerance) << "mouth/nostril interior vertex outside the skin";
        }
      }
      off += skin.face_sizes[f];
    }
    // Landmarks still on the limit surface (nearest level-3 limit vertex within 1 mm).
    const RefinedMesh fine = refine_to_limit(skin, 3);
    for (int b = 0; b < kBoneCount; ++b) {
      double best = 1e9;
      for (const auto& q : fine.positions) best = std::min(best, length(q - m.landmarks[b]));
      EXPECT_LT(best, 0.001) << kBoneNames[b];
    }
  }
}

}  // namespace
}  // namespace facefarm::anim
