#include "anim/rig/mouth_opening.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace facefarm::anim {

MouthOpening find_mouth_opening(const FaceModel& model, const CageMesh& skin) {
  MouthOpening out;
  if (skin.face_parts.size() != skin.face_count()) return out;
  // Edges with a MouthInterior face on one side and another part on the other.
  std::map<std::pair<int, int>, int> sides;  // edge -> bit 1 interior face, bit 2 other face
  std::size_t start = 0;
  for (std::size_t f = 0; f < skin.face_count(); ++f) {
    const int size = skin.face_sizes[f];
    const int bit = skin.face_parts[f] == SurfacePart::MouthInterior ? 1 : 2;
    for (int k = 0; k < size; ++k) {
      const int a = skin.face_indices[start + k], b = skin.face_indices[start + (k + 1) % size];
      sides[{std::min(a, b), std::max(a, b)}] |= bit;
    }
    start += size;
  }
  std::map<int, std::vector<int>> adjacent;
  for (const auto& [e, s] : sides)
    if (s == 3) adjacent[e.first].push_back(e.second), adjacent[e.second].push_back(e.first);
  // Walk each component; keep a simple loop (every vertex on two such edges) that spans
  // the midline, the one whose centre is nearest the mouth's centre.
  const Vec3 centre = 0.5 * (model.landmarks[*bone_index("lip.upper")] + model.landmarks[*bone_index("lip.bottom")]);
  std::map<int, char> seen;
  std::vector<int> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& [s0, unused] : adjacent) {
    if (seen[s0]) continue;
    std::vector<int> loop = {s0};
    seen[s0] = 1;
    bool simple = adjacent[s0].size() == 2;
    for (int prev = -1, v = s0;;) {
      const auto& n = adjacent[v];
      simple = simple && n.size() == 2;
      const int next = n[0] != prev ? n[0] : n.size() > 1 ? n[1] : -1;
      if (next < 0 || next == s0 || seen[next]) break;
      seen[next] = 1, loop.push_back(next), prev = v, v = next;
    }
    if (!simple || loop.size() < 6) continue;
    Vec3 c;
    double lo = 0, hi = 0;
    for (int v : loop) c += skin.positions[v], lo = std::min(lo, skin.positions[v].x - centre.x), hi = std::max(hi, skin.positions[v].x - centre.x);
    c = c / static_cast<double>(loop.size());
    if (!(lo < 0 && hi > 0) || length(c - centre) >= best_d) continue;
    best_d = length(c - centre), best = std::move(loop);
  }
  if (best.empty()) return out;
  // Split at the lateral ends: the two arcs between the vertices of least and most x.
  const int n = static_cast<int>(best.size());
  int r = 0, l = 0;
  for (int k = 0; k < n; ++k) {
    if (skin.positions[best[k]].x < skin.positions[best[r]].x) r = k;
    if (skin.positions[best[k]].x > skin.positions[best[l]].x) l = k;
  }
  std::vector<int> arc[2];
  double mean_z[2] = {0, 0};
  for (int a = 0; a < 2; ++a) {
    const int from = a == 0 ? r : l, to = a == 0 ? l : r;
    for (int k = from;; k = (k + 1) % n) {
      arc[a].push_back(best[k]);
      mean_z[a] += skin.positions[best[k]].z;
      if (k == to) break;
    }
    mean_z[a] /= static_cast<double>(arc[a].size());
  }
  const int up = mean_z[0] > mean_z[1] ? 0 : 1;
  out.upper = std::move(arc[up]);
  out.lower = std::move(arc[1 - up]);
  out.end_r_x = skin.positions[best[r]].x;
  out.end_l_x = skin.positions[best[l]].x;
  return out;
}

double lip_barrier_strength(const MouthOpening& opening, double x) {
  if (!opening.found()) return 1;
  const double mid = 0.5 * (opening.end_l_x + opening.end_r_x);
  const double half = 0.5 * (opening.end_l_x - opening.end_r_x);
  if (!(half > 0)) return 1;
  const double s = std::clamp((1 - std::abs(x - mid) / half) / kLipBarrierFade, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

void relax_mouth_interior_weights(const CageMesh& skin, const MeshGraph& graph, const std::vector<SeamSide>& sides,
                                  const std::array<SeamSide, kBoneCount>& forbidden, int skip_bone,
                                  const std::vector<char>& held, std::vector<float>& w) {
  const int nv = static_cast<int>(skin.positions.size());
  std::vector<char> interior(nv, 1);
  std::size_t start = 0;
  for (std::size_t f = 0; f < skin.face_count(); ++f) {
    if (f >= skin.face_parts.size() || skin.face_parts[f] != SurfacePart::MouthInterior)
      for (int k = 0; k < skin.face_sizes[f]; ++k) interior[skin.face_indices[start + k]] = 0;
    start += skin.face_sizes[f];
  }
  std::vector<int> moving;
  for (int v = 0; v < nv; ++v)
    if (interior[v]) moving.push_back(v);
  if (moving.empty()) return;
  // Jacobi sweeps of the mean over each vertex's graph neighbours; a bone's barred side
  // neither takes part in its mean nor changes.
  std::vector<float> next = w;
  for (int sweep = 0; sweep < kMouthInteriorSweeps; ++sweep) {
    for (int v : moving)
      for (int b = 0; b < kBoneCount; ++b) {
        if (b == skip_bone || (forbidden[b] != SeamSide::None && sides[v] == forbidden[b])) continue;
        if (held[v] && forbidden[b] == SeamSide::LowerLip) continue;
        double sum = 0;
        int count = 0;
        for (int k = graph.offsets[v]; k < graph.offsets[v + 1]; ++k) {
          const int u = graph.neighbours[k];
          if (forbidden[b] != SeamSide::None && sides[u] == forbidden[b]) continue;
          sum += w[static_cast<std::size_t>(u) * kBoneCount + b], ++count;
        }
        if (count) next[static_cast<std::size_t>(v) * kBoneCount + b] = static_cast<float>(sum / count);
      }
    for (int v : moving)
      std::copy_n(&next[static_cast<std::size_t>(v) * kBoneCount], kBoneCount, &w[static_cast<std::size_t>(v) * kBoneCount]);
  }
}

}  // namespace facefarm::anim
