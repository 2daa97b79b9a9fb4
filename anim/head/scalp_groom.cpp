#include "anim/head/scalp_groom.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "anim/core/constants.h"
#include "anim/core/geometry.h"
#include "anim/head/hair_strand.h"
#include "anim/model/bones.h"
#include "anim/rig/face_model.h"

namespace facefarm::anim {

namespace {

using hair::Jitter;
using hair::vertex;
using hair::vertex_normal;

constexpr double kEarClearance = 0.005;  // bare skin round the auricle, metres
constexpr double kSideburnWidth = 0.008;  // hair in front of the ear's clearance, metres

bool is_skin(const FrameMesh& m, std::uint32_t t) { return m.parts[t] == SurfacePart::Skin; }

Vec3 centroid(const FrameMesh& m, std::uint32_t t) {
  return (vertex(m, m.triangles[3 * t]) + vertex(m, m.triangles[3 * t + 1]) + vertex(m, m.triangles[3 * t + 2])) / 3.0;
}

// One auricle, found in the skin meshes: the most lateral skin vertex behind the eyes
// between the mouth corners' and a little over the brows' height (ears stand out of the
// skull's side), then the skin within 45 mm of it and less than 12 mm medial of it.
struct Auricle {
  Vec3 centre;
  double half_y = 0, half_z = 0;
};
std::vector<Vec3> skin_vertices(const FrameMesh& m) {
  std::vector<bool> on_skin(m.vertex_count(), false);
  for (std::uint32_t t = 0; t < m.triangle_count(); ++t)
    if (is_skin(m, t))
      for (int k = 0; k < 3; ++k) on_skin[m.triangles[3 * t + k]] = true;
  std::vector<Vec3> out;
  for (std::uint32_t v = 0; v < m.vertex_count(); ++v)
    if (on_skin[v]) out.push_back(vertex(m, v));
  return out;
}
// `mesh_of[i]`: which mesh points[i] came from (0 = the head's skin). A separate auricle
// mesh (the built-in head's) is measured alone: the skull's side beside it is no ear.
Auricle find_auricle(const std::vector<Vec3>& points, const std::vector<int>& mesh_of, double side, double eye_y,
                     double low_z, double high_z) {
  Vec3 rim;
  int rim_mesh = 0;
  double best_x = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3& p = points[i];
    if (p.z < low_z || p.z > high_z || p.y < eye_y + 0.035) continue;
    if (side * p.x > best_x) best_x = side * p.x, rim = p, rim_mesh = mesh_of[i];
  }
  double y0 = rim.y, y1 = rim.y, z0 = rim.z, z1 = rim.z;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3& p = points[i];
    if (mesh_of[i] != rim_mesh || side * p.x < best_x - 0.012 || length(p - rim) > 0.045) continue;
    y0 = std::min(y0, p.y), y1 = std::max(y1, p.y), z0 = std::min(z0, p.z), z1 = std::max(z1, p.z);
  }
  return {{rim.x, 0.5 * (y0 + y1), 0.5 * (z0 + z1)}, 0.5 * (y1 - y0), 0.5 * (z1 - z0)};
}

// A value in [0, 1) per 7 mm cell of the rest head and a salt: strands rooted in one cell
// share it (clumps).
double cell_noise(const Vec3& p, std::uint64_t seed, std::uint64_t salt) {
  const double c = 0.007;
  Jitter j{seed ^ (static_cast<std::uint64_t>(std::floor(p.x / c) + 4096) * 0x9e3779b97f4a7c15ull) ^
           (static_cast<std::uint64_t>(std::floor(p.y / c) + 4096) * 0xc2b2ae3d27d4eb4full) ^
           (static_cast<std::uint64_t>(std::floor(p.z / c) + 4096) * 0x165667b19e3779f9ull) ^ (salt << 56)};
  return j.next();
}

