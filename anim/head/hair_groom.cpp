#include "anim/head/hair_groom.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "anim/core/constants.h"
#include "anim/core/geometry.h"
#include "anim/head/hair_strand.h"
#include "anim/head/scalp_groom.h"
#include "anim/model/bones.h"
#include "anim/rig/face_model.h"
#include "anim/rig/lid_slide.h"

namespace facefarm::anim {

namespace {

using hair::frame_at;
using hair::Jitter;
using hair::SkinGrid;
using hair::SkinPoint;
using hair::SurfaceFrame;
using hair::strand_on_triangle;
using hair::vertex;

const Vec3 kUp{0, 0, 1}, kForward{0, -1, 0};  // face frame: +Z up, -Y out of the face

// A strand from its rest control points (world): root on the skin at `target`'s nearest
// point, the other three stored in the root's local frame. `direction` (world, along the
// skin) fixes the tangent the edges carry.
HairGroom::Strand make_strand(const FrameMesh& skin, const SkinGrid& grid, const Vec3& target, const Vec3& direction,
                              const Vec3 offsets[3], double root_radius, double tip_scale, SurfacePart part) {
  const SkinPoint at = grid.nearest(target);
  return strand_on_triangle(skin, at.triangle, at.weights.y, at.weights.z, direction, offsets, root_radius, tip_scale,
                            part);
}

// A hair leaving the skin at elevation `lift` (radians) along `along` (in the tangent
// plane of `normal`), bending toward the skin by `bend` over its length.
void arc_offsets(const Vec3& along, const Vec3& normal, double length_m, double lift, double bend, Vec3 out[3]) {
  Vec3 p;
  for (int k = 0; k < 3; ++k) {
    const double a = lift - bend * (k + 0.5) / 3.0;
    p += (along * std::cos(a) + normal * std::sin(a)) * (length_m / 3.0);
    out[k] = p;
  }
}

void grow_brow(const FrameMesh& skin, const SkinGrid& grid, const Vec3& inner, const Vec3& outer, const GroomSpec& spec,
               Jitter& jitter, std::vector<HairGroom::Strand>* out) {
  // The brow band: from the head (medial, wide, hairs upright) along an arch peaking at
  // two thirds to the tail (lateral, narrow, hairs lying outward).
  const Vec3 span = outer - inner;
  const double len = length(span);
  if (!(len > 1e-3)) return;
  const Vec3 lateral = normalize(span - kUp * dot(span, kUp));
  if (grid.empty()) return;
  auto centre = [&](double s) { return inner + span * s + kUp * (0.0028 * std::sin(kPi * std::clamp(s, 0.0, 1.0) * 0.85) + 0.0008); };
  auto width = [&](double s) { return 0.0105 - 0.0065 * smoothstep(0.0, 1.05, s); };
  const double s0 = -0.06, s1 = 1.04;
  // Band area (m²) → root count at the requested density.
  double area = 0;
  for (int i = 0; i < 64; ++i) area += width(s0 + (s1 - s0) * (i + 0.5) / 64) * len * (s1 - s0) / 64;
  const int count = static_cast<int>(std::lround(area * 1e4 * spec.brow_density_per_cm2));
  const double w_max = width(s0);
  for (int n = 0; n < count;) {
    const double s = jitter.in(s0, s1), v = jitter.next();
    if (jitter.next() * w_max > width(s)) continue;  // density uniform over the band
    ++n;
    const Vec3 target = centre(s) + kUp * ((v - 0.5) * width(s));
    // Direction in the face plane: upright at the head, outward along the body, the
    // upper rows pointing down and the lower rows up so they meet along the middle.
    const double head = 1 - smoothstep(0.0, 0.3, s);
    const double angle = head * 1.05 + (1 - head) * (0.18 - 0.5 * (v - 0.5) - 0.25 * smoothstep(0.7, 1.0, s)) +
                         jitter.in(-0.12, 0.12);
    const Vec3 dir_face = lateral * std::cos(angle) + kUp * std::sin(angle);
    const SkinPoint at = grid.nearest(target);
    const SurfaceFrame f = frame_at(skin, at.triangle, at.weights.y, at.weights.z, 1, 0);
    const Vec3 along = normalize(dir_face - f.n * dot(dir_face, f.n));
    // Short hairs at the head and the tail, the longest along the body.
    const double taper = 0.6 + 0.5 * std::sin(kPi * std::clamp(s, 0.0, 1.0));
    const double length_m = spec.brow_length_mm * 1e-3 * taper * jitter.in(0.8, 1.2);
    Vec3 offsets[3];
    arc_offsets(along, f.n, length_m, jitter.in(0.22, 0.38), jitter.in(0.25, 0.45), offsets);
    out->push_back(make_strand(skin, grid, target, along, offsets, 0.5e-3 * spec.brow_thickness_mm *
                               jitter.in(0.85, 1.15), 0.3, SurfacePart::Eyebrow));
  }
}

// The lid margin canthus to canthus (world): the built-in head's named cage rows.
std::vector<Vec3> margin_polyline(const FaceModel& model, const std::string& set, const Vec3& origin) {
  std::vector<Vec3> line;
  const CageMesh& cage = model.meshes[0];
  auto it = cage.vertex_sets.find(set);
  if (it == cage.vertex_sets.end()) return line;
  for (int v : it->second) line.push_back(cage.positions[static_cast<std::size_t>(v)] + origin);
  return line;
}

Vec3 along_polyline(const std::vector<Vec3>& line, double u) {
  std::vector<double> acc{0};
  for (std::size_t i = 1; i < line.size(); ++i) acc.push_back(acc.back() + length(line[i] - line[i - 1]));
  const double target = std::clamp(u, 0.0, 1.0) * acc.back();
  for (std::size_t i = 1; i < line.size(); ++i)
    if (acc[i] >= target) {
      const double f = acc[i] > acc[i - 1] ? (target - acc[i - 1]) / (acc[i] - acc[i - 1]) : 0;
      return line[i - 1] + (line[i] - line[i - 1]) * f;
    }
  return line.back();
}

// The lid margins of a head that names none (an imported mesh): the rim of the eye's
// aperture seen from the gaze axis. Per azimuth about the eye's forward axis, the skin
// vertex on or just over the globe nearest that axis (the lid's edge resting on the
// eye); the ring is split at its most medial and most lateral points (the canthi).
LidMargins rim_lid_margins(const FrameMesh& skin, const Vec3& eye, double globe_radius) {
  constexpr int kBins = 96;
  std::vector<bool> on_skin(skin.vertex_count(), false);
  for (std::uint32_t t = 0; t < skin.triangle_count(); ++t)
    if (skin.parts[t] == SurfacePart::Skin)
      for (int k = 0; k < 3; ++k) on_skin[skin.triangles[3 * t + k]] = true;
  std::vector<double> best(kBins, kPi);
  std::vector<Vec3> rim(kBins);
  for (std::uint32_t v = 0; v < skin.vertex_count(); ++v) {
    if (!on_skin[v]) continue;
    const Vec3 d = vertex(skin, v) - eye;
    const double r = length(d);
    // On the globe or within 8 mm over it (a lid edge lifts off it by up to ~2.5 mm on
    // the ICT head), in front of its centre.
    if (r < globe_radius - 0.002 || r > globe_radius + 0.008 || dot(d, kForward) < 0.2 * r) continue;
    const double polar = std::acos(std::clamp(dot(d, kForward) / r, -1.0, 1.0));
    const double azimuth = std::atan2(d.z, d.x);
    const int bin = std::clamp(static_cast<int>((azimuth + kPi) / (2 * kPi) * kBins), 0, kBins - 1);
    if (polar < best[bin]) {
      best[bin] = polar;
      rim[bin] = vertex(skin, v);
    }
  }
  std::vector<Vec3> ring;
  for (int b = 0; b < kBins; ++b)
    if (best[b] < kPi) ring.push_back(rim[b]);
  LidMargins out;
  if (ring.size() < 8) return out;
  // Canthi: the ring's extreme points across the face; medial = nearer the midline.
  std::size_t lo = 0, hi = 0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    if (ring[i].x < ring[lo].x) lo = i;
    if (ring[i].x > ring[hi].x) hi = i;
  }
  const bool left = eye.x > 0;
  const std::size_t medial = left ? lo : hi, lateral = left ? hi : lo;
  // The two arcs medial → lateral, one each way round the ring.
  std::vector<Vec3> a, b;
  for (std::size_t i = medial;; i = (i + 1) % ring.size()) {
    a.push_back(ring[i]);
    if (i == lateral) break;
  }
  for (std::size_t i = medial;; i = (i + ring.size() - 1) % ring.size()) {
    b.push_back(ring[i]);
    if (i == lateral) break;
  }
  auto mean_height = [](const std::vector<Vec3>& arc) {
    double z = 0;
    for (const Vec3& p : arc) z += p.z / arc.size();
    return z;
  };
  // Per-bin vertices zig-zag by an edge length: two passes of neighbour averaging,
  // the canthi kept.
  for (std::vector<Vec3>* arc : {&a, &b})
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<Vec3> s = *arc;
      for (std::size_t i = 1; i + 1 < arc->size(); ++i) s[i] = ((*arc)[i - 1] + (*arc)[i] * 2.0 + (*arc)[i + 1]) * 0.25;
      *arc = s;
    }
  if (mean_height(a) > mean_height(b)) {
    out.upper = a;
    out.lower = b;
  } else {
    out.upper = b;
    out.lower = a;
  }
  return out;
}

