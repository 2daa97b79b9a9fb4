#include "anim/head/scalp_groom.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

}  // namespace

double Hairline::azimuth_of(const Vec3& p) const {
  return std::atan2(std::fabs(p.x - centre.x), -(p.y - centre.y));
}

double Hairline::height_at(double a) const {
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

double Hairline::coverage(const Vec3& p) const {
  double c = smoothstep(0.0, 0.003, p.z - height_at(azimuth_of(p)));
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
  return c;
}

Hairline derive_hairline(const FaceModel& model, const FrameMesh& skin, const std::vector<FrameMesh>& rest_meshes,
                         const Vec3& origin) {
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
  const double outer_azimuth = 0.5 * (h.azimuth_of(h.brows[2]) + h.azimuth_of(h.brows[3]));
  h.corner_azimuth = outer_azimuth + 0.2;
  // The sideburn: a strip in front of the ear's bare margin down to mid-ear height.
  h.ear_front_azimuth = std::atan2(half_width, h.ear_half_y + kEarClearance + kSideburnWidth);
  h.ear_back_azimuth = kPi - std::atan2(half_width, h.ear_half_y + kEarClearance);
  return h;
}

void grow_scalp(const FrameMesh& skin, const hair::SkinGrid& grid, const Hairline& line, const GroomSpec& spec,
                std::vector<HairGroom::Strand>* out) {
  Jitter jitter{spec.seed * 0x5851f42d4c957f2dull + 11};
  const double top_len = spec.scalp_length_mm * 1e-3, side_len = std::max(0.004, 0.3 * top_len);
  const double ear_top = line.centre.z + line.ear_half_z;
  const double head = std::max(line.top_z - ear_top, 0.02);
  const double radius = 0.5e-3 * spec.scalp_thickness_mm;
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
      // Longer on top, short at the sides and the nape; one length and a direction per clump.
      const double top = smoothstep(ear_top + 0.15 * head, ear_top + 0.55 * head, root.z);
      const double len = (side_len + (top_len - side_len) * top) * (0.85 + 0.3 * cell_noise(root, spec.seed, 1)) *
                         jitter.in(0.88, 1.08);
      const double turn = 0.6 * (cell_noise(root, spec.seed, 2) - 0.5) + jitter.in(-0.1, 0.1);
      // Flow: back on top, back and down at the sides, down below the ears' tops.
      const double down = 0.3 + 2.0 * (1 - smoothstep(line.centre.z, ear_top + 0.01, root.z));
      Vec3 p = root, n_here = hair::frame_at(skin, t, w1, w2, 1, 0).n, controls[3];
      Vec3 first_dir;
      // Walk three steps over the skin, each a third of the length along the flow.
      const double lift = jitter.in(0.6, 1.4);
      for (int k = 0; k < 3; ++k) {
        const Vec3 flow{0, 1, -down};
        Vec3 along = normalize(flow - n_here * dot(flow, n_here));
        const Vec3 side = cross(n_here, along);
        along = normalize(along * std::cos(turn) + side * std::sin(turn));
        if (k == 0) first_dir = along;
        const hair::SkinPoint at = grid.nearest(p + along * (len / 3));
        const Vec3 q = at.point, nq = grid.normal_at(at);
        p = q, n_here = nq;
        // Lying close to the scalp: a few per cent of the length above it, at least
        // two radii (a strand never dips into the skin between its control points).
        const double height = 2 * radius + lift * len * (0.035 + 0.02 * k);
        controls[k] = q + nq * height - root;
      }
      out->push_back(hair::strand_on_triangle(skin, t, w1, w2, first_dir, controls, radius * jitter.in(0.9, 1.1), 0.5,
                                              SurfacePart::ScalpHair));
    }
  }
}

std::vector<float> scalp_albedo_scale(const FrameMesh& skin, const Hairline& line) {
  // Dark brown under the hair: a quarter of the skin's albedo, fading over the hairline.
  const float tint[3] = {0.26f, 0.23f, 0.21f};
  std::vector<float> scale(3 * skin.vertex_count(), 1.0f);
  std::vector<bool> on_skin(skin.vertex_count(), false);
  for (std::uint32_t t = 0; t < skin.triangle_count(); ++t)
    if (is_skin(skin, t))
      for (int k = 0; k < 3; ++k) on_skin[skin.triangles[3 * t + k]] = true;
  for (std::uint32_t v = 0; v < skin.vertex_count(); ++v) {
    if (!on_skin[v]) continue;
    const float c = static_cast<float>(line.coverage(vertex(skin, v)));
    for (int k = 0; k < 3; ++k) scale[3 * v + k] = 1 - c * (1 - tint[k]);
  }
  return scale;
}

}  // namespace facefarm::anim