// Smooth value noise in [−1, 1] along a line: cubic between random values at the integers.
double line_noise(double x, std::uint64_t seed) {
  auto value = [&](double i) {
    Jitter j{seed ^ (static_cast<std::uint64_t>(static_cast<std::int64_t>(i) + (1 << 20)) * 0x9e3779b97f4a7c15ull)};
    j.next();
    return 2 * j.next() - 1;
  };
  const double f = std::floor(x);
  return value(f) + (value(f + 1) - value(f)) * smoothstep(0.0, 1.0, x - f);
}

}  // namespace

double Hairline::azimuth_of(const Vec3& p) const {
  return std::atan2(p.x - centre.x, -(p.y - centre.y));
}

double Hairline::smooth_height_at(double signed_azimuth) const {
  const double a = std::fabs(signed_azimuth);
  const double recession = 0.004;  // the temples sit a little higher than the middle
  if (a <= corner_azimuth) return front_z + recession * (a / corner_azimuth) * (a / corner_azimuth);
  // The temple: the line stays high behind the brows' tails and drops to the sideburn
  // close in front of the ear.
  if (a <= ear_front_azimuth)
    return front_z + recession +
           (sideburn_z - front_z - recession) * std::pow(smoothstep(corner_azimuth, ear_front_azimuth, a), 1.8);
  if (a <= ear_back_azimuth) return sideburn_z;
  return sideburn_z + (nape_z - sideburn_z) * smoothstep(ear_back_azimuth, kPi, a);
}

double Hairline::height_at(double signed_azimuth) const {
  // Wobble: ±2 mm over ~14 mm along the line and ±0.8 mm over ~5 mm (arc length on a
  // head of this width), halved behind the sideburns where the ear's margin shapes it.
  const double s = signed_azimuth * std::max(half_width, 0.03);
  const double wobble = 0.002 * line_noise(s / 0.014, seed) + 0.0008 * line_noise(s / 0.005, seed + 1);
  const double a = std::fabs(signed_azimuth);
  // The noise is read along the signed arc, so its two ends meet at the back midline
  // (±π) with unrelated values: fade the wobble out over the last 0.3 rad, no step there.
  const double keep = (1 - 0.5 * smoothstep(ear_front_azimuth, ear_front_azimuth + 0.2, a)) *
                      (1 - smoothstep(kPi - 0.3, kPi, a));
  // The widow's peak: a V at the middle of the forehead, ±0.3 rad (±~25 mm) wide.
  const double v = std::max(0.0, 1 - a / 0.3);
  return smooth_height_at(signed_azimuth) + wobble * keep - widows_peak * v * std::sqrt(v);
}

double Hairline::depth(const Vec3& p) const { return p.z - height_at(azimuth_of(p)); }

double Hairline::coverage(const Vec3& p) const {
  const double d = depth(p);
  // Below the line a sparse fringe of fine hairs over the forehead only: from the
  // temple back the line's recession toward the sideburn is its soft edge, and a fringe
  // there would reach forward onto the face.
  const double temple = smoothstep(corner_azimuth, corner_azimuth + 0.2, std::fabs(azimuth_of(p)));
  double c = d < 0 ? kBabyDensity * smoothstep(-kBabyHairs, 0.0, d) * (1 - temple)
                   : kBabyDensity + (1 - kBabyDensity) * std::pow(std::min(d / kRamp, 1.0), 1.2);
  if (c <= 0) return 0;
  // The auricle's box and 5 mm round it stay bare (a rounded rectangle in the side
  // view: the 4-norm, so the box's corners are covered too).
  const Vec3& e = p.x > centre.x ? ear[0] : ear[1];
  if (std::fabs(p.x - centre.x) > 0.3 * std::fabs(e.x - centre.x)) {
    const double dy = (p.y - e.y) / (ear_half_y + kEarClearance), dz = (p.z - e.z) / (ear_half_z + kEarClearance);
    c *= smoothstep(1.0, 1.06, std::sqrt(std::sqrt(dy * dy * dy * dy + dz * dz * dz * dz)));
  }
  // The brows and 18 mm round them stay bare, whatever the head's proportions.
  for (const Vec3& b : brows) c *= smoothstep(0.018, 0.022, length(p - b));
  // A side parting: a thin line of bare scalp from the front hairline back over the top.
  if (parting && p.y < centre.y + 0.01 && p.z > centre.z + 0.5 * (top_z - centre.z))
    c *= smoothstep(0.0004, 0.0012, std::fabs(p.x - parting_x));
  return c;
}

