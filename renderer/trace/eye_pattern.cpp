#include "renderer/trace/eye_pattern.h"

#include <algorithm>
#include <cmath>

#include "renderer/core/noise.h"

namespace facefarm {

namespace {

float smoothstep(float a, float b, float x) {
  const float t = std::clamp((x - a) / (b - a), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

Vec3f vertex_of(const anim::FrameMesh& m, std::uint32_t i) {
  return {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]};
}

// Local polar coordinates of p about the eye: h along the axis, r off it, angle phi from up.
void eye_local(const EyeFrame& e, const Vec3f& p, float* h, float* r, float* phi) {
  const Vec3f d = p - e.centre;
  *h = dot(d, e.axis);
  const Vec3f q = d - e.axis * *h;
  *r = length(q);
  const Vec3f side = cross(e.axis, e.up);
  *phi = std::atan2(dot(q, side), dot(q, e.up));
}

}  // namespace

std::vector<EyeFrame> find_eye_frames(const anim::FrameGeometry& geometry) {
  using anim::SurfacePart;
  // Vertices by part (pupil; iris; sclera), with duplicates: only centroids and extents.
  std::vector<Vec3f> pupil, iris, sclera;
  for (const auto& m : geometry.meshes) {
    for (std::size_t t = 0; t < m.parts.size(); ++t) {
      const SurfacePart part = m.parts[t];
      std::vector<Vec3f>* out = part == SurfacePart::Pupil ? &pupil
                                : part == SurfacePart::Iris ? &iris
                                : part == SurfacePart::Sclera ? &sclera : nullptr;
      if (!out) continue;
      for (int k = 0; k < 3; ++k) out->push_back(vertex_of(m, m.triangles[3 * t + k]));
    }
  }
  const std::vector<Vec3f>& centre_pts = pupil.empty() ? iris : pupil;
  if (centre_pts.empty() || sclera.empty()) return {};
  float split = 0;
  for (const Vec3f& p : centre_pts) split += p.x;
  split /= static_cast<float>(centre_pts.size());
  std::vector<EyeFrame> eyes;
  for (int side = 0; side < 2; ++side) {
    auto on_side = [&](const Vec3f& p) { return (p.x >= split) == (side == 0); };
    Vec3f pc;
    float n = 0;
    for (const Vec3f& p : centre_pts)
      if (on_side(p)) { pc += p; n += 1; }
    Vec3f lo(INFINITY), hi(-INFINITY);
    for (const Vec3f& p : sclera)
      if (on_side(p)) { lo = vmin(lo, p); hi = vmax(hi, p); }
    if (n == 0 || !(hi.x >= lo.x)) continue;
    pc = pc / n;
    EyeFrame e;
    e.centre = (lo + hi) * 0.5f;
    const Vec3f a = pc - e.centre;
    if (!(length(a) > 1e-6f)) continue;
    e.axis = normalize(a);
    Vec3f up = Vec3f{0, 0, 1} - e.axis * e.axis.z;
    if (!(length(up) > 1e-3f)) up = Vec3f{1, 0, 0} - e.axis * e.axis.x;
    e.up = normalize(up);
    float sum = 0, count = 0;
    for (const Vec3f& p : sclera)
      if (on_side(p)) { sum += length(p - e.centre); count += 1; }
    e.globe_radius = sum / count;
    for (const Vec3f& p : iris) {
      if (!on_side(p)) continue;
      const Vec3f d = p - e.centre;
      e.iris_radius = std::max(e.iris_radius, length(d - e.axis * dot(d, e.axis)));
    }
    if (!(e.iris_radius > 0)) e.iris_radius = 0.49f * e.globe_radius;
    eyes.push_back(e);
  }
  return eyes;
}

const EyeFrame* nearest_eye(const std::vector<EyeFrame>& eyes, const Vec3f& p) {
  const EyeFrame* best = nullptr;
  float best_d = INFINITY;
  for (const EyeFrame& e : eyes) {
    const float d = length(p - e.centre);
    if (d < best_d) { best_d = d; best = &e; }
  }
  return best;
}

float iris_pattern(float r, float angle) {
  // Coordinates on a cylinder (angle wraps without a seam), radial detail stretched.
  const float c = std::cos(angle), s = std::sin(angle);
  // Radial fibres: noise fine around the circle, coarse along the radius.
  const float fibres = fractal_noise(Vec3f{c * 9.0f, s * 9.0f, r * 2.5f}, 4, 0.55f, 11);
  const float fine = fractal_noise(Vec3f{c * 28.0f, s * 28.0f, r * 6.0f}, 2, 0.5f, 23);
  float v = 0.78f + 0.35f * fibres + 0.18f * fine;
  // Collarette: a lighter wavy ring at about 40 % of the radius.
  const float wave = 0.40f + 0.035f * fractal_noise(Vec3f{c * 3.0f, s * 3.0f, 0.5f}, 2, 0.5f, 5);
  v += 0.30f * std::exp(-sqr((r - wave) / 0.05f));
  // Crypts: darker lacunae where a coarse noise is high, in the ciliary zone.
  const float crypt = fractal_noise(Vec3f{c * 6.0f, s * 6.0f, r * 5.0f}, 2, 0.5f, 37);
  v *= 1.0f - 0.35f * smoothstep(0.25f, 0.45f, crypt) * smoothstep(0.45f, 0.6f, r);
  // Dark limbal ring and a darker pupillary ruff.
  v *= 1.0f - 0.55f * smoothstep(0.80f, 1.0f, r);
  v *= 1.0f - 0.3f * (1.0f - smoothstep(0.30f, 0.38f, r));
  return std::clamp(v, 0.25f, 1.6f);
}

Rgbf iris_albedo(const Rgbf& base, const EyeFrame& eye, const Vec3f& p) {
  float h, r, phi;
  eye_local(eye, p, &h, &r, &phi);
  const float rn = r / eye.iris_radius;
  const float v = iris_pattern(rn, phi);
  // The collarette and fibres are lighter and a little warmer (amber) than the base.
  const Rgbf warm{1.0f, 0.92f, 0.75f};
  Rgbf out = base * v;
  if (v > 1.0f) out = base + (base * warm) * (v - 1.0f);
  return vmin(vmax(out, base * 0.25f), Rgbf(1.0f));
}

float sclera_veins(float theta, float phi, float limbus_theta) {
  // Veins: thin ridges of a noise field, elongated towards the limbus (meridional).
  const float c = std::cos(phi), s = std::sin(phi);
  const Vec3f q{c * 7.0f, s * 7.0f, theta * 3.0f};
  const float n = fractal_noise(q, 4, 0.55f, 71);
  const float ridge = 1.0f - std::min(1.0f, std::abs(n) * 14.0f);  // thin lines where n ≈ 0
  const float n2 = fractal_noise(Vec3f{c * 16.0f, s * 16.0f, theta * 8.0f}, 3, 0.5f, 89);
  const float ridge2 = 1.0f - std::min(1.0f, std::abs(n2) * 20.0f);
  // Denser and stronger away from the limbus; none on the cornea.
  const float density = smoothstep(limbus_theta + 0.05f, limbus_theta + 0.9f, theta);
  return std::clamp(density * (0.7f * ridge + 0.45f * ridge2), 0.0f, 1.0f);
}

Rgbf sclera_albedo(const Rgbf& base, const EyeFrame& eye, const Vec3f& p) {
  float h, r, phi;
  eye_local(eye, p, &h, &r, &phi);
  const float theta = std::atan2(r, h);
  const float limbus = std::asin(std::clamp(eye.iris_radius / std::max(eye.globe_radius, 1e-6f), 0.0f, 1.0f));
  const float veins = sclera_veins(theta, phi, limbus);
  // Towards the canthi the sclera is a touch pinker and darker than at the limbus.
  const float edge = smoothstep(limbus + 0.3f, limbus + 1.3f, theta);
  const Rgbf vein_colour{0.62f, 0.20f, 0.18f};
  Rgbf out = base * (Rgbf(1.0f) - (Rgbf(1.0f) - Rgbf{0.97f, 0.90f, 0.88f}) * edge);
  out = out * (1.0f - 0.55f * veins) + base * vein_colour * (0.55f * veins);
  return vmin(vmax(out, Rgbf(0.0f)), Rgbf(1.0f));
}

}  // namespace facefarm
