#include "anim/rig/nose_carry.h"

#include "anim/core/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace facefarm::anim {

namespace {

// Subnasale rise / upper-lip rise: AU9's 65 %, the top of the scans' 52-65 % (0.55 left
// 2958 ICT disgust triangles at under half their area, 0.65 1822: the philtrum is
// compressed less).
constexpr double kNoseBaseShare = 0.65;
// The share fades from the subnasale over this many times the subnasale-to-tip height,
// so the tip rises by about half the share (scans: AU9 47 %, AU10/AU11 0; disgust's
// 9 + 10 sum 27 %); fading by the tip (x1) left 9403 squashed nose-base triangles.
constexpr double kFadeOverTip = 2.0;
// Lateral extent, face units from the midline: full share out to the alar base, none
// past the nasolabial region (the cheek and lip-corner bones carry that skin).
constexpr double kFullWidth = 0.28, kFadeWidth = 0.45;
// Depth, face units behind the lip landmark: the profile replaces the front of the
// philtrum and the nose base, not the alar grooves behind them, where the ala overhangs
// the cheek (blending there folded 300-440 ICT triangles; the bones' own motion does not).
constexpr double kFullDepth = 0.12, kFadeDepth = 0.22;
// The lip rise (face units) over which the profile is phased in: the bones' own field
// stays at the lip's rise for 5 mm above the ICT landmark and falls to 0 over the next
// 10 mm, so it folds from about 0.12 face units (7.7 mm) of rise; below 0.06 it is left
// alone (the single AU10 of the table, 5.9 mm, gets a third: with the profile from 1 mm
// up its face RMS against the scan rose 0.51 -> 0.59, as its scan barely lifts the alae).
constexpr double kStartRise = 0.06, kFullRise = 0.15;

// Subnasale and nose tip heights above the lip landmark (metres): on the midline profile
// (skin vertices within 2 mm of x = 0), the frontmost point per 1 mm of height; the tip
// is the frontmost of all up to 0.6 face units above the lip, the subnasale the deepest
// between the lip and the tip. Falls back to adult proportions (0.17 / 0.40 face units)
// when the profile has no such shape.
void find_nose_heights(const CageMesh& skin, const Vec3& lip, double ref, double& subnasale, double& tip) {
  subnasale = 0.17 * ref, tip = 0.40 * ref;
  const double bin = 0.001;
  const int bins = static_cast<int>(0.6 * ref / bin);
  std::vector<double> front(bins, std::numeric_limits<double>::infinity());
  for (const Vec3& p : skin.positions) {
    if (std::abs(p.x - lip.x) > 0.002 || p.y > lip.y + 0.3 * ref) continue;
    const int b = static_cast<int>(std::floor((p.z - lip.z) / bin));
    if (b >= 0 && b < bins) front[b] = std::min(front[b], p.y);
  }
  const int t = static_cast<int>(std::min_element(front.begin(), front.end()) - front.begin());
  if (std::isinf(front[t]) || t < 2) return;
  int s = -1;
  for (int b = 1; b < t; ++b)
    if (std::isfinite(front[b]) && (s < 0 || front[b] > front[s])) s = b;
  if (s < 0) return;
  const double hs = (s + 0.5) * bin, ht = (t + 0.5) * bin;
  if (hs < 0.08 * ref || ht < hs + 0.08 * ref) return;
  subnasale = hs, tip = ht;
}

}  // namespace