// `margin_on_globe`: the margin is the aperture's rim where the lid rests on the eye
// (derived), not the built-in head's anterior lid row: roots step forward off it onto the
// lid's edge instead of outward through the lid's thickness.
void grow_lashes(const FrameMesh& skin, const SkinGrid& grid, const std::vector<Vec3>& margin, const Vec3& eye, bool upper,
                 bool margin_on_globe, const GroomSpec& spec, Jitter& jitter, std::vector<HairGroom::Strand>* out) {
  if (margin.size() < 2) return;
  if (grid.empty()) return;
  const Vec3 lateral = normalize(Vec3{margin.back().x - margin.front().x, 0, 0});
  const int count = upper ? spec.lash_count : static_cast<int>(std::lround(0.4 * spec.lash_count));
  const double max_len = spec.lash_length_mm * 1e-3 * (upper ? 1.0 : 0.55);
  for (int i = 0; i < count; ++i) {
    // Lashes start a little lateral of the inner canthus and thin out toward the ends.
    const double u = 0.1 + 0.86 * (i + jitter.in(0.1, 0.9)) / count;
    const Vec3 m = along_polyline(margin, u);
    const Vec3 radial = normalize(m - eye);
    // Roots on the anterior lid edge, in two to three irregular rows.
    const Vec3 step = margin_on_globe ? kForward : radial;
    const Vec3 target = m + step * jitter.in(0.0006, 0.0012) + kUp * (upper ? 0.0003 : -0.0003);
    const double peak = std::sin(kPi * std::clamp((u - 0.05) / 0.95, 0.0, 1.0));
    const double length_m = max_len * (0.5 + 0.5 * std::pow(peak, 0.7)) * jitter.in(0.85, 1.1);
    // Out of the lid forward, then curling up (upper) or down (lower), fanning out.
    const Vec3 splay = lateral * ((u - 0.45) * 0.7 + jitter.in(-0.08, 0.08));
    // Upper lashes leave the margin forward, level, then curl up until their tips point
    // nearly straight up (seen from the front they rise ~half their length over the
    // lid); lower lashes leave forward-down and droop.
    const Vec3 d0 = normalize(radial * 0.2 + kForward * 1.0 + kUp * (upper ? -0.05 : -0.35) + splay * 0.5);
    const Vec3 d1 = normalize(kForward * (upper ? 0.2 : 0.6) + kUp * (upper ? 1.0 : -0.55) + splay);
    Vec3 offsets[3];
    const double l3 = length_m / 3;
    offsets[0] = d0 * l3;
    offsets[1] = offsets[0] + normalize(d0 + d1) * l3;
    offsets[2] = offsets[1] + d1 * l3;
    out->push_back(make_strand(skin, grid, target, d0, offsets, 0.5e-3 * spec.lash_thickness_mm *
                               jitter.in(0.85, 1.15), 0.3, SurfacePart::Eyelash));
  }
}

}  // namespace

