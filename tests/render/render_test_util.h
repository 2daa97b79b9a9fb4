#pragma once
// Helpers shared by the analytic render tests: tiny scenes, test meshes, image stats,
// and an optional sRGB PNG preview (set FACEFARM_TEST_PREVIEW_DIR to look at renders).
#include <cmath>
#include <cstdlib>
#include <string>

#include <OpenImageIO/imageio.h>

#include "anim/rig/frame_mesh.h"
#include "renderer/core/math.h"
#include "renderer/core/image.h"
#include "renderer/scene/scene_parser.h"
#include "renderer/trace/frame_renderer.h"

namespace facefarm::test {

// UV sphere of `radius` at `centre`, normals outward (or inward when inside_out, with the
// winding flipped to match), all triangles of `part`.
inline anim::FrameMesh uv_sphere(float radius, Vec3 centre, int nu, int nv, bool inside_out,
                                 anim::SurfacePart part = anim::SurfacePart::Other) {
  anim::FrameMesh m;
  m.name = "sphere";
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i <= nu; ++i) {
      const double th = M_PI * j / nv, ph = 2 * M_PI * i / nu;
      const double x = std::sin(th) * std::cos(ph), y = std::sin(th) * std::sin(ph), z = std::cos(th);
      const double s = inside_out ? -1 : 1;
      m.positions.insert(m.positions.end(), {float(centre.x + radius * x), float(centre.y + radius * y),
                                             float(centre.z + radius * z)});
      m.normals.insert(m.normals.end(), {float(s * x), float(s * y), float(s * z)});
    }
  }
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const std::uint32_t a = j * (nu + 1) + i, b = a + 1, c = a + nu + 1, d = c + 1;
      // Outward CCW for this parameterisation is (a, c, b), (b, c, d).
      if (inside_out) m.triangles.insert(m.triangles.end(), {a, b, c, b, d, c});
      else m.triangles.insert(m.triangles.end(), {a, c, b, b, c, d});
      m.parts.insert(m.parts.end(), {part, part});
    }
  }
  return m;
}

inline anim::FrameGeometry single(anim::FrameMesh m) {
  anim::FrameGeometry g;
  g.meshes.push_back(std::move(m));
  return g;
}

// Axis-aligned box [lo, hi] (metres) of skin as one mesh named "slab", faces outward (CCW from outside), flat normals;
// `skip_bottom` leaves the z = lo.z face out (an open mesh).
inline anim::FrameGeometry skin_box(const Vec3f& lo, const Vec3f& hi, bool skip_bottom = false) {
  anim::FrameMesh m;
  m.name = "slab";
  m.deforming = false;
  auto quad = [&](Vec3f a, Vec3f b, Vec3f c, Vec3f d) {  // CCW seen from outside
    const Vec3f n = normalize(cross(b - a, c - a));
    const auto base = static_cast<std::uint32_t>(m.positions.size() / 3);
    for (const Vec3f& p : {a, b, c, d}) {
      m.positions.insert(m.positions.end(), {p.x, p.y, p.z});
      m.normals.insert(m.normals.end(), {n.x, n.y, n.z});
    }
    m.triangles.insert(m.triangles.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    m.parts.insert(m.parts.end(), 2, anim::SurfacePart::Skin);
  };
  const float x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
  quad({x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1});                   // top +z
  if (!skip_bottom) quad({x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0});  // bottom
  quad({x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1});                   // -y
  quad({x1, y1, z0}, {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1});                   // +y
  quad({x0, y1, z0}, {x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1});                   // -x
  quad({x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1});                   // +x
  anim::FrameGeometry g;
  g.meshes.push_back(std::move(m));
  return g;
}

// Mean of channel c over the pixel rectangle [x0, x1) × [y0, y1).
inline double channel_mean(const Image& img, int c, int x0, int y0, int x1, int y1) {
  double s = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) s += img.at(x, y, c);
  return s / ((x1 - x0) * (y1 - y0));
}
inline double channel_mean(const Image& img, int c) { return channel_mean(img, c, 0, 0, img.width, img.height); }

// Standard error of the image-wide mean of channel c, from the pixel-to-pixel spread
// (pixels are independent estimates of the same value in the uniform-radiance scenes).
inline double channel_standard_error(const Image& img, int c) {
  const double m = channel_mean(img, c);
  double v = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) v += (img.at(x, y, c) - m) * (img.at(x, y, c) - m);
  const double n = static_cast<double>(img.width) * img.height;
  return std::sqrt(v / (n - 1) / n);
}

// Writes an sRGB PNG of R,G,B (exposure in stops) when FACEFARM_TEST_PREVIEW_DIR is set.
inline void maybe_write_preview(const Image& img, const std::string& name, float exposure = 0) {
  const char* dir = std::getenv("FACEFARM_TEST_PREVIEW_DIR");
  if (!dir) return;
  std::vector<unsigned char> px(static_cast<std::size_t>(img.width) * img.height * 3);
  const float scale = std::exp2(exposure);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c) {
        float v = std::max(0.0f, img.at(x, y, c) * scale);
        v = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
        px[(static_cast<std::size_t>(y) * img.width + x) * 3 + c] =
            static_cast<unsigned char>(std::lround(std::min(1.0f, v) * 255));
      }
  const std::string path = std::string(dir) + "/" + name + ".png";
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return;
  OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::UINT8);
  if (out->open(path, spec)) {
    out->write_image(OIIO::TypeDesc::UINT8, px.data());
    out->close();
  }
}

}  // namespace facefarm::test