Hairline derive_hairline(const FaceModel& model, const FrameMesh& skin, const std::vector<FrameMesh>& rest_meshes,
                         const Vec3& origin, const GroomSpec& spec) {
  auto landmark = [&](const char* name) { return model.landmarks[static_cast<std::size_t>(*bone_index(name))] + origin; };
  Hairline h;
  h.brows[0] = landmark("brow.inner.l"), h.brows[1] = landmark("brow.inner.r");
  h.brows[2] = landmark("brow.outer.l"), h.brows[3] = landmark("brow.outer.r");
  const double brow_z = 0.5 * (h.brows[0].z + h.brows[1].z);
  const double lip_z = landmark("lip.upper").z;
  const double mouth_z = 0.5 * (landmark("lip.corner.l").z + landmark("lip.corner.r").z);
  std::vector<Vec3> points = skin_vertices(skin);
  h.top_z = -std::numeric_limits<double>::infinity();
  for (const Vec3& p : points) h.top_z = std::max(h.top_z, p.z);
  std::vector<int> mesh_of(points.size(), 0);
  for (std::size_t k = 0; k < rest_meshes.size(); ++k)
    if (&rest_meshes[k] != &skin) {
      const std::vector<Vec3> more = skin_vertices(rest_meshes[k]);
      points.insert(points.end(), more.begin(), more.end());
      mesh_of.resize(points.size(), static_cast<int>(k) + 1);
    }
  const double eye_y = 0.5 * (model.eye_centre_l.y + model.eye_centre_r.y) + origin.y;
  const double outer_z = 0.5 * (h.brows[2].z + h.brows[3].z);
  const Auricle left = find_auricle(points, mesh_of, 1, eye_y, mouth_z, outer_z + 0.015);
  const Auricle right = find_auricle(points, mesh_of, -1, eye_y, mouth_z, outer_z + 0.015);
  h.ear[0] = left.centre, h.ear[1] = right.centre;
  h.ear_half_y = 0.5 * (left.half_y + right.half_y);
  h.ear_half_z = 0.5 * (left.half_z + right.half_z);
  h.centre = (left.centre + right.centre) * 0.5;
  // Rule of thirds: brow to hairline ≈ half of brow to upper lip, over the brows' heads.
  h.front_z = brow_z + 0.5 * (brow_z - lip_z);
  h.sideburn_z = h.centre.z;
  h.nape_z = h.centre.z - h.ear_half_z - 0.006;
  const double half_width = 0.5 * std::fabs(left.centre.x - right.centre.x);
  h.half_width = half_width;
  h.seed = spec.seed;
  h.widows_peak = 1e-3 * spec.scalp_widows_peak_mm;
  // A side parting above the outer third of the brow (where barbers put it).
  h.parting = spec.scalp_parting != 0;
  h.parting_x = h.centre.x + spec.scalp_parting * 0.6 * std::fabs(h.brows[2].x - h.centre.x);
  const double outer_azimuth = 0.5 * (std::fabs(h.azimuth_of(h.brows[2])) + std::fabs(h.azimuth_of(h.brows[3])));
  h.corner_azimuth = outer_azimuth + 0.2;
  // The sideburn: a strip in front of the ear's bare margin down to mid-ear height.
  h.ear_front_azimuth = std::atan2(half_width, h.ear_half_y + kEarClearance + kSideburnWidth);
  h.ear_back_azimuth = kPi - std::atan2(half_width, h.ear_half_y + kEarClearance);
  return h;
}

