#include "anim/rig/lip_roll.h"

#include "anim/core/geometry.h"

#include <algorithm>
#include <cmath>

namespace facefarm::anim {

namespace {

// The scans' eversion per millimetre of the labrale's rise, at the midline: AU9 0.70,
// AU10 0.77, AU9 + AU10 0.72, AU11 0.48 degrees/mm; 0.67 is the least-squares rate over
// the four (docs/expressions/lip_roll.md).
constexpr double kRollDegreesPerMm = 0.67;
// Above the labrale line the turn fades out over this height (m): the white roll and the
// philtrum's foot follow partly, the nose carry's profile takes over above.
constexpr double kFadeAbove = 0.004;
// Depth behind the labrale (m): the lip's body turns whole; the vestibule's lining
// behind it fades out (the gums and palate are on the skull: "mouth.maxilla").
constexpr double kFullDepth = 0.008, kFadeDepth = 0.014;
// Toward the corners (fraction of the half mouth width) the turn fades out: the lips
// join at the corner, whose bones carry it.
constexpr double kTaperFrom = 0.7, kTaperTo = 1.0;
// The raisers' rise (m) over which the correction is phased in: continuous at rest, and
// nothing for the few millimetres a smile with parted lips (joy's 12E + 25C) opens above;
// a raiser at E rises 5.7 (AU10) to 8 mm (AU9, AU11).
constexpr double kPhaseFrom = 0.0035, kPhaseTo = 0.0055;

// Piecewise linear in X through three knots, held beyond.
double across(const std::array<double, 3>& x, const std::array<double, 3>& value, double at) {
  const int k = at < x[1] ? 0 : 1;
  const double t = std::clamp((at - x[k]) / (x[k + 1] - x[k]), 0.0, 1.0);
  return (1 - t) * value[k] + t * value[k + 1];
}

// The forward lean (radians) of the segment from `edge` up to `top`, from the vertical.
double lean(const Vec3& top, const Vec3& edge) {
  const Vec3 r = top - edge;
  return std::atan2(-r.y, r.z);
}

}  // namespace

LipRoll paint_lip_roll(const FaceModel& model, const Rig& rig) {
  LipRoll c;
  if (model.meshes.empty() || model.meshes[0].motion != CageMesh::Motion::Skinned) return c;
  const CageMesh& skin = model.meshes[0];
  const std::vector<SeamSide>& sides = rig.seam_sides();
  if (sides.size() != skin.positions.size()) return c;
  const char* lips[3] = {"lip.upper.r", "lip.upper", "lip.upper.l"};
  const char* lower[3] = {"lip.bottom.r", "lip.bottom", "lip.bottom.l"};
  std::array<double, 3> lip_y{}, lip_z{};
  for (int k = 0; k < 3; ++k) {
    c.lip_vertex[k] = rig.landmark_vertices()[*bone_index(lips[k])];
    c.lower_vertex[k] = rig.landmark_vertices()[*bone_index(lower[k])];
    const Vec3& p = skin.positions[c.lip_vertex[k]];
    c.lip_x[k] = p.x, lip_y[k] = p.y, lip_z[k] = p.z;
  }
  if (!(c.lip_x[0] < c.lip_x[1] && c.lip_x[1] < c.lip_x[2])) return c;
  const double cl = model.landmarks[*bone_index("lip.corner.l")].x;
  const double cr = model.landmarks[*bone_index("lip.corner.r")].x;
  if (!(cl > cr)) return c;
  std::vector<char> on_skull(skin.positions.size(), 0);
  if (const auto it = skin.vertex_sets.find("mouth.maxilla"); it != skin.vertex_sets.end())
    for (int v : it->second) on_skull[v] = 1;
  // Each landmark's edge: the lowest upper-lip vertex in its column (2 mm, else 4 mm
  // wide), below it and within the lip's body behind it.
  for (int k = 0; k < 3; ++k) {
    const Vec3& top = skin.positions[c.lip_vertex[k]];
    int best = -1;
    for (double half : {0.001, 0.002}) {
      for (std::size_t v = 0; v < skin.positions.size(); ++v) {
        const Vec3& p = skin.positions[v];
        if (sides[v] != SeamSide::UpperLip || on_skull[v] || std::abs(p.x - top.x) > half) continue;
        if (p.z >= top.z || p.y > top.y + kFullDepth) continue;
        if (best < 0 || p.z < skin.positions[best].z) best = static_cast<int>(v);
      }
      if (best >= 0) break;
    }
    if (best < 0) return c;
    c.edge_vertex[k] = best;
  }
  const double mid = 0.5 * (cl + cr), half_width = 0.5 * (cl - cr);
  for (std::size_t v = 0; v < skin.positions.size(); ++v) {
    if (sides[v] != SeamSide::UpperLip || on_skull[v]) continue;
    const Vec3& p = skin.positions[v];
    const double above = p.z - across(c.lip_x, lip_z, p.x);
    const double behind = p.y - across(c.lip_x, lip_y, p.x);
    const double u = std::abs(p.x - mid) / half_width;
    const double w = (1 - smoothstep(0.0, kFadeAbove, above)) * (1 - smoothstep(kFullDepth, kFadeDepth, behind)) *
                     (1 - smoothstep(kTaperFrom, kTaperTo, u));
    if (w <= 1e-3) continue;
    c.vertex.push_back(static_cast<int>(v));
    c.weight.push_back(static_cast<float>(w));
  }
  c.roll_per_rise = kRollDegreesPerMm * M_PI / 180 * 1000;
  return c;
}

void apply_lip_roll(const LipRoll& c, const std::vector<Vec3>& rest, std::vector<Vec3>& skin) {
  if (c.empty()) return;
  // Per landmark column: the turn still missing (the scan's roll for this rise less the
  // bones' own), and the posed pivot.
  std::array<double, 3> turn{}, pivot_y{}, pivot_z{};
  bool any = false;
  for (int k = 0; k < 3; ++k) {
    const int l = c.lip_vertex[k], e = c.edge_vertex[k];
    const double upper = skin[l].z - rest[l].z;
    const double lower = skin[c.lower_vertex[k]].z - rest[c.lower_vertex[k]].z;
    const double rise = std::min(upper, upper - lower);
    const double own = lean(rest[l], rest[e]) - lean(skin[l], skin[e]);
    // Never turned back: where the bones rolled the lip further than the scan, it stays.
    const double target = c.roll_per_rise * std::max(0.0, rise);
    turn[k] = smoothstep(kPhaseFrom, kPhaseTo, rise) * std::max(0.0, target - own);
    any = any || turn[k] != 0;
    pivot_y[k] = skin[l].y, pivot_z[k] = skin[l].z;
  }
  if (!any) return;
  for (std::size_t i = 0; i < c.vertex.size(); ++i) {
    const int v = c.vertex[i];
    const double x = rest[v].x;
    const double a = c.weight[i] * across(c.lip_x, turn, x);
    const double py = across(c.lip_x, pivot_y, x), pz = across(c.lip_x, pivot_z, x);
    // Turned about the lateral axis through the pivot: below it forward (-Y), behind it down.
    const double y = skin[v].y - py, z = skin[v].z - pz;
    const double ca = std::cos(a), sa = std::sin(a);
    skin[v].y = py + y * ca + z * sa;
    skin[v].z = pz - y * sa + z * ca;
  }
}

}  // namespace facefarm::anim
