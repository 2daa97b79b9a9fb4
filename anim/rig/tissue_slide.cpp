#include "anim/rig/tissue_slide.h"

#include <algorithm>
#include <set>

#include "anim/core/geometry.h"
#include "anim/model/emotions.h"

namespace facefarm::anim {

TissueSlide paint_tissue_slide(const FaceModel& model, const Rig& rig) {
  TissueSlide s;
  if (model.meshes.empty() || model.meshes[0].motion != CageMesh::Motion::Skinned) return s;
  const CageMesh& skin = model.meshes[0];
  const std::size_t n = skin.positions.size();
  // Free: on Skin faces only (the lips, the mouth's lining, the lids' margins and the eyes
  // keep their own motion and correctives), and not a landmark's vertex.
  std::vector<char> on_skin(n, 0), off_skin(n, 0);
  std::vector<std::set<int>> adjacent(n);
  std::vector<std::vector<std::pair<int, int>>> corner_of(n);
  std::size_t start = 0;
  for (std::size_t f = 0; f < skin.face_count(); ++f) {
    const int size = skin.face_sizes[f];
    const int* idx = &skin.face_indices[start];
    for (int k = 0; k < size; ++k) {
      const int v = idx[k], next = idx[(k + 1) % size], prev = idx[(k + size - 1) % size];
      (skin.face_parts[f] == SurfacePart::Skin ? on_skin : off_skin)[v] = 1;
      adjacent[v].insert(next);
      adjacent[v].insert(prev);
      corner_of[v].push_back({next, prev});
    }
    start += size;
  }
  std::vector<char> held(n, 0);
  for (int v : rig.landmark_vertices()) held[v] = 1;
  // The lower face only: skin the mouth's bones (lip corners, cheek2, lips, jaw) move
  // more than the eyes' do; the brows squeeze the lids on purpose, and the lids have
  // their own slide on the globe.
  for (std::size_t v = 0; v < n; ++v) {
    double mouth = 0, eyes = 0;
    for (int b = 0; b < kBoneCount; ++b) (bone_region(b) == Region::mouth ? mouth : eyes) += rig.weight(0, static_cast<int>(v), b);
    if (!(mouth > eyes)) held[v] = 1;
    // The upper lip too: AU10/AU11/AU23 crush its inner roll against the lower lip, and
    // carried along that crush folded more of it (ICT anger, 666 -> 1900 flipped).
    if (v < rig.seam_sides().size() && rig.seam_sides()[v] == SeamSide::UpperLip) held[v] = 1;
  }
  s.neighbour_offsets.push_back(0);
  s.corner_offsets.push_back(0);
  for (std::size_t v = 0; v < n; ++v) {
    if (!on_skin[v] || off_skin[v] || held[v]) continue;
    s.vertex.push_back(static_cast<int>(v));
    s.neighbours.insert(s.neighbours.end(), adjacent[v].begin(), adjacent[v].end());
    s.neighbour_offsets.push_back(static_cast<int>(s.neighbours.size()));
    s.corners.insert(s.corners.end(), corner_of[v].begin(), corner_of[v].end());
    s.corner_offsets.push_back(static_cast<int>(s.corners.size()));
    for (const auto& [a, b] : corner_of[v]) {
      const Vec3 r = cross(skin.positions[a] - skin.positions[v], skin.positions[b] - skin.positions[v]);
      s.corner_rest_normal.push_back(r);
      s.corner_rest_norm2.push_back(dot(r, r));
    }
  }
  return s;
}

void apply_tissue_slide(const TissueSlide& s, const std::vector<Vec3>& rest, std::vector<Vec3>& skin) {
  if (s.empty()) return;
  const std::size_t m = s.vertex.size();
  std::vector<Vec3> next(m);
  for (int sweep = 0; sweep < kSlideSweeps; ++sweep) {
    bool moved = false;
    for (std::size_t i = 0; i < m; ++i) {
      const int v = s.vertex[i];
      // How squeezed v's skin is: the smallest signed area ratio of its corner triangles.
      double ratio = 1e300;
      for (int k = s.corner_offsets[i]; k < s.corner_offsets[i + 1]; ++k) {
        const auto [a, b] = s.corners[k];
        const Vec3& r = s.corner_rest_normal[k];
        const double rr = s.corner_rest_norm2[k];
        if (!(rr > 0)) continue;
        ratio = std::min(ratio, dot(cross(skin[a] - skin[v], skin[b] - skin[v]), r) / rr);
      }
      const double beta = 1 - smoothstep(kSlideFull, kSlideStart, ratio);
      next[i] = skin[v];
      if (!(beta > 0)) continue;
      Vec3 mean;
      const int count = s.neighbour_offsets[i + 1] - s.neighbour_offsets[i];
      for (int k = s.neighbour_offsets[i]; k < s.neighbour_offsets[i + 1]; ++k) mean += skin[s.neighbours[k]] - rest[s.neighbours[k]];
      const Vec3 own = skin[v] - rest[v];
      next[i] = rest[v] + own + (mean / count - own) * beta;
      moved = true;
    }
    if (!moved) return;
    for (std::size_t i = 0; i < m; ++i) skin[s.vertex[i]] = next[i];
  }
}

}  // namespace facefarm::anim