HairGroom::HairGroom(const FaceModel& model, const FrameMesh& rest_skin, const Vec3& origin, const GroomSpec& spec,
                     const std::vector<FrameMesh>& rest_meshes) {
  Jitter jitter{spec.seed * 0x2545f4914f6cdd1dull + 7};
  auto landmark = [&](const char* name) { return model.landmarks[static_cast<std::size_t>(*bone_index(name))] + origin; };
  const SkinGrid grid(rest_skin);  // one nearest-point index for every kind of hair
  if (spec.brows) {
    grow_brow(rest_skin, grid, landmark("brow.inner.l"), landmark("brow.outer.l"), spec, jitter, &strands_);
    grow_brow(rest_skin, grid, landmark("brow.inner.r"), landmark("brow.outer.r"), spec, jitter, &strands_);
  }
  brow_count_ = strands_.size();
  if (spec.lashes) {
    for (bool left : {true, false}) {
      const Vec3 eye = (left ? model.eye_centre_l : model.eye_centre_r) + origin;
      const LidMargins margins = lid_margins(model, rest_skin, origin, left);
      grow_lashes(rest_skin, grid, margins.upper, eye, true, margins.on_globe, spec, jitter, &strands_);
      grow_lashes(rest_skin, grid, margins.lower, eye, false, margins.on_globe, spec, jitter, &strands_);
    }
  }
  // The scalp last, from its own jitter stream: brows and lashes stay as without it.
  if (spec.scalp) {
    hairline_ = std::make_shared<const Hairline>(derive_hairline(model, rest_skin, rest_meshes, origin, spec));
    const std::size_t before = strands_.size();
    grow_scalp(rest_skin, grid, *hairline_, spec, &strands_);
    scalp_count_ = strands_.size() - before;
  }
}

