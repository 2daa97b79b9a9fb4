#include "anim/rig/lid_slide.h"

#include <algorithm>
#include <cmath>

#include "anim/core/geometry.h"

namespace facefarm::anim {

namespace {

bool is_eye(SurfacePart p) {
  return p == SurfacePart::Sclera || p == SurfacePart::Iris || p == SurfacePart::Pupil || p == SurfacePart::Cornea;
}

}  // namespace

double globe_radius(const FaceModel& model, const Vec3& centre) {
  std::vector<double> sclera, any;
  for (std::size_t m = 1; m < model.meshes.size(); ++m) {
    const CageMesh& c = model.meshes[m];
    std::size_t start = 0;
    for (std::size_t f = 0; f < c.face_count(); ++f) {
      const SurfacePart part = c.face_parts[f];
      for (int k = 0; k < c.face_sizes[f] && is_eye(part); ++k) {
        const double r = length(c.positions[c.face_indices[start + k]] - centre);
        if (r > 0.020) continue;
        any.push_back(r);
        if (part == SurfacePart::Sclera) sclera.push_back(r);
      }
      start += c.face_sizes[f];
    }
  }
  std::vector<double>& r = sclera.size() >= 8 ? sclera : any;
  if (r.empty()) return 0.0;
  std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
  return r[r.size() / 2];
}

LidSlide paint_lid_slide(const FaceModel& model) {
  LidSlide s;
  s.eyes[0] = {model.eye_centre_l, globe_radius(model, model.eye_centre_l)};
  s.eyes[1] = {model.eye_centre_r, globe_radius(model, model.eye_centre_r)};
  if (!(s.eyes[0].radius > 0 && s.eyes[1].radius > 0)) return s;
  const auto& pos = model.meshes.at(0).positions;
  for (std::size_t v = 0; v < pos.size(); ++v) {
    const int e = length(pos[v] - s.eyes[0].centre) < length(pos[v] - s.eyes[1].centre) ? 0 : 1;
    const Vec3 d = pos[v] - s.eyes[e].centre;
    const double r = length(d), R = s.eyes[e].radius;
    // In front of the globe (within 85 degrees of the gaze, -Y: the canthi too), on or just over it.
    if (r < R - 0.002 || r > R + 0.007 || -d.y < 0.08 * r) continue;
    s.vertex.push_back(static_cast<int>(v));
    s.eye.push_back(e);
    s.weight.push_back(static_cast<float>(1.0 - smoothstep(R + 0.0035, R + 0.007, r)));
    s.rest_radius.push_back(r);
  }
  return s;
}

std::vector<int> globe_clearance_candidates(const LidSlide& slide, const std::vector<float>& rest_limit) {
  std::vector<int> out;
  if (!(slide.eyes[0].radius > 0)) return out;
  for (std::size_t v = 0; v < rest_limit.size() / 3; ++v) {
    const Vec3 p{rest_limit[3 * v], rest_limit[3 * v + 1], rest_limit[3 * v + 2]};
    for (const auto& e : slide.eyes) {
      const Vec3 d = p - e.centre;
      const double r = length(d);
      if (r < e.radius + 0.020 && r > e.radius - 0.008 && -d.y >= 0.0) out.push_back(static_cast<int>(v));
    }
  }
  return out;
}

void apply_globe_clearance(const LidSlide& slide, const std::vector<int>& candidates, std::vector<float>& limit) {
  for (int v : candidates) {
    Vec3 p{limit[3 * v], limit[3 * v + 1], limit[3 * v + 2]};
    for (const auto& e : slide.eyes) {
      const Vec3 d = p - e.centre;
      const double r = length(d), clear = e.radius + 0.0001;
      if (r >= clear || !(r > 1e-6) || -d.y < 0.34 * r) continue;
      p = e.centre + d * (clear / r);
    }
    limit[3 * v] = static_cast<float>(p.x), limit[3 * v + 1] = static_cast<float>(p.y), limit[3 * v + 2] = static_cast<float>(p.z);
  }
}

void apply_lid_slide(const LidSlide& slide, std::vector<Vec3>& skin) {
  for (std::size_t i = 0; i < slide.vertex.size(); ++i) {
    const LidSlide::Eye& e = slide.eyes[slide.eye[i]];
    Vec3& p = skin[slide.vertex[i]];
    const Vec3 d = p - e.centre;
    const double r = length(d);
    if (!(r > 1e-6)) continue;
    const double target = std::max(slide.rest_radius[i], e.radius + 0.0002);
    p += (e.centre + d * (target / r) - p) * slide.weight[i];
  }
}

}  // namespace facefarm::anim
