#pragma once
// Anthropometric measurements (Farkas landmarks) taken from the built-in head's skin
// LIMIT surface (uniform Catmull-Clark refinement, level 3, pushed to the limit), so the
// numbers are what a render shows. Metres. Definitions:
//  eu-eu  head width: 2 max|x| over the skin above the ears (0.03 < z < 0.10).
//  n      nasion: the deepest (max y) midline point between the glabella and the nose,
//         0.0 < z < 0.03, front of the head (y < 0).
//  gn     gnathion: the midline chin point furthest along (0, -1, -1)/sqrt(2), below the
//         mouth and in front of the neck (y < -5 mm); n-gn is the distance between them.
//  ex, en the lateral and medial ends of a palpebral fissure: extreme |x| of the limit
//         points of the lid-margin crease loop (the sharpness-2 creases near the eyes).
//  ch     cheilion: extreme |x| of the mouth's seam crease loop.
//  al     ala: the most lateral point of the nasal wing, the largest |x| at which the
//         frontal depth profile of the alar band (sn.z - 2 mm .. sn.z + 8 mm) still falls
//         steeply (dy/dx > 1.2) - the outer wall of the ala before the cheek.
#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "anim/rig/face_model.h"
#include "anim/head/head_limit.h"

namespace facefarm::anim::test {

struct HeadDimensions {
  double eu_eu = 0, n_gn = 0, ex_ex = 0, en_en = 0, ch_ch = 0, al_al = 0;
  Vec3 nasion, gnathion;
  double stomion_z = 0;
};

inline HeadDimensions measure_head(const CageMesh& skin) {
  HeadDimensions d;
  const RefinedMesh fine = refine_to_limit(skin, 3);
  const auto& P = fine.positions;
  // Head width above the ears.
  for (const auto& p : P) {
    if (p.z > 0.03 && p.z < 0.10) d.eu_eu = std::max(d.eu_eu, 2 * std::abs(p.x));
  }
  // Crease loops at the eyes and the mouth (sharpness >= 2), by their limit points.
  const auto limit = cage_limit_positions(skin);
  double ex = 0, en = 1, ch = 0, stomion_z = 0;
  int mouth_count = 0;
  for (std::size_t k = 0; k < skin.crease_edges.size(); ++k) {
    if (skin.crease_sharpness[k] < 1.99f) continue;
    for (int v : {skin.crease_edges[k].first, skin.crease_edges[k].second}) {
      const Vec3 p = limit[v];
      if (p.z > -0.015 && p.z < 0.015 && std::abs(p.x) > 0.005) {  // eyes
        ex = std::max(ex, std::abs(p.x));
        en = std::min(en, std::abs(p.x));
      } else if (p.z < -0.03) {  // mouth
        ch = std::max(ch, std::abs(p.x));
        if (std::abs(p.x) < 0.003) { stomion_z += p.z; ++mouth_count; }
      }
    }
  }
  d.ex_ex = 2 * ex;
  d.en_en = 2 * en;
  d.ch_ch = 2 * ch;
  d.stomion_z = mouth_count ? stomion_z / mouth_count : 0;
  // Midline profile points (the limit surface's vertices on x = 0, outer surface only).
  std::vector<Vec3> mid;
  for (const auto& p : P) {
    if (std::abs(p.x) < 1e-9 && p.y < 0.02) mid.push_back(p);
  }
  // Nasion: the deepest point of the root of the nose; keep only the outermost point per
  // height (the mouth bag and nostrils are inside).
  double best_y = -1;
  for (const auto& p : mid) {
    if (p.z <= 0.0 || p.z >= 0.03 || p.y > -0.005) continue;
    if (p.y > best_y) { best_y = p.y; d.nasion = p; }
  }
  double best = -1;
  for (const auto& p : mid) {
    if (p.z > d.stomion_z - 0.02 || p.y > -0.005) continue;
    const double s = (-p.y - p.z) / std::sqrt(2.0);
    if (s > best) { best = s; d.gnathion = p; }
  }
  d.n_gn = length(d.nasion - d.gnathion);
  // Alar band: front-most depth per 0.5 mm bin of |x|, at the height of the alae.
  const double sn_z = d.nasion.z - 0.053 * (d.n_gn / 0.12);
  std::map<int, double> front;
  for (const auto& p : P) {
    if (p.z < sn_z - 0.002 || p.z > sn_z + 0.008 || p.y > 0.01) continue;
    const int bin = static_cast<int>(std::abs(p.x) / 0.0005);
    auto it = front.find(bin);
    if (it == front.end() || p.y < it->second) front[bin] = p.y;
  }
  double al = 0;
  for (auto it = front.begin(); it != front.end(); ++it) {
    auto next = std::next(it);
    if (next == front.end()) break;
    const double x0 = (it->first + 0.5) * 0.0005, x1 = (next->first + 0.5) * 0.0005;
    if (x0 < 0.008 || x0 > 0.03) continue;
    if ((next->second - it->second) / (x1 - x0) > 1.2) al = std::max(al, x1);
  }
  d.al_al = 2 * al;
  return d;
}

}  // namespace facefarm::anim::test
