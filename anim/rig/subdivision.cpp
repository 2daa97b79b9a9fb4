#include "anim/rig/subdivision.h"

#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/stencilTable.h>
#include <opensubdiv/far/stencilTableFactory.h>
#include <opensubdiv/far/topologyDescriptor.h>

namespace facefarm::anim {

namespace {

using namespace OpenSubdiv;

// Primvar types in the shape Far's templates expect (Clear + AddWithWeight).
struct Point3 {
  float x = 0, y = 0, z = 0;
  void Clear(void* = nullptr) { x = y = z = 0; }
  void AddWithWeight(const Point3& s, float w) {
    x += w * s.x;
    y += w * s.y;
    z += w * s.z;
  }
};
struct Uv {
  float u = 0, v = 0;
  void Clear(void* = nullptr) { u = v = 0; }
  void AddWithWeight(const Uv& s, float w) {
    u += w * s.u;
    v += w * s.v;
  }
};
struct Scalar {
  float s = 0;
  void Clear(void* = nullptr) { s = 0; }
  void AddWithWeight(const Scalar& o, float w) { s += w * o.s; }
};

Vec3 to_vec(const Point3& p) { return {p.x, p.y, p.z}; }

}  // namespace

struct Subdivider::Impl {
  int level = 0;
  bool refined = false;  // false: the cage itself is the output (level 0)
  std::unique_ptr<Far::TopologyRefiner> refiner;
  std::unique_ptr<const Far::StencilTable> stencils;
  FrameMesh topology;
  std::vector<int> surface_vertex;        // output vertex -> refined (or cage) vertex
  std::size_t refined_vertices = 0;
  // Level 0 only: the cage's fan triangles in cage-vertex indices, for the normals.
  std::vector<int> cage_triangles;
  mutable std::vector<Point3> src, fine, limit, tan1, tan2;
};

Subdivider::Subdivider(const CageMesh& cage, int level) : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.level = cage.subdivide ? level : 0;
  I.refined = I.level > 0;
  I.topology.name = cage.name;
  I.topology.deforming = cage.motion != CageMesh::Motion::Rigid;
  const bool has_uv = !cage.face_uv_indices.empty();

  // Output vertices: one per distinct (surface vertex, UV value) pair of a face corner.
  std::unordered_map<std::uint64_t, std::uint32_t> corner_to_output;
  auto output_vertex = [&](int v, int uv, const float* uv_values) {
    const std::uint64_t key = (std::uint64_t(std::uint32_t(v)) << 32) | std::uint32_t(has_uv ? uv : 0);
    auto [it, inserted] = corner_to_output.emplace(key, static_cast<std::uint32_t>(I.surface_vertex.size()));
    if (inserted) {
      I.surface_vertex.push_back(v);
      if (has_uv) I.topology.uvs.insert(I.topology.uvs.end(), {uv_values[0], uv_values[1]});
    }
    return it->second;
  };

  if (!I.refined) {
    // The cage as it is: fan triangles of every polygon.
    std::size_t start = 0;
    for (std::size_t f = 0; f < cage.face_count(); ++f) {
      const int n = cage.face_sizes[f];
      std::uint32_t o[64];
      if (n > 64) throw std::runtime_error("cage face with more than 64 vertices in " + cage.name);
      for (int k = 0; k < n; ++k) {
        const int uv = has_uv ? cage.face_uv_indices[start + k] : 0;
        o[k] = output_vertex(cage.face_indices[start + k], uv, has_uv ? &cage.uvs[2 * uv] : nullptr);
      }
      for (int k = 1; k + 1 < n; ++k) {
        I.topology.triangles.insert(I.topology.triangles.end(), {o[0], o[k], o[k + 1]});
        I.cage_triangles.insert(I.cage_triangles.end(), {cage.face_indices[start], cage.face_indices[start + k],
                                                         cage.face_indices[start + k + 1]});
        I.topology.parts.push_back(cage.face_parts[f]);
      }
      start += n;
    }
    I.refined_vertices = cage.positions.size();
    return;
  }

