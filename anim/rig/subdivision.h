#pragma once
// Catmull-Clark subdivision of one cage with OpenSubdiv Far, in the structure of
// OpenSubdiv's tutorial_4: the topology refiner and a stencil table are built once per
// shot; per frame the stencils map the deformed cage to the refined vertices
// (UpdateValues) and PrimvarRefiner::Limit projects them to the limit surface with its
// tangents, whose cross product is the normal. Face-varying UVs and per-face parts are
// refined once. Output: an anim::FrameMesh of triangles (each refined quad -> 2), with
// vertices split where the UVs have seams.
//
// Level 0 (or CageMesh::subdivide == false) means no subdivision: the cage's own
// polygons, fan-triangulated, with area-weighted vertex normals.
#include <memory>
#include <vector>

#include "anim/rig/face_model.h"
#include "anim/rig/frame_mesh.h"

namespace facefarm::anim {

class Subdivider {
 public:
  // Throws std::runtime_error when OpenSubdiv rejects the topology.
  Subdivider(const CageMesh& cage, int level);
  ~Subdivider();
  Subdivider(Subdivider&&) noexcept;
  Subdivider& operator=(Subdivider&&) noexcept;

  int level() const;
  // The per-shot part of the output: uvs, triangles, parts, name (positions empty).
  const FrameMesh& topology() const;
  // Fills out (a copy of topology()) with the limit positions and normals of the
  // surface of `cage_positions` (metres; one per cage vertex, in the cage's order).
  void evaluate(const std::vector<Vec3>& cage_positions, FrameMesh& out) const;
  // A per-cage-vertex scalar (e.g. a bone weight) interpolated to the output vertices.
  std::vector<float> refine_scalar(const std::vector<float>& per_cage_vertex) const;
  // Refined-surface vertex of each output vertex (output vertices are split at UV
  // seams; vertices with the same index here are the same point of the surface).
  const std::vector<int>& surface_vertex() const;
  std::size_t refined_vertex_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace facefarm::anim