namespace {

// The comb at a root (world, before projection on the skin): back on top, back and down
// at the sides, down below the ears' tops; with a side parting, the front of the top
// combed away from it (across the head on the wide side, down on the narrow one).
Vec3 flow_at(const Hairline& line, const Vec3& root, double ear_top, double head) {
  const double down = 0.3 + 2.0 * (1 - smoothstep(line.centre.z, ear_top + 0.01, root.z));
  Vec3 flow{0, 1, -down};
  if (line.parting) {
    const double side = root.x > line.parting_x ? 1 : -1;
    const double w = smoothstep(ear_top + 0.3 * head, ear_top + 0.6 * head, root.z) *
                     (1 - smoothstep(line.centre.y - 0.02, line.centre.y + 0.03, root.y));
    flow = flow + Vec3{side * 1.6 * w, -0.7 * w, 0};
  }
  return flow;
}

// Three steps of len/3 over the skin along `flow` turned by `turn` (radians about the
// normal), each control point `lift`·(3.5–7.5 %) of the length plus two radii above the
// skin: world offsets from the root, and the first step's direction.
void walk_over_skin(const hair::SkinGrid& grid, const Vec3& root, Vec3 normal, const Vec3& flow, double len, double turn,
                    double lift, double radius, Vec3 controls[3], Vec3* first_dir) {
  Vec3 p = root;
  for (int k = 0; k < 3; ++k) {
    Vec3 along = normalize(flow - normal * dot(flow, normal));
    const Vec3 side = cross(normal, along);
    along = normalize(along * std::cos(turn) + side * std::sin(turn));
    if (k == 0) *first_dir = along;
    const hair::SkinPoint at = grid.nearest(p + along * (len / 3));
    if (std::isfinite(at.distance)) p = at.point, normal = grid.normal_at(at);  // no skin: keep the unsnapped walk
    else p = p + along * (len / 3);
    controls[k] = p + normal * (2 * radius + lift * len * (0.035 + 0.02 * k)) - root;
  }
}

// Clumps: one guide strand per cubic cell of two clump radii (rooted at the skin point
// nearest a jittered point of the cell); a strand joins the nearest guide root among the
// 27 cells round it. Guides are walked once, when a strand first asks for them.
class Clumps {
 public:
  struct Guide {
    bool valid = false;  // on the scalp (not on the bare skin past the hairline)
    Vec3 root, controls[3];
    double length_scale = 1, turn = 0;
  };
  Clumps(const hair::SkinGrid& grid, const Hairline& line, const GroomSpec& spec, double ear_top, double head,
         double top_len, double side_len, double radius)
      : grid_(grid), line_(line), spec_(spec), ear_top_(ear_top), head_(head), top_len_(top_len), side_len_(side_len),
        radius_(radius), cell_(2e-3 * spec.scalp_clump_radius_mm) {}
  // Length on top, short at the sides and the nape (metres, before the clump's scale).
  double length_at(const Vec3& root) const {
    return side_len_ + (top_len_ - side_len_) * smoothstep(ear_top_ + 0.15 * head_, ear_top_ + 0.55 * head_, root.z);
  }
  // The guide of the clump `root` belongs to; null when clumping is off or none is near.
  const Guide* nearest(const Vec3& root) {
    if (!(cell_ > 0)) return nullptr;
    const Guide* best = nullptr;
    double best_d = 1.25 * cell_;
    const int c[3] = {cell(root.x), cell(root.y), cell(root.z)};
    for (int i = c[0] - 1; i <= c[0] + 1; ++i)
      for (int j = c[1] - 1; j <= c[1] + 1; ++j)
        for (int k = c[2] - 1; k <= c[2] + 1; ++k) {
          const Guide& g = guide(i, j, k);
          const double d = length(g.root - root);
          if (g.valid && d < best_d) best_d = d, best = &g;
        }
    return best;
  }