  // Topology once: Catmull-Clark, creases from the cage, open boundaries kept as
  // boundaries (the ICT head is open at the neck), UVs linear only at their corners.
  Far::TopologyDescriptor desc;
  desc.numVertices = static_cast<int>(cage.positions.size());
  desc.numFaces = static_cast<int>(cage.face_count());
  desc.numVertsPerFace = cage.face_sizes.data();
  desc.vertIndicesPerFace = cage.face_indices.data();
  std::vector<int> crease_pairs;
  for (const auto& [a, b] : cage.crease_edges) crease_pairs.insert(crease_pairs.end(), {a, b});
  desc.numCreases = static_cast<int>(cage.crease_edges.size());
  desc.creaseVertexIndexPairs = crease_pairs.data();
  desc.creaseWeights = cage.crease_sharpness.data();
  Far::TopologyDescriptor::FVarChannel uv_channel;
  if (has_uv) {
    uv_channel.numValues = static_cast<int>(cage.uvs.size() / 2);
    uv_channel.valueIndices = cage.face_uv_indices.data();
    desc.numFVarChannels = 1;
    desc.fvarChannels = &uv_channel;
  }
  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  sdc.SetFVarLinearInterpolation(Sdc::Options::FVAR_LINEAR_CORNERS_ONLY);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  I.refiner.reset(Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK, sdc)));
  if (!I.refiner) throw std::runtime_error("OpenSubdiv rejected the topology of cage \"" + cage.name + "\"");
  Far::TopologyRefiner::UniformOptions uniform(I.level);
  uniform.fullTopologyInLastLevel = true;  // Limit() needs the last level's full topology
  I.refiner->RefineUniform(uniform);

  // Stencils once: every finest-level vertex as a weighted sum of cage vertices.
  Far::StencilTableFactory::Options so;
  so.generateIntermediateLevels = false;
  so.generateOffsets = true;
  I.stencils.reset(Far::StencilTableFactory::Create(*I.refiner, so));

  const Far::PrimvarRefiner primvar(*I.refiner);
  const Far::TopologyLevel& last = I.refiner->GetLevel(I.level);
  I.refined_vertices = static_cast<std::size_t>(last.GetNumVertices());

  // Per-face parts and face-varying UVs refined level by level, once.
  std::vector<SurfacePart> parts = cage.face_parts;
  for (int l = 1; l <= I.level; ++l) {
    std::vector<SurfacePart> next(I.refiner->GetLevel(l).GetNumFaces());
    primvar.InterpolateFaceUniform(l, parts, next);
    parts.swap(next);
  }
  std::vector<Uv> uvs;
  if (has_uv) {
    uvs.resize(cage.uvs.size() / 2);
    for (std::size_t i = 0; i < uvs.size(); ++i) uvs[i] = {cage.uvs[2 * i], cage.uvs[2 * i + 1]};
    for (int l = 1; l <= I.level; ++l) {
      std::vector<Uv> next(I.refiner->GetLevel(l).GetNumFVarValues(0));
      primvar.InterpolateFaceVarying(l, uvs, next);
      uvs.swap(next);
    }
    std::vector<Uv> limit_uv(uvs.size());
    primvar.LimitFaceVarying(uvs, limit_uv);
    uvs.swap(limit_uv);
  }

  // Triangles of the finest level: each quad (a, b, c, d) -> (a, b, c), (a, c, d).
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    const Far::ConstIndexArray fv = last.GetFaceVertices(f);
    std::uint32_t o[64];
    if (fv.size() > 64) throw std::runtime_error("refined face with more than 64 vertices");
    Far::ConstIndexArray fuv;
    if (has_uv) fuv = last.GetFaceFVarValues(f, 0);
    for (int k = 0; k < fv.size(); ++k) {
      const float uv[2] = {has_uv ? uvs[fuv[k]].u : 0.f, has_uv ? uvs[fuv[k]].v : 0.f};
      o[k] = output_vertex(fv[k], has_uv ? fuv[k] : 0, uv);
    }
    for (int k = 1; k + 1 < fv.size(); ++k) {
      I.topology.triangles.insert(I.topology.triangles.end(), {o[0], o[k], o[k + 1]});
      I.topology.parts.push_back(parts[f]);
    }
  }
  I.fine.resize(I.refined_vertices);
  I.limit.resize(I.refined_vertices);
  I.tan1.resize(I.refined_vertices);
  I.tan2.resize(I.refined_vertices);
}

Subdivider::~Subdivider() = default;
Subdivider::Subdivider(Subdivider&&) noexcept = default;
Subdivider& Subdivider::operator=(Subdivider&&) noexcept = default;

int Subdivider::level() const { return impl_->level; }
const FrameMesh& Subdivider::topology() const { return impl_->topology; }
const std::vector<int>& Subdivider::surface_vertex() const { return impl_->surface_vertex; }
std::size_t Subdivider::refined_vertex_count() const { return impl_->refined_vertices; }

