#include "anim/rig/skin_tint.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "anim/core/geometry.h"
#include "anim/model/bones.h"
#include "anim/rig/lid_slide.h"

namespace facefarm::anim {

namespace {

// Brow hair coverage at p (face frame, metres) for the brow between the inner and outer
// landmarks of one side, mirrored to |x|; head_drop (metres) lowers the head's centre line.
double brow_coverage(const Vec3& p, Vec3 inner, Vec3 outer, double head_drop) {
  inner.x = std::fabs(inner.x);
  outer.x = std::fabs(outer.x);
  const double span = outer.x - inner.x;
  if (!(span > 1e-3)) return 0.0;
  const double t = (std::fabs(p.x) - inner.x) / span;
  const double t0 = -0.004 / span, t1 = 1.0 + 0.006 / span;
  if (t <= t0 || t >= t1) return 0.0;
  const double tc = std::clamp(t, 0.0, 1.0);
  // Centre line through both landmarks with a 1.5 mm arch; taller at the head. Painted on
  // the refined surface the band shows at its full size: 9 mm at the head (11 mm made the
  // ICT brows heavy blocks, and its smile at alpha 0.6 read neutral), soft-edged like hair.
  // A head that needs it sits lower than the line through the landmarks (face.brow_head_drop:
  // the full drop at the inner end, none from 45 % of the way to the tail), as the ICT head's
  // brow.inner marks the brow's upper edge (docs/expressions/attribution.md). 0: exactly the line.
  const double drop = head_drop * (1.0 - smoothstep(0.0, 0.45, tc));
  const double zc = inner.z + tc * (outer.z - inner.z) + 0.0015 * std::sin(std::numbers::pi * tc) - drop;
  const double yc = inner.y + tc * (outer.y - inner.y);
  const double half = 0.0045 + tc * (0.0020 - 0.0045);
  const double along = smoothstep(t0, t0 + 0.004 / span, t) * (1.0 - smoothstep(t1 - 0.003 / span, t1, t));
  const double across = 1.0 - smoothstep(half - 0.0025, half + 0.0010, std::fabs(p.z - zc));
  const double depth = 1.0 - smoothstep(0.006, 0.010, std::fabs(p.y - yc));
  return along * across * depth;
}

}  // namespace

SkinTint paint_skin_tint(const FaceModel& model, const SkinTintOptions& options) {
  const CageMesh& skin = model.meshes.at(0);
  const std::size_t n = skin.positions.size();
  SkinTint t{std::vector<float>(n, 0.0f), std::vector<float>(n, 0.0f)};

  // Brows: each side from its own landmarks.
  t.brow = paint_brows(model, skin.positions, options.brow_density, options.brow_head_drop_m);

  // Lid margins: the builder's named margin rows, or the skin's boundary in front of an eye.
  if (options.lid_margin_density > 0) {
    const double upper = options.lid_margin_density, lower = 0.6 * options.lid_margin_density;
    bool named = false;
    for (const char* side : {"l", "r"})
      for (const auto& [which, density] : {std::pair{"upper", upper}, std::pair{"lower", lower}}) {
        const auto it = skin.vertex_sets.find(std::string("eye.") + side + ".margin." + which);
        if (it == skin.vertex_sets.end()) continue;
        named = true;
        for (int v : it->second) t.lid_margin[v] = static_cast<float>(density);
      }
    if (!named) {
      // No named rows: the skin that touches the globe in front of an eye (rest radius
      // within 1.2 mm of the globe's) is the lid's inner margin, seen as the lash line.
      const double radius[2] = {globe_radius(model, model.eye_centre_l), globe_radius(model, model.eye_centre_r)};
      const Vec3 centre[2] = {model.eye_centre_l, model.eye_centre_r};
      for (std::size_t v = 0; v < n; ++v) {
        const Vec3& p = skin.positions[v];
        for (int e = 0; e < 2; ++e) {
          const Vec3& c = centre[e];
          const double R = radius[e], r = length(p - c);
          if (R > 0 && r < R + 0.0012 && r > R - 0.002 && -(p.y - c.y) > 0.5 * r)
            t.lid_margin[v] = static_cast<float>(p.z > c.z ? upper : lower);
        }
      }
    }
  }
  return t;
}

std::vector<float> paint_brows(const FaceModel& model, const std::vector<Vec3>& points, double density,
                               double head_drop_m) {
  return paint_brows(model, points, density, head_drop_m, head_drop_m);
}

std::vector<float> paint_brows(const FaceModel& model, const std::vector<Vec3>& points, double density,
                               double head_drop_left_m, double head_drop_right_m) {
  // Each side's band from its own landmarks (mirrored to |x|).
  std::vector<float> b(points.size(), 0.0f);
  if (!(density > 0)) return b;
  const auto L = [&](const char* name) { return model.landmarks[*bone_index(name)]; };
  const Vec3 in_l = L("brow.inner.l"), out_l = L("brow.outer.l"), in_r = L("brow.inner.r"), out_r = L("brow.outer.r");
  for (std::size_t v = 0; v < points.size(); ++v) {
    const Vec3& p = points[v];
    b[v] = static_cast<float>(density * (p.x >= 0 ? brow_coverage(p, in_l, out_l, head_drop_left_m)
                                                : brow_coverage(p, in_r, out_r, head_drop_right_m)));
  }
  return b;
}

BrowHeadFollow brow_head_follow(const ActionUnitTable& table, double at_e_m) {
  return {at_e_m, fold_key(table, 4, "brow.inner.l"), fold_key(table, 4, "brow.inner.r")};
}

std::array<double, 2> brow_head_follow_drops(const BrowHeadFollow& follow, const BonePose& pose) {
  if (!(follow.at_e_m > 0)) return {0.0, 0.0};
  // Linear from kBrowFollowFrom to 1: below it the brow head's "AU4" is other AUs' crosstalk.
  const auto share = [&](const FoldKey& k) {
    return std::clamp((driver_activation({{k}}, pose) - kBrowFollowFrom) / (1.0 - kBrowFollowFrom), 0.0, 1.0);
  };
  return {follow.at_e_m * share(follow.left), follow.at_e_m * share(follow.right)};
}

namespace {

// Dark brown brow hair (linear 0.09, 0.055, 0.04) over the default skin (0.62, 0.43, 0.34).
constexpr float kHairOverSkin[3] = {0.09f / 0.62f, 0.055f / 0.43f, 0.04f / 0.34f};

}  // namespace

void repaint_brows(const std::vector<float>& from, const std::vector<float>& to, std::vector<float>& scale) {
  const std::size_t n = std::min({from.size(), to.size(), scale.size() / 3});
  for (std::size_t v = 0; v < n; ++v) {
    if (from[v] == to[v]) continue;
    const float a = std::clamp(from[v], 0.0f, 1.0f), b = std::clamp(to[v], 0.0f, 1.0f);
    for (int c = 0; c < 3; ++c)
      scale[3 * v + c] *= (1.0f - b * (1.0f - kHairOverSkin[c])) / (1.0f - a * (1.0f - kHairOverSkin[c]));
  }
}

std::vector<float> albedo_scale(const std::vector<float>& brow, const std::vector<float>& lid_margin) {
  // Brow hair over the skin (kHairOverSkin); the lash line near black.
  static constexpr float lash[3] = {0.12f, 0.11f, 0.11f};
  const std::size_t n = std::min(brow.size(), lid_margin.size());
  std::vector<float> s(3 * n);
  for (std::size_t v = 0; v < n; ++v) {
    const float b = std::clamp(brow[v], 0.0f, 1.0f), m = std::clamp(lid_margin[v], 0.0f, 1.0f);
    for (int c = 0; c < 3; ++c) s[3 * v + c] = (1.0f - b * (1.0f - kHairOverSkin[c])) * (1.0f - m * (1.0f - lash[c]));
  }
  return s;
}

namespace {

// A vermilion border: height z (metres, face frame) and front depth y at lateral |x|,
// linear between the midline, the paramedian and the corner landmark; flat beyond.
struct LipBorder {
  double x[3], y[3], z[3];
  void at(double ax, double* out_y, double* out_z) const {
    if (ax <= x[1]) {
      const double t = x[1] > 1e-6 ? ax / x[1] : 1.0;
      *out_y = y[0] + t * (y[1] - y[0]);
      *out_z = z[0] + t * (z[1] - z[0]);
      return;
    }
    const double t = std::min(1.0, (ax - x[1]) / std::max(1e-6, x[2] - x[1]));
    *out_y = y[1] + t * (y[2] - y[1]);
    *out_z = z[1] + t * (z[2] - z[1]);
  }
};

LipBorder lip_border(const FaceModel& model, const char* mid, const char* para, const char* corner) {
  const auto L = [&](const std::string& name) { return model.landmarks[*bone_index(name)]; };
  const Vec3 m = L(mid), p = L(para), c = L(corner);
  return {{0.0, std::fabs(p.x), std::fabs(c.x)}, {m.y, p.y, c.y}, {m.z, p.z, c.z}};
}

}  // namespace

bool has_lips_part(const CageMesh& cage) {
  return std::find(cage.face_parts.begin(), cage.face_parts.end(), SurfacePart::Lips) != cage.face_parts.end();
}

std::vector<float> paint_lip_tint(const FaceModel& model, const FrameMesh& rest_surface, double strength) {
  const std::size_t n = rest_surface.positions.size() / 3;
  std::vector<float> c(n, 0.0f);
  if (!(strength > 0)) return c;
  // The lining: vertices with no triangle of another part (the opening's rim stays red).
  std::vector<char> lips_side(n, 0);
  for (std::size_t t = 0; t < rest_surface.parts.size(); ++t)
    if (rest_surface.parts[t] != SurfacePart::MouthInterior)
      for (int k = 0; k < 3; ++k) lips_side[rest_surface.triangles[3 * t + k]] = 1;
  // Each side's borders from its own landmarks.
  const LipBorder upper[2] = {lip_border(model, "lip.upper", "lip.upper.l", "lip.corner.l"),
                              lip_border(model, "lip.upper", "lip.upper.r", "lip.corner.r")};
  const LipBorder lower[2] = {lip_border(model, "lip.bottom", "lip.bottom.l", "lip.corner.l"),
                              lip_border(model, "lip.bottom", "lip.bottom.r", "lip.corner.r")};
  const double e = kLipTintEdge;
  for (std::size_t v = 0; v < n; ++v) {
    if (!lips_side[v]) continue;
    const Vec3 p{rest_surface.positions[3 * v], rest_surface.positions[3 * v + 1], rest_surface.positions[3 * v + 2]};
    const int side = p.x >= 0 ? 0 : 1;
    const double ax = std::fabs(p.x);
    if (ax > upper[side].x[2] + e) continue;
    double yu, zu, yl, zl;
    upper[side].at(ax, &yu, &zu);
    lower[side].at(ax, &yl, &zl);
    // Front is -y: only the lips' front, not the head's back at the same x, z.
    if (p.y < std::min(yu, yl) - 0.005 || p.y > std::max(yu, yl) + 0.007) continue;
    // Full red up to the border, fading to skin over kLipTintEdge beyond it.
    const double across = smoothstep(-e, 0.0, zu - p.z) * smoothstep(-e, 0.0, p.z - zl);
    const double along = 1.0 - smoothstep(upper[side].x[2], upper[side].x[2] + e, ax);
    c[v] = static_cast<float>(strength * across * along);
  }
  return c;
}

void apply_lip_tint(const std::vector<float>& coverage, std::vector<float>& scale) {
  const std::size_t n = std::min(coverage.size(), scale.size() / 3);
  for (std::size_t v = 0; v < n; ++v) {
    const float k = std::clamp(coverage[v], 0.0f, 1.0f);
    for (int ch = 0; ch < 3; ++ch) scale[3 * v + ch] *= 1.0f - k * (1.0f - kLipOverSkin[ch]);
  }
}

}  // namespace facefarm::anim