 private:
  int cell(double x) const { return static_cast<int>(std::floor(x / cell_)); }
  const Guide& guide(int i, int j, int k) {
    const std::int64_t key = (static_cast<std::int64_t>(i + 8192) << 42) | (static_cast<std::int64_t>(j + 8192) << 21) |
                             (k + 8192);
    auto [it, fresh] = guides_.try_emplace(key);
    if (!fresh) return it->second;
    Guide& g = it->second;
    Jitter rng{spec_.seed * 0xd1342543de82ef95ull ^ static_cast<std::uint64_t>(key) * 0x9e3779b97f4a7c15ull};
    const Vec3 seed_point{(i + rng.next()) * cell_, (j + rng.next()) * cell_, (k + rng.next()) * cell_};
    const hair::SkinPoint at = grid_.nearest(seed_point);
    g.root = at.point;
    g.length_scale = rng.in(0.85, 1.15);
    g.turn = rng.in(-0.3, 0.3);
    g.valid = at.distance < cell_ && line_.coverage(g.root) > 0.5;
    if (g.valid) {
      Vec3 first;
      walk_over_skin(grid_, g.root, grid_.normal_at(at), flow_at(line_, g.root, ear_top_, head_),
                     length_at(g.root) * g.length_scale, g.turn, 1.0, radius_, g.controls, &first);
    }
    return g;
  }
  const hair::SkinGrid& grid_;
  const Hairline& line_;
  const GroomSpec& spec_;
  double ear_top_, head_, top_len_, side_len_, radius_, cell_;
  std::unordered_map<std::int64_t, Guide> guides_;
};

}  // namespace

void grow_scalp(const FrameMesh& skin, const hair::SkinGrid& grid, const Hairline& line, const GroomSpec& spec,
                std::vector<HairGroom::Strand>* out) {
  Jitter jitter{spec.seed * 0x5851f42d4c957f2dull + 11};
  const double top_len = spec.scalp_length_mm * 1e-3, side_len = std::max(0.004, 0.3 * top_len);
  const double ear_top = line.centre.z + line.ear_half_z;
  const double head = std::max(line.top_z - ear_top, 0.02);
  const double radius = 0.5e-3 * spec.scalp_thickness_mm;
  Clumps clumps(grid, line, spec, ear_top, head, top_len, side_len, radius);
  for (std::uint32_t t = 0; t < skin.triangle_count(); ++t) {
    // Triangles wholly outside the hairline grow nothing.
    if (!is_skin(skin, t) || (line.coverage(centroid(skin, t)) <= 0 &&
                              line.coverage(vertex(skin, skin.triangles[3 * t])) <= 0 &&
                              line.coverage(vertex(skin, skin.triangles[3 * t + 1])) <= 0 &&
                              line.coverage(vertex(skin, skin.triangles[3 * t + 2])) <= 0))
      continue;
    const Vec3 a = vertex(skin, skin.triangles[3 * t]), b = vertex(skin, skin.triangles[3 * t + 1]),
               c = vertex(skin, skin.triangles[3 * t + 2]);
    const double area_cm2 = 0.5 * length(cross(b - a, c - a)) * 1e4;
    // Stratified count: the expected count exactly, rounded by one draw per triangle.
    const int n = static_cast<int>(std::floor(area_cm2 * spec.scalp_density_per_cm2 + jitter.next()));
    for (int i = 0; i < n; ++i) {
      const double r1 = std::sqrt(jitter.next()), r2 = jitter.next();
      const double w1 = r1 * (1 - r2), w2 = r1 * r2;
      const Vec3 root = a * (1 - w1 - w2) + b * w1 + c * w2;
      if (jitter.next() >= line.coverage(root)) continue;  // thinning across the hairline
      // Over the first few mm of the front, the sparse hairs are shorter and finer.
      const double edge = smoothstep(-Hairline::kBabyHairs, Hairline::kRamp, line.depth(root));
      // One length scale and direction per clump (without clumps, per 7 mm cell).
      const Clumps::Guide* guide = clumps.nearest(root);
      const double scale = guide ? guide->length_scale : 0.85 + 0.3 * cell_noise(root, spec.seed, 1);
      const double len = clumps.length_at(root) * scale * (0.35 + 0.65 * edge) * jitter.in(0.88, 1.08);
      const double turn = (guide ? guide->turn : 0.6 * (cell_noise(root, spec.seed, 2) - 0.5)) + jitter.in(-0.1, 0.1);
      const double r = radius * (0.6 + 0.4 * edge) * jitter.in(0.9, 1.1);
      Vec3 controls[3], first_dir;
      walk_over_skin(grid, root, hair::frame_at(skin, t, w1, w2, 1, 0).n, flow_at(line, root, ear_top, head), len, turn,
                     jitter.in(0.6, 1.4), r, controls, &first_dir);
      if (guide) {
        // Converge toward the guide toward the tip, then keep the point above the skin
        // (at least two radii and half its walked height: a chord may cut the curve).
        for (int k = 0; k < 3; ++k) {
          const double w = spec.scalp_clump_tightness * edge * std::pow((k + 1) / 3.0, 1.5);
          const Vec3 walked = root + controls[k];
          const Vec3 pulled = walked + (guide->root + guide->controls[k] - walked) * w;
          const hair::SkinPoint below = grid.nearest(pulled), before = grid.nearest(walked);
          const Vec3 n_below = grid.normal_at(below);
          const double height = dot(pulled - below.point, n_below);
          const double least = 2 * r + 0.5 * std::max(0.0, dot(walked - before.point, grid.normal_at(before)) - 2 * r);
          controls[k] = pulled + n_below * std::max(0.0, least - height) - root;
        }
      }
      out->push_back(hair::strand_on_triangle(skin, t, w1, w2, first_dir, controls, r, 0.5, SurfacePart::ScalpHair));
    }
  }
}