HairGroom::~HairGroom() = default;

LidMargins lid_margins(const FaceModel& model, const FrameMesh& rest_skin, const Vec3& origin, bool left_eye) {
  const std::string side = left_eye ? "l" : "r";
  LidMargins named{margin_polyline(model, "eye." + side + ".margin.upper", origin),
                   margin_polyline(model, "eye." + side + ".margin.lower", origin)};
  if (named.upper.size() >= 2 && named.lower.size() >= 2) return named;
  const Vec3 centre = left_eye ? model.eye_centre_l : model.eye_centre_r;
  const double radius = globe_radius(model, centre);
  if (!(radius > 0)) return {};
  LidMargins rim = rim_lid_margins(rest_skin, centre + origin, radius);
  rim.on_globe = true;
  return rim;
}

Vec3 HairGroom::root(const FrameMesh& skin, std::size_t i) const {
  const Strand& s = strands_[i];
  return frame_at(skin, s.triangle, s.w1, s.w2, s.edge_a, s.edge_b).p;
}

std::vector<CurveSet> HairGroom::strands(const FrameMesh& skin) const {
  std::vector<CurveSet> sets(3);
  sets[0].name = "eyebrows";
  sets[0].part = SurfacePart::Eyebrow;
  sets[1].name = "eyelashes";
  sets[1].part = SurfacePart::Eyelash;
  sets[2].name = "scalp hair";
  sets[2].part = SurfacePart::ScalpHair;
  for (const Strand& s : strands_) {
    CurveSet& set = sets[s.part == SurfacePart::Eyebrow ? 0 : s.part == SurfacePart::Eyelash ? 1 : 2];
    const SurfaceFrame f = frame_at(skin, s.triangle, s.w1, s.w2, s.edge_a, s.edge_b);
    for (int k = 0; k < 4; ++k) {
      const Vec3 p = k == 0 ? f.p : f.p + f.t * s.local[k - 1].x + f.b * s.local[k - 1].y + f.n * s.local[k - 1].z;
      set.points.insert(set.points.end(), {static_cast<float>(p.x), static_cast<float>(p.y),
                                           static_cast<float>(p.z), s.radius[k]});
    }
  }
  std::erase_if(sets, [](const CurveSet& c) { return c.points.empty(); });
  return sets;
}

}  // namespace facefarm::anim