NoseCarry paint_nose_carry(const FaceModel& model, const Rig& rig) {
  NoseCarry c;
  if (model.meshes.empty() || model.meshes[0].motion != CageMesh::Motion::Skinned) return c;
  const CageMesh& skin = model.meshes[0];
  const double ref = model.reference_length_m;
  const char* lips[3] = {"lip.upper.r", "lip.upper", "lip.upper.l"};
  for (int k = 0; k < 3; ++k) {
    c.lip_vertex[k] = rig.landmark_vertices()[*bone_index(lips[k])];
    c.lip_x[k] = skin.positions[c.lip_vertex[k]].x;
  }
  if (!(c.lip_x[0] < c.lip_x[1] && c.lip_x[1] < c.lip_x[2])) return c;
  const Vec3 lip = model.landmarks[*bone_index("lip.upper")];
  find_nose_heights(skin, lip, ref, c.subnasale_height, c.nose_tip_height);
  c.start_rise = kStartRise * ref, c.full_rise = kFullRise * ref;
  const std::vector<SeamSide>& sides = rig.seam_sides();
  const double fade = kFadeOverTip * (c.nose_tip_height - c.subnasale_height);  // m above the subnasale
  // The gums and palate behind the lip (a head's "mouth.maxilla" set) sit on the skull.
  std::vector<char> on_skull(skin.positions.size(), 0);
  if (const auto it = skin.vertex_sets.find("mouth.maxilla"); it != skin.vertex_sets.end())
    for (int v : it->second) on_skull[v] = 1;
  for (std::size_t v = 0; v < skin.positions.size(); ++v) {
    const Vec3& p = skin.positions[v];
    const double h = p.z - lip.z;
    if (on_skull[v]) continue;
    if (h <= 0 || h >= c.subnasale_height + fade || p.y > lip.y + 0.3 * ref) continue;
    if (v < sides.size() && sides[v] == SeamSide::LowerLip) continue;
    // Linear from the lip to the subnasale (an even compression of the philtrum), then a
    // smooth fade above it: the vertical slope of the rise stays under 1, so no fold.
    const double along = h <= c.subnasale_height
                             ? 1 - (1 - kNoseBaseShare) * h / c.subnasale_height
                             : kNoseBaseShare * (1 - smoothstep(0.0, 1.0, (h - c.subnasale_height) / fade));
    // How much of the skinned rise the profile replaces: all of it in front near the
    // midline, none past the nasolabial region or in the alar grooves, ramped in over the
    // lowest 30 % of the philtrum so the lip landmark's row keeps its bones' motion.
    const double across =
        1 - smoothstep(0.0, 1.0, (std::abs(p.x - lip.x) - kFullWidth * ref) / ((kFadeWidth - kFullWidth) * ref));
    const double deep =
        1 - smoothstep(0.0, 1.0, (p.y - lip.y - kFullDepth * ref) / ((kFadeDepth - kFullDepth) * ref));
    const double blend = across * deep * smoothstep(0.0, 1.0, h / (0.3 * c.subnasale_height));
    if (blend <= 1e-3) continue;
    c.vertex.push_back(static_cast<int>(v));
    c.share.push_back(static_cast<float>(along));
    c.blend.push_back(static_cast<float>(blend));
  }
  return c;
}

void apply_nose_carry(const NoseCarry& c, const std::vector<Vec3>& rest, std::vector<Vec3>& skin) {
  if (c.empty()) return;
  std::array<double, 3> rise{};
  for (int k = 0; k < 3; ++k) rise[k] = skin[c.lip_vertex[k]].z - rest[c.lip_vertex[k]].z;
  if (std::all_of(rise.begin(), rise.end(), [](double r) { return r <= 0; })) return;
  for (std::size_t i = 0; i < c.vertex.size(); ++i) {
    const int v = c.vertex[i];
    // The lip's rise at this X: piecewise linear between the three landmarks, held beyond.
    const double x = rest[v].x;
    const int k = x < c.lip_x[1] ? 0 : 1;
    const double t = std::clamp((x - c.lip_x[k]) / (c.lip_x[k + 1] - c.lip_x[k]), 0.0, 1.0);
    const double lip_rise = std::max(0.0, (1 - t) * rise[k] + t * rise[k + 1]);
    const double target = c.share[i] * lip_rise;
    const double own = skin[v].z - rest[v].z;
    // Phased in with the lip's rise (continuous in time), before the bones' own field folds.
    const double b = c.blend[i] * smoothstep(0.0, 1.0, (lip_rise - c.start_rise) / (c.full_rise - c.start_rise));
    skin[v].z += b * (target - own);
  }
}

}  // namespace facefarm::anim
