#include "anim/head/head_limit.h"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <memory>

namespace facefarm::anim {

namespace {
namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

struct Point {
  double p[3];
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0; }
  void AddWithWeight(const Point& s, double w) {
    p[0] += w * s.p[0];
    p[1] += w * s.p[1];
    p[2] += w * s.p[2];
  }
};

// Topology of the cage with its creases; boundaries interpolate edges and corners.
std::unique_ptr<Far::TopologyRefiner> make_refiner(const CageMesh& cage) {
  std::vector<int> crease_pairs;
  for (const auto& [a, b] : cage.crease_edges) {
    crease_pairs.push_back(a);
    crease_pairs.push_back(b);
  }
  Far::TopologyDescriptor desc;
  desc.numVertices = static_cast<int>(cage.positions.size());
  desc.numFaces = static_cast<int>(cage.face_sizes.size());
  desc.numVertsPerFace = cage.face_sizes.data();
  desc.vertIndicesPerFace = cage.face_indices.data();
  desc.numCreases = static_cast<int>(cage.crease_edges.size());
  desc.creaseVertexIndexPairs = crease_pairs.empty() ? nullptr : crease_pairs.data();
  desc.creaseWeights = cage.crease_sharpness.empty() ? nullptr : cage.crease_sharpness.data();
  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  return std::unique_ptr<Far::TopologyRefiner>(
      Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK, sdc)));
}

std::vector<Point> to_points(const std::vector<Vec3>& v) {
  std::vector<Point> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = {{v[i].x, v[i].y, v[i].z}};
  return out;
}
}  // namespace

std::vector<Vec3> cage_limit_positions(const CageMesh& cage) {
  auto refiner = make_refiner(cage);
  // One uniform level: its first vertices are the children of the cage's vertices, and
  // the limit of a vertex-child is the limit of its parent.
  Far::TopologyRefiner::UniformOptions opts(1);
  opts.fullTopologyInLastLevel = true;
  refiner->RefineUniform(opts);
  Far::PrimvarRefinerReal<double> primvar(*refiner);
  std::vector<Point> level0 = to_points(cage.positions);
  std::vector<Point> level1(refiner->GetLevel(1).GetNumVertices());
  Point* src = level0.data();
  Point* dst = level1.data();
  primvar.Interpolate(1, src, dst);
  std::vector<Point> limit(level1.size());
  Point* lim = limit.data();
  primvar.Limit(dst, lim);
  std::vector<Vec3> out(cage.positions.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {limit[i].p[0], limit[i].p[1], limit[i].p[2]};
  return out;
}

RefinedMesh refine_to_limit(const CageMesh& cage, int level) {
  auto refiner = make_refiner(cage);
  Far::TopologyRefiner::UniformOptions opts(level);
  opts.fullTopologyInLastLevel = true;
  refiner->RefineUniform(opts);
  Far::PrimvarRefinerReal<double> primvar(*refiner);
  std::vector<Point> src = to_points(cage.positions);
  for (int l = 1; l <= level; ++l) {
    std::vector<Point> dst(refiner->GetLevel(l).GetNumVertices());
    Point* a = src.data();
    Point* b = dst.data();
    primvar.Interpolate(l, a, b);
    src.swap(dst);
  }
  std::vector<Point> limit(src.size());
  Point* a = src.data();
  Point* b = limit.data();
  primvar.Limit(a, b);
  RefinedMesh out;
  out.positions.resize(limit.size());
  for (std::size_t i = 0; i < limit.size(); ++i) out.positions[i] = {limit[i].p[0], limit[i].p[1], limit[i].p[2]};
  // Parts follow the parent faces down the levels.
  std::vector<SurfacePart> parts = cage.face_parts;
  for (int l = 1; l <= level; ++l) {
    const auto& lv = refiner->GetLevel(l);
    std::vector<SurfacePart> child(lv.GetNumFaces());
    for (int f = 0; f < lv.GetNumFaces(); ++f) child[f] = parts[lv.GetFaceParentFace(f)];
    parts.swap(child);
  }
  const auto& last = refiner->GetLevel(level);
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    const auto fv = last.GetFaceVertices(f);
    for (int k = 0; k < 4; ++k) out.quads.push_back(fv[k]);
  }
  out.parts = std::move(parts);
  return out;
}

}  // namespace facefarm::anim