Vec3 scalp_tint(double eumelanin, double pheomelanin) {
  // σa per unit melanin as in the hair BSDF (renderer/trace/hair_bsdf.cpp); 1.79 fibre
  // radii of hair over the scalp, a 0.15 floor of its shadow.
  const Vec3 eu{0.419, 0.697, 1.37}, pheo{0.187, 0.4, 1.05};
  const Vec3 sigma = eu * eumelanin + pheo * pheomelanin;
  const double depth = 1.79, floor = 0.15;
  return {floor + (1 - floor) * std::exp(-sigma.x * depth), floor + (1 - floor) * std::exp(-sigma.y * depth),
          floor + (1 - floor) * std::exp(-sigma.z * depth)};
}

std::vector<float> scalp_albedo_scale(const FrameMesh& skin, const Hairline& line, const Vec3& tint) {
  // The skin's albedo × the hair's tint under the hair, fading over the hairline's ramp.
  const float tints[3] = {static_cast<float>(tint.x), static_cast<float>(tint.y), static_cast<float>(tint.z)};
  std::vector<float> scale(3 * skin.vertex_count(), 1.0f);
  std::vector<bool> on_skin(skin.vertex_count(), false);
  for (std::uint32_t t = 0; t < skin.triangle_count(); ++t)
    if (is_skin(skin, t))
      for (int k = 0; k < 3; ++k) on_skin[skin.triangles[3 * t + k]] = true;
  for (std::uint32_t v = 0; v < skin.vertex_count(); ++v) {
    if (!on_skin[v]) continue;
    const float c = static_cast<float>(line.coverage(vertex(skin, v)));
    for (int k = 0; k < 3; ++k) scale[3 * v + k] = 1 - c * (1 - tints[k]);
  }
  return scale;
}

}  // namespace facefarm::anim
