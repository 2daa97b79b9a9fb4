#pragma once
// Float vector math for the renderer (the animation side uses the double Vec3 of
// anim/vec3.h). Vectors are world space unless a name says otherwise ("local" = the
// shading frame, +Z along the shading normal).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "anim/core/vec3.h"

namespace facefarm {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 0.31830988618379067154f;
constexpr float kInv2Pi = 0.15915494309189533577f;
constexpr float kInv4Pi = 0.07957747154594766788f;

struct Vec3f {
  float x = 0, y = 0, z = 0;
  constexpr Vec3f() = default;
  constexpr Vec3f(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  constexpr explicit Vec3f(float s) : x(s), y(s), z(s) {}
  explicit Vec3f(const Vec3& v)
      : x(static_cast<float>(v.x)), y(static_cast<float>(v.y)), z(static_cast<float>(v.z)) {}

  constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr Vec3f operator+(const Vec3f& o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3f operator-(const Vec3f& o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3f operator*(const Vec3f& o) const { return {x * o.x, y * o.y, z * o.z}; }
  constexpr Vec3f operator/(const Vec3f& o) const { return {x / o.x, y / o.y, z / o.z}; }
  constexpr Vec3f operator-() const { return {-x, -y, -z}; }
  constexpr Vec3f operator*(float s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3f operator/(float s) const { return {x / s, y / s, z / s}; }
  constexpr Vec3f& operator+=(const Vec3f& o) { x += o.x; y += o.y; z += o.z; return *this; }
  constexpr Vec3f& operator-=(const Vec3f& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  constexpr Vec3f& operator*=(const Vec3f& o) { x *= o.x; y *= o.y; z *= o.z; return *this; }
  constexpr Vec3f& operator*=(float s) { x *= s; y *= s; z *= s; return *this; }
  constexpr Vec3f& operator/=(float s) { x /= s; y /= s; z /= s; return *this; }
  constexpr bool operator==(const Vec3f&) const = default;
};

// Linear RGB radiance / reflectance triple; same storage as a vector.
using Rgbf = Vec3f;

constexpr Vec3f operator*(float s, const Vec3f& v) { return v * s; }
constexpr float dot(const Vec3f& a, const Vec3f& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline float absdot(const Vec3f& a, const Vec3f& b) { return std::fabs(dot(a, b)); }
constexpr Vec3f cross(const Vec3f& a, const Vec3f& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(const Vec3f& v) { return std::sqrt(dot(v, v)); }
constexpr float length_squared(const Vec3f& v) { return dot(v, v); }
inline Vec3f normalize(const Vec3f& v) {
  const float l = length(v);
  return l > 0 ? v / l : Vec3f{};
}
inline Vec3f vmin(const Vec3f& a, const Vec3f& b) {
  return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
inline Vec3f vmax(const Vec3f& a, const Vec3f& b) {
  return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
inline float max_component(const Vec3f& v) { return std::max(v.x, std::max(v.y, v.z)); }
inline bool is_black(const Rgbf& c) { return c.x == 0 && c.y == 0 && c.z == 0; }
inline bool is_finite(const Vec3f& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
// Rec.709 luminance of linear RGB.
constexpr float luminance(const Rgbf& c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }
inline Rgbf to_rgbf(const std::array<double, 3>& c) {
  return {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])};
}

inline float safe_sqrt(float x) { return std::sqrt(std::max(0.0f, x)); }
inline float sqr(float x) { return x * x; }
inline float clampf(float x, float lo, float hi) { return std::min(hi, std::max(lo, x)); }

// Orthonormal basis around a unit normal (Duff et al. 2017, branchless and continuous
// except at one point), used as the shading frame.
struct Frame {
  Vec3f s, t, n;
  Frame() = default;
  explicit Frame(const Vec3f& normal) : n(normal) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float b = n.x * n.y * a;
    s = {1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x};
    t = {b, sign + n.y * n.y * a, -n.y};
  }
  Vec3f to_local(const Vec3f& v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
  Vec3f to_world(const Vec3f& v) const { return s * v.x + t * v.y + n * v.z; }
};

struct Ray {
  Vec3f origin;
  Vec3f dir;  // unit length
  float tmax = INFINITY;
  float time = 0;  // within the shutter, [0, 1]: 0 = open (motion blur), else unused
  // A primitive the ray ignores (the hair strand it leaves; Embree ids), else none.
  unsigned skip_geometry = 0xffffffffu, skip_primitive = 0xffffffffu;
};

// Ray origin pushed off a surface along the geometric normal, on the side `dir` leaves
// to, by an amount that scales with the coordinates' magnitude (float spacing), so a
// secondary ray never re-hits the surface it starts on.
inline Vec3f offset_ray_origin(const Vec3f& p, const Vec3f& ng, const Vec3f& dir) {
  const float scale = std::max({1.0f, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
  const float eps = 2e-5f * scale;
  return dot(ng, dir) >= 0 ? p + ng * eps : p - ng * eps;
}

}  // namespace facefarm
