// PLACEHOLDER (issue 2 scaffold): an ellipsoid "head" with 21 bones moved by q̂ toward a
// fixed smile. Issues 3 and 4 replace the timeline and the face with the real ones.
#include "anim/face_pipeline.h"

#include <algorithm>
#include <cmath>

#include "anim/bones.h"

namespace facefarm::anim {

namespace {
double q_hat_placeholder(double t, double td, double ts, double u) {
  if (t <= td) return 0;
  if (t >= 1 - ts) return u;
  const double s = (t - td) / (1 - td - ts);
  return u * (3 * s * s - 2 * s * s * s);
}
}  // namespace

struct FacePipeline::Impl {
  FaceSpec face;
  AnimationSpec animation;
  FrameMesh base;
};

FacePipeline::FacePipeline(const FaceSpec& face, const AnimationSpec& animation)
    : impl_(std::make_unique<Impl>()) {
  impl_->face = face;
  impl_->animation = animation;
  FrameMesh& m = impl_->base;
  m.name = "head";
  const int nu = 64, nv = 48;
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i <= nu; ++i) {
      const double th = M_PI * j / nv, ph = 2 * M_PI * i / nu;
      const double x = std::sin(th) * std::cos(ph), y = std::sin(th) * std::sin(ph), z = std::cos(th);
      m.positions.insert(m.positions.end(), {float(0.075 * x), float(0.095 * y), float(0.11 * z)});
      m.normals.insert(m.normals.end(), {float(x), float(y), float(z)});
      m.uvs.insert(m.uvs.end(), {float(i) / nu, float(j) / nv});
    }
  }
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const std::uint32_t a = j * (nu + 1) + i, b = a + 1, c = a + nu + 1, d = c + 1;
      m.triangles.insert(m.triangles.end(), {a, c, b, b, c, d});
      m.parts.insert(m.parts.end(), {SurfacePart::Skin, SurfacePart::Skin});
    }
  }
}

FacePipeline::~FacePipeline() = default;

double FacePipeline::duration_seconds() const {
  double d = 0;
  for (const auto& s : impl_->animation.timeline) d += s.duration_s;
  return d;
}

TimelineSample FacePipeline::sample(double seconds) const {
  TimelineSample out;
  double start = 0;
  const auto& tl = impl_->animation.timeline;
  for (std::size_t i = 0; i < tl.size(); ++i) {
    if (seconds <= start + tl[i].duration_s || i + 1 == tl.size()) {
      out.segment = static_cast<int>(i);
      out.t = std::clamp((seconds - start) / tl[i].duration_s, 0.0, 1.0);
      out.alpha = tl[i].alpha;
      out.to_state = tl[i].target.empty() ? "neutral" : tl[i].target[0].emotion;
      return out;
    }
    start += tl[i].duration_s;
  }
  return out;
}

FrameGeometry FacePipeline::geometry_at(double seconds) {
  const TimelineSample s = sample(seconds);
  FrameMesh m = impl_->base;
  // A "smile": points near the lower front are pulled up and out.
  const double q = s.alpha * q_hat_placeholder(s.t, 0.1, 0.2, 0.01);
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    const float y = m.positions[3 * v + 1], z = m.positions[3 * v + 2];
    if (y < 0 && z < 0) m.positions[3 * v + 2] += float(q * std::exp(-(z + 0.05) * (z + 0.05) / 0.0005));
  }
  FrameGeometry g;
  g.meshes.push_back(std::move(m));
  return g;
}

FaceStats FacePipeline::stats() const {
  FaceStats st;
  st.render_vertices = impl_->base.vertex_count();
  st.render_triangles = impl_->base.triangle_count();
  st.bones = kBoneCount;
  st.reference_length_m = 0.063;
  return st;
}

std::string FacePipeline::tables_hash() const { return "placeholder"; }

}  // namespace facefarm::anim