void Subdivider::evaluate(const std::vector<Vec3>& cage_positions, FrameMesh& out) const {
  const Impl& I = *impl_;
  if (&out != &I.topology) {
    out.name = I.topology.name;
    out.deforming = I.topology.deforming;
    if (out.triangles.size() != I.topology.triangles.size()) {
      out.uvs = I.topology.uvs;
      out.triangles = I.topology.triangles;
      out.parts = I.topology.parts;
    }
  }
  const std::size_t n_out = I.surface_vertex.size();
  out.positions.resize(3 * n_out);
  out.normals.resize(3 * n_out);

  // Surface points and normals per refined (or cage) vertex.
  std::vector<Point3>& pos = I.limit;
  std::vector<Vec3> normals;
  if (I.refined) {
    I.src.resize(cage_positions.size());
    for (std::size_t v = 0; v < cage_positions.size(); ++v)
      I.src[v] = {float(cage_positions[v].x), float(cage_positions[v].y), float(cage_positions[v].z)};
    // Stencils are independent per refined vertex: evaluate them in parallel ranges.
    tbb::parallel_for(tbb::blocked_range<int>(0, I.stencils->GetNumStencils(), 4096), [&](const tbb::blocked_range<int>& r) {
      I.stencils->UpdateValues(I.src.data(), I.fine.data(), r.begin(), r.end());
    });
    Far::PrimvarRefiner(*I.refiner).Limit(I.fine, I.limit, I.tan1, I.tan2);
    normals.resize(I.refined_vertices);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, I.refined_vertices, 8192), [&](const auto& r) {
      for (std::size_t v = r.begin(); v < r.end(); ++v) normals[v] = cross(to_vec(I.tan1[v]), to_vec(I.tan2[v]));
    });
  } else {
    pos.resize(cage_positions.size());
    for (std::size_t v = 0; v < cage_positions.size(); ++v)
      pos[v] = {float(cage_positions[v].x), float(cage_positions[v].y), float(cage_positions[v].z)};
    normals.assign(cage_positions.size(), Vec3{});
  }
  // Where the tangents degenerate (and for the unrefined cage), use the area-weighted
  // normal of the surrounding triangles instead.
  std::vector<char> fallback(normals.size(), 0);
  bool any_fallback = !I.refined;
  for (std::size_t v = 0; v < normals.size(); ++v) {
    const double l = length(normals[v]);
    if (!(l > 1e-20)) fallback[v] = 1, any_fallback = true;
  }
  if (any_fallback) {
    std::vector<Vec3> acc(normals.size());
    const auto& tris = I.topology.triangles;
    for (std::size_t t = 0; t < tris.size(); t += 3) {
      const int a = I.surface_vertex[tris[t]], b = I.surface_vertex[tris[t + 1]], c = I.surface_vertex[tris[t + 2]];
      const Vec3 n = cross(to_vec(pos[b]) - to_vec(pos[a]), to_vec(pos[c]) - to_vec(pos[a]));
      acc[a] += n, acc[b] += n, acc[c] += n;
    }
    for (std::size_t v = 0; v < normals.size(); ++v)
      if (fallback[v] || !I.refined) normals[v] = acc[v];
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_out, 8192), [&](const auto& r) {
    for (std::size_t o = r.begin(); o < r.end(); ++o) {
      const int v = I.surface_vertex[o];
      out.positions[3 * o] = pos[v].x;
      out.positions[3 * o + 1] = pos[v].y;
      out.positions[3 * o + 2] = pos[v].z;
      Vec3 n = normalize(normals[v]);
      if (length(n) == 0) n = {0, -1, 0};
      out.normals[3 * o] = float(n.x);
      out.normals[3 * o + 1] = float(n.y);
      out.normals[3 * o + 2] = float(n.z);
    }
  });
}

std::vector<float> Subdivider::refine_scalar(const std::vector<float>& per_cage_vertex) const {
  const Impl& I = *impl_;
  std::vector<float> out(I.surface_vertex.size());
  std::vector<Scalar> fine;
  if (I.refined) {
    std::vector<Scalar> src(per_cage_vertex.size());
    for (std::size_t v = 0; v < src.size(); ++v) src[v].s = per_cage_vertex[v];
    fine.resize(I.refined_vertices);
    I.stencils->UpdateValues(src.data(), fine.data());
  }
  for (std::size_t o = 0; o < out.size(); ++o)
    out[o] = I.refined ? fine[I.surface_vertex[o]].s : per_cage_vertex[I.surface_vertex[o]];
  return out;
}

}  // namespace facefarm::anim
