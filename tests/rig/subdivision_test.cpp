#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "anim/rig/face_pipeline.h"
#include "anim/head/head_builder.h"
#include "anim/import/mesh_io.h"
#include "anim/rig/subdivision.h"
#include "rig_test_util.h"

namespace fa = facefarm::anim;
using facefarm::Vec3;

namespace {

// Each undirected edge of the triangles, keyed by surface vertex (so UV-seam copies of
// one point count as one vertex), with how many triangles use it.
std::map<std::pair<int, int>, int> edge_uses(const fa::FrameMesh& m, const std::vector<int>& surface) {
  std::map<std::pair<int, int>, int> uses;
  for (std::size_t t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      int a = surface[m.triangles[3 * t + k]], b = surface[m.triangles[3 * t + (k + 1) % 3]];
      if (a > b) std::swap(a, b);
      ++uses[{a, b}];
    }
  return uses;
}

}  // namespace

TEST(Subdivision, CubeLimitCornerIsAtHalf) {
  // Catmull-Clark limit of a valence-3 corner: (n^2 v + 4 sum(e) + sum(f)) / (n (n + 5))
  // = (9 (1,1,1) + 4 (1,1,1) - (1,1,1)) / 24 = (0.5, 0.5, 0.5) for the cube [-1, 1]^3.
  const fa::CageMesh cube = facefarm::test::cube_cage();
  for (int level = 1; level <= 3; ++level) {
    fa::Subdivider s(cube, level);
    fa::FrameMesh m = s.topology();
    s.evaluate(cube.positions, m);
    double best = 1e9;
    for (std::size_t v = 0; v < m.vertex_count(); ++v)
      best = std::min(best, std::hypot(m.positions[3 * v] - 0.5, m.positions[3 * v + 1] - 0.5, m.positions[3 * v + 2] - 0.5));
    EXPECT_LT(best, 1e-6) << "level " << level;
    // 6 quads -> 6 * 4^L quads -> 2 triangles each; 2 triangles per part-1 child.
    EXPECT_EQ(m.triangle_count(), 12u << (2 * level));
    EXPECT_EQ(std::count(m.parts.begin(), m.parts.end(), fa::SurfacePart::Lips), 2 << (2 * level));
  }
}

TEST(Subdivision, CreasedCubeKeepsItsCorners) {
  // Every edge infinitely sharp (for the levels used): a vertex with three sharp edges
  // is a corner and stays put, so (1, 1, 1) is on the limit surface; the uncreased
  // cube's corner goes to (0.5, 0.5, 0.5) instead (test above).
  fa::CageMesh cube = facefarm::test::cube_cage();
  for (std::size_t f = 0; f < cube.face_count(); ++f)
    for (int k = 0; k < 4; ++k) {
      const int a = cube.face_indices[4 * f + k], b = cube.face_indices[4 * f + (k + 1) % 4];
      if (a < b) {
        cube.crease_edges.push_back({a, b});
        cube.crease_sharpness.push_back(10.f);
      }
    }
  ASSERT_EQ(cube.crease_edges.size(), 12u);
  fa::Subdivider s(cube, 2);
  fa::FrameMesh m = s.topology();
  s.evaluate(cube.positions, m);
  double best = 1e9;
  for (std::size_t v = 0; v < m.vertex_count(); ++v)
    best = std::min(best, std::hypot(m.positions[3 * v] - 1.0, m.positions[3 * v + 1] - 1.0, m.positions[3 * v + 2] - 1.0));
  EXPECT_LT(best, 1e-6);
}

TEST(Subdivision, CubeLimitNormalsPointOutwardAndAreUnit) {
  const fa::CageMesh cube = facefarm::test::cube_cage();
  fa::Subdivider s(cube, 2);
  fa::FrameMesh m = s.topology();
  s.evaluate(cube.positions, m);
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    const Vec3 p{m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
    const Vec3 n{m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]};
    EXPECT_NEAR(facefarm::length(n), 1.0, 1e-5);
    EXPECT_GT(facefarm::dot(n, facefarm::normalize(p)), 0.5) << v;  // convex: outward
  }
}

TEST(Subdivision, ZeroLevelIsTheCageTriangulated) {
  const fa::CageMesh cube = facefarm::test::cube_cage();
  fa::Subdivider s(cube, 0);
  fa::FrameMesh m = s.topology();
  s.evaluate(cube.positions, m);
  EXPECT_EQ(m.vertex_count(), 8u);
  EXPECT_EQ(m.triangle_count(), 12u);
  EXPECT_FLOAT_EQ(m.positions[0], -1.f);
}

TEST(Subdivision, BuiltinHeadLimitSurfaceIsWatertight) {
  const fa::FaceModel head = fa::build_default_head({});
  for (const fa::CageMesh& cage : head.meshes) {
    fa::Subdivider s(cage, 2);
    fa::FrameMesh m = s.topology();
    s.evaluate(cage.positions, m);
    ASSERT_GT(m.triangle_count(), 0u);
    // Closed 2-manifold: every edge shared by exactly two triangles.
    for (const auto& [edge, n] : edge_uses(m, s.surface_vertex()))
      ASSERT_EQ(n, 2) << cage.name << " edge " << edge.first << "-" << edge.second;
    for (float x : m.positions) ASSERT_TRUE(std::isfinite(x));
  }
}

TEST(Subdivision, IctSkinHasNoCracksInsideAndKeepsItsBoundaries) {
  FACEFARM_REQUIRE_ICT();
  const fa::FaceModel head = fa::import_face(facefarm::test::ict_face_spec());
  const fa::CageMesh& skin = head.meshes[0];
  // Cage boundary edges (the neck and the mouth socket's rim are open).
  std::map<std::pair<int, int>, int> cage_edges;
  std::size_t start = 0;
  for (int n : skin.face_sizes) {
    for (int k = 0; k < n; ++k) {
      int a = skin.face_indices[start + k], b = skin.face_indices[start + (k + 1) % n];
      if (a > b) std::swap(a, b);
      ++cage_edges[{a, b}];
    }
    start += n;
  }
  std::size_t cage_boundary = 0, cage_nonmanifold = 0;
  for (const auto& [e, n] : cage_edges) cage_boundary += n == 1, cage_nonmanifold += n > 2;
  ASSERT_EQ(cage_nonmanifold, 0u);
  fa::Subdivider s(skin, 1);
  fa::FrameMesh m = s.topology();
  s.evaluate(skin.positions, m);
  std::size_t boundary = 0, other = 0;
  for (const auto& [e, n] : edge_uses(m, s.surface_vertex())) boundary += n == 1, other += n > 2;
  // Level 1 splits every boundary edge in two; interior edges stay shared by two.
  EXPECT_EQ(boundary, 2 * cage_boundary);
  EXPECT_EQ(other, 0u);
  for (float x : m.normals) ASSERT_TRUE(std::isfinite(x));
}
