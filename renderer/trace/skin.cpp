#include "renderer/trace/skin.h"

#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <vector>

#include "renderer/core/rng.h"
#include "renderer/trace/bsdfs.h"

namespace facefarm {

namespace {

const Quadrature& quadrature() {
  static const Quadrature q = gauss_legendre_01(48);
  return q;
}

// H(μ) at the quadrature nodes, from the fixed point of
// 1/H(μ) = √(1−ω) + (ω/2) ∫₀¹ μ' H(μ') / (μ + μ') dμ' (the form that converges for ω → 1).
std::vector<double> h_function(double omega) {
  const Quadrature& q = quadrature();
  const std::size_t n = q.x.size();
  const double s = std::sqrt(std::max(0.0, 1 - omega));
  std::vector<double> h(n, 1.0), next(n);
  for (int it = 0; it < 2000; ++it) {
    double change = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double integral = 0;
      for (std::size_t j = 0; j < n; ++j) integral += q.w[j] * q.x[j] * h[j] / (q.x[i] + q.x[j]);
      next[i] = 1.0 / (s + 0.5 * omega * integral);
      change = std::max(change, std::fabs(next[i] - h[i]));
    }
    h.swap(next);
    if (change < 1e-13) break;
  }
  return h;
}

// A over s = √(1−ω) on a uniform grid: smooth in s (A ≈ 1 − 2.31 s near ω = 1). Written
// out once rather than solved per process: the 257 H-function solves cost 334 M
// instructions (26 ms), and built lazily they stalled every render thread at the first
// frame's first skin hit.
constexpr int kInversionTableSize = 257;
constexpr std::array<double, kInversionTableSize> kReflectanceTable = {
#include "renderer/trace/skin_albedo_table.inc"
};

inline float unit_float(std::uint64_t seed, std::uint64_t i) {
  return u32_to_unit_float(static_cast<std::uint32_t>(hash_values(seed, i) >> 32));
}

}  // namespace

// Newton on P_n from the Chebyshev guess.
Quadrature gauss_legendre_01(int n) {
  Quadrature q;
  for (int i = 0; i < n; ++i) {
    double z = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 1;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::fabs(dz) < 1e-15) break;
    }
    q.x.push_back(0.5 * (1 - z));
    q.w.push_back(1.0 / ((1 - z * z) * dp * dp));  // 2/((1−z²)P'²) halved for [0, 1]
  }
  return q;
}

double halfspace_diffuse_reflectance(double omega) {
  if (omega <= 0) return 0;
  if (omega >= 1) return 1;
  const Quadrature& q = quadrature();
  const std::vector<double> h = h_function(omega);
  double h1 = 0;
  for (std::size_t i = 0; i < h.size(); ++i) h1 += q.w[i] * q.x[i] * h[i];
  return 1 - 2 * std::sqrt(1 - omega) * h1;
}

double h_function_moment0(double omega) {
  const Quadrature& q = quadrature();
  const std::vector<double> h = h_function(omega);
  double h0 = 0;
  for (std::size_t i = 0; i < h.size(); ++i) h0 += q.w[i] * h[i];
  return h0;
}

std::span<const double> albedo_inversion_table() { return kReflectanceTable; }

float single_scattering_albedo(float reflectance) {
  const std::array<double, kInversionTableSize>& t = kReflectanceTable;
  const double r = std::clamp(static_cast<double>(reflectance), 0.0, 1.0);
  // t decreases from 1 (s = 0) to 0 (s = 1): find the bracketing cell.
  int lo = 0, hi = kInversionTableSize - 1;
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (t[static_cast<std::size_t>(mid)] > r ? lo : hi) = mid;
  }
  const double t0 = t[static_cast<std::size_t>(lo)], t1 = t[static_cast<std::size_t>(hi)];
  const double f = t0 > t1 ? (t0 - r) / (t0 - t1) : 0;
  const double s = (lo + std::clamp(f, 0.0, 1.0)) / (kInversionTableSize - 1);
  return static_cast<float>(1 - s * s);
}

// --- Specular layer -----------------------------------------------------------------

namespace {
// Both directions mirrored into the upper hemisphere (two-sided reflector); false when
// they lie on different sides.
// ... and their half vector m.
bool mirror_up(const Vec3f& wo, const Vec3f& wi, Vec3f* o, Vec3f* i, Vec3f* m) {
  if (wo.z * wi.z <= 0) return false;
  const float sign = wo.z > 0 ? 1.0f : -1.0f;
  *o = {wo.x, wo.y, wo.z * sign};
  *i = {wi.x, wi.y, wi.z * sign};
  *m = *o + *i;
  if (length_squared(*m) == 0) return false;
  *m = normalize(*m);
  return true;
}
}  // namespace

float SkinSpecular::eval(const Vec3f& wo, const Vec3f& wi) const {
  Vec3f o, i, m;
  if (!mirror_up(wo, wi, &o, &i, &m)) return 0;
  const GgxDistribution a{alpha1}, b{alpha2};
  const float dg = (1 - lobe2_weight) * a.d(m) * a.g(o, i) + lobe2_weight * b.d(m) * b.g(o, i);
  return fresnel_dielectric(dot(o, m), eta) * dg / (4.0f * o.z);
}

float SkinSpecular::pdf(const Vec3f& wo, const Vec3f& wi) const {
  Vec3f o, i, m;
  if (!mirror_up(wo, wi, &o, &i, &m)) return 0;
  const GgxDistribution a{alpha1}, b{alpha2};
  const float pm = (1 - lobe2_weight) * a.visible_pdf(o, m) + lobe2_weight * b.visible_pdf(o, m);
  return pm / (4.0f * std::fabs(dot(o, m)));
}

bool SkinSpecular::sample(const Vec3f& wo, float uc, Point2f u, Vec3f* wi, float* pdf_out,
                          float* weight) const {
  if (wo.z == 0) return false;
  const float sign = wo.z > 0 ? 1.0f : -1.0f;
  const Vec3f o{wo.x, wo.y, wo.z * sign};
  const GgxDistribution lobe{uc < lobe2_weight ? alpha2 : alpha1};
  const Vec3f m = lobe.sample_visible(o, u);
  const Vec3f i = m * (2.0f * dot(o, m)) - o;
  if (i.z <= 0) return false;
  *wi = {i.x, i.y, i.z * sign};
  *pdf_out = pdf(wo, *wi);
  if (!(*pdf_out > 0)) return false;
  *weight = eval(wo, *wi) / *pdf_out;
  return true;
}

// --- Random walk --------------------------------------------------------------------

SubsurfaceMedium skin_medium(const Rgbf& base, const Rgbf& mean_free_path_m, float thickness_m) {
  SubsurfaceMedium m;
  for (int c = 0; c < 3; ++c) {
    const SlabMedium slab = slab_inversion(base[c], std::max(mean_free_path_m[c], 1e-9f), thickness_m);
    m.omega[c] = slab.omega;
    m.sigma_t[c] = 1.0f / slab.mean_free_path_m;
    // Krivanek & d'Eon 2014, eq. 67: the diffusion eigenvalue of an isotropic medium.
    const double w = std::clamp(static_cast<double>(m.omega[c]), 1e-3, 0.999);
    const double nu = 1.0 / std::sqrt(1.0 - std::pow(w, 2.44294 - 0.0215813 * w + 0.578637 / w));
    m.dwivedi_nu[c] = static_cast<float>(std::max(nu, 1.0001));
    const double nu_f = m.dwivedi_nu[c];
    m.dwivedi_norm[static_cast<std::size_t>(c)] = 2.0 * M_PI * std::log((nu_f + 1) / (nu_f - 1));
  }
  return m;
}

namespace {
// How far a walk ray starting on a surface point p skips, so it cannot meet the triangle
// it starts on again (metres, relative to p's magnitude: float spacing grows with it).
float walk_start_offset(const Vec3f& p) {
  return 4e-6f * std::max({1.0f, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
}
}  // namespace

float skin_thickness(const EmbreeScene& scene, unsigned geometry, const Vec3f& p, const Vec3f& ng,
                     std::uint64_t* rays, float time) {
  // The same start as a walk's first flight: on the surface, past the entry triangle.
  const float tnear = walk_start_offset(p);
  WalkHit hit;
  ++*rays;
  if (!scene.intersect_walk(Ray{p, -ng, INFINITY, time}, geometry, scene.walk_caps_of(geometry), tnear, &hit))
    return INFINITY;
  // An opening's cap (the body continues past it: thick), or the mesh met from outside.
  return hit.geometry == geometry && dot(-ng, hit.ng) > 0 ? hit.t : INFINITY;
}

namespace {
// The walk's three channels (and a pad lane that repeats channel 0, so it holds only
// values channel 0 does) in one SSE register: a step's flights, densities and weights
// are computed for all channels at once, in single precision (renormalised every step,
// so the products stay near 1).
typedef float Lanes __attribute__((vector_size(16)));
typedef std::int32_t IntLanes __attribute__((vector_size(16)));

inline Lanes splat(float x) { return Lanes{x, x, x, x}; }
inline Lanes lanes_of(const Rgbf& c) { return Lanes{c.x, c.y, c.z, c.x}; }

// e^x per lane for x ≤ 0 (Cephes' expf: x = n·ln2 + r, |r| ≤ ln2/2, a degree-7
// polynomial in r, 2^n by the exponent bits), relative error < 2·10⁻⁷; below −87 it
// returns e^−87 (≈ 10⁻³⁸) rather than 0 or a subnormal, which the densities tolerate.
// Two of these replace six calls of expf per step (a third of the walk's own instructions).
inline Lanes exp_lanes(Lanes x) {
  x = x < splat(-87.0f) ? splat(-87.0f) : x;
  // n = round(x / ln2), by the 1.5·2²³ rounding trick (|x / ln2| < 2²²).
  const Lanes magic = splat(12582912.0f);
  const Lanes shifted = x * splat(1.44269504088896341f) + magic;
  const Lanes n = shifted - magic;
  const Lanes r = x - n * splat(0.693359375f) + n * splat(2.12194440e-4f);
  Lanes p = splat(1.9875691500e-4f);
  p = p * r + splat(1.3981999507e-3f);
  p = p * r + splat(8.3334519073e-3f);
  p = p * r + splat(4.1665795894e-2f);
  p = p * r + splat(1.6666665459e-1f);
  p = p * r + splat(5.0000001201e-1f);
  p = p * r * r + r + splat(1.0f);
  const IntLanes exponent = (__builtin_convertvector(n, IntLanes) + 127) << 23;
  Lanes scale;
  std::memcpy(&scale, &exponent, sizeof scale);
  return p * scale;
}

// Mirrorings at caps within one flight before the walk is given up: a flight meets a
// cap's fan at most a few times (its triangles are the cut's one surface); more means a
// numerical trap between two cap triangles.
constexpr int kMaxCapMirrors = 16;

// −ln(1 − u) for u ∈ [0, 1): a flight's optical depth from its uniform number. Cephes'
// logf (1 − u = 2^e·m, m ∈ [√½, √2), a degree-8 polynomial in m − 1; 1 − u is exact for
// the walk's 24-bit numbers), relative error < 3·10⁻⁷, in less than half of log1pf's instructions.
inline float flight_depth(float u) {
  const float x = 1.0f - u;
  std::int32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  int e = ((bits >> 23) & 0xff) - 126;  // x = 2^e · m with m ∈ [0.5, 1)
  bits = (bits & 0x007fffff) | 0x3f000000;
  float m;
  std::memcpy(&m, &bits, sizeof m);
  if (m < 0.707106781186547524f) {
    --e;
    m = m + m - 1.0f;
  } else {
    m = m - 1.0f;
  }
  const float z = m * m;
  float y = 7.0376836292e-2f;
  y = y * m - 1.1514610310e-1f;
  y = y * m + 1.1676998740e-1f;
  y = y * m - 1.2420140846e-1f;
  y = y * m + 1.4249322787e-1f;
  y = y * m - 1.6668057665e-1f;
  y = y * m + 2.0000714765e-1f;
  y = y * m - 2.4999993993e-1f;
  y = y * m + 3.3333331174e-1f;
  y = y * m * z;
  const float fe = static_cast<float>(e);
  y += -2.12194440e-4f * fe - 0.5f * z;
  return -(m + y + 0.693359375f * fe);
}

// (sin 2πv, cos 2πv) for v ∈ [0, 1): a quarter turn chosen by rounding 4v, Cephes'
// sinf/cosf polynomials on the rest (|angle| ≤ π/4), absolute error < 2·10⁻⁷ — the
// walk's azimuths, without a call of sincosf.
inline void sincos_turn(float v, float* s, float* c) {
  const float x = 4.0f * v;
  const float q = (x + 12582912.0f) - 12582912.0f;  // round to nearest (1.5·2²³ trick)
  const float a = (x - q) * 1.57079632679489662f, a2 = a * a;
  const float sa = a + a * a2 * ((-1.9515295891e-4f * a2 + 8.3321608736e-3f) * a2 - 1.6666654611e-1f);
  const float ca = 1.0f - 0.5f * a2 + a2 * a2 * ((2.443315711809948e-5f * a2 - 1.388731625493765e-3f) * a2 + 4.166664568298827e-2f);
  switch (static_cast<int>(q) & 3) {
    case 0: *s = sa; *c = ca; break;
    case 1: *s = ca; *c = -sa; break;
    case 2: *s = -sa; *c = -ca; break;
    default: *s = -ca; *c = sa; break;
  }
}
}  // namespace

float exp_lanes_for_test(float x) { return exp_lanes(splat(x))[0]; }
float flight_depth_for_test(float u) { return flight_depth(u); }
Vec3f sincos_turn_for_test(float v) {
  float s, c;
  sincos_turn(v, &s, &c);
  return {s, c, 0.0f};
}

namespace {
std::atomic<std::uint64_t> leaked_walks{0};
}  // namespace

std::uint64_t leaked_walk_count() { return leaked_walks.load(std::memory_order_relaxed); }

bool random_walk(const EmbreeScene& scene, unsigned geometry, const Vec3f& p, const Vec3f& ng,
                 const SubsurfaceMedium& medium, Point2f u_entry, float u_channel, std::uint64_t seed,
                 WalkExit* exit, std::uint64_t* rays, float time) {
  const Frame inward(-ng);
  const Frame guide(ng);  // Dwivedi's axis: back out through the entry surface
  Vec3f dir = inward.to_world(square_to_cosine_hemisphere(u_entry));
  Vec3f pos = p;
  // The first flight starts on the surface itself (an offset origin would start every
  // walk a fixed depth below it, losing a few per cent of the single scattering); it
  // skips only the entry triangle's own hit, within the float spacing there.
  float tnear = walk_start_offset(p);
  const int hero = std::min(2, static_cast<int>(u_channel * 3.0f));
  // Path contribution f and the density p of the path under each channel's sampling,
  // both up to a common factor (renormalised every step). After the entry flight each
  // step draws its direction and distance either classically (isotropic, σt) or guided
  // (Dwivedi: direction about the entry normal, distance with σt·(1 − μ/ν)), with
  // probability kGuidedFraction; the density is that mixture.
  const Lanes sigma_t = lanes_of(medium.sigma_t), omega = lanes_of(medium.omega), nu = lanes_of(medium.dwivedi_nu);
  const std::array<double, 3>& norm3 = medium.dwivedi_norm;
  const Lanes norm{float(norm3[0]), float(norm3[1]), float(norm3[2]), float(norm3[0])};
  const Lanes inv_nu = splat(1.0f) / nu;
  const double hero_nu = medium.dwivedi_nu[hero];
  const double hero_log = norm3[hero] / (2.0 * M_PI);  // ln((ν+1)/(ν−1)) of the hero channel
  Lanes f = splat(1.0f), pdf = splat(1.0f);
  constexpr float kIsotropic = 1.0f / (4.0f * kPi);
  bool first = true, guided = false;
  int misses = 0;  // flights in a row that met nothing
  const unsigned caps = scene.walk_caps_of(geometry);
  WalkHit hit;  // written by a step's query only where it meets the boundary
  for (int step = 0; step < kMaxWalkSteps; ++step) {
    const float mu = dot(dir, ng);
    // A step's random numbers from two hashes of (seed, step), each giving two 24-bit
    // numbers: this one the flight's distance and the next direction's kind, the second
    // (below) the next direction.
    const std::uint64_t flight_hash = hash_values(seed, step);
    const float u = u32_to_unit_float(static_cast<std::uint32_t>(flight_hash >> 32));
    const float sigma_hero = guided ? sigma_t[hero] * (1.0f - mu * inv_nu[hero]) : sigma_t[hero];
    const float t = flight_depth(u) / sigma_hero;
    // Rays end at the sampled distance (short rays are cheap). The mesh and the caps
    // over its openings (walk_caps.h) bound the volume. A cap is a cut through a body
    // that continues: the flight goes on mirrored in the cap's plane for the rest of its
    // length (the walk in the mirror image of the medium, folded back), so nothing is
    // lost there. Meeting the mesh from outside, the walk had leaked: lost.
    ++*rays;
    bool met = scene.intersect_walk(Ray{pos, dir, t, time}, geometry, caps, tnear, &hit);
    tnear = 0;
    Vec3f end = pos, end_dir = dir;  // where the folded flight is and which way it runs
    float folded = 0;                // its length before the last cap
    for (int mirrors = 0; met && hit.geometry != geometry; ++mirrors) {
      if (mirrors == kMaxCapMirrors) return false;
      folded += hit.t;
      end = hit.p;
      end_dir = end_dir - hit.ng * (2.0f * dot(end_dir, hit.ng));
      ++*rays;
      met = scene.intersect_walk(Ray{end, end_dir, t - folded, time}, geometry, caps,
                                 walk_start_offset(end), &hit);
    }
    if (met && dot(end_dir, hit.ng) <= 0) {
      leaked_walks.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    // A hit is within the (folded) flight by the query's tmax: compared again as
    // folded + t it could miss by an ulp and scatter the walk on the boundary.
    const bool leaves = met;
    const float rest = std::max(0.0f, t - folded);  // the flight's length after the last cap
    // Inside a capped mesh a run of misses is normal; outside it (leaked through a gap the
    // caps leave) every flight misses. Every kLeakProbeSteps misses in a row, the flight
    // runs on to infinity: it must meet the mesh or a cap from inside.
    misses = met ? 0 : misses + 1;
    if (misses == kLeakProbeSteps) {
      misses = 0;
      WalkHit probe;
      ++*rays;
      // From the flight's end; after a mirror never nearer than the mirrored segment
      // started (the cap it left must not answer).
      const float probe_near =
          folded > 0 ? std::max(rest, walk_start_offset(end))
                     : rest;
      if (!scene.intersect_walk(Ray{end, end_dir, INFINITY, time}, geometry, caps, probe_near, &probe) ||
          dot(end_dir, probe.ng) <= 0) {
        leaked_walks.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
    }
    const Lanes d = splat(leaves ? folded + hit.t : t);
    // This step's factors per channel: the flight (scattering at d, or passing d to the
    // boundary) times, after the entry, the direction's density.
    const Lanes transmittance = exp_lanes(-sigma_t * d);
    const Lanes flight = leaves ? transmittance : sigma_t * transmittance;
    const Lanes scattered = leaves ? flight : omega * flight;
    if (first) {
      f *= scattered;
      pdf *= flight;
    } else {
      const Lanes sg = sigma_t * (splat(1.0f) - splat(mu) * inv_nu), tg = exp_lanes(-sg * d);
      const Lanes flight_guided = leaves ? tg : sg * tg;
      f *= kIsotropic * scattered;
      pdf *= float((1 - kGuidedFraction) * kIsotropic) * flight +
             float(kGuidedFraction) * flight_guided / (norm * (nu - splat(mu)));
    }
    first = false;
    if (leaves) {
      const float mean = (pdf[0] + pdf[1] + pdf[2]) / 3;
      exit->weight = Rgbf{f[0] / mean, f[1] / mean, f[2] / mean};
      scene.resolve_walk_hit(Ray{end, end_dir, t - folded, time}, hit, &exit->hit);
      if (dot(exit->hit.ns, exit->hit.ng) <= 0) exit->hit.ns = exit->hit.ng;
      exit->steps = step;
      return is_finite(exit->weight);
    }
    // Renormalised by the hero's density (one division; the hero's pdf becomes 1).
    const float scale = pdf[hero];
    if (!(scale > 0)) return false;
    const Lanes inv_scale = splat(1.0f / scale);
    f *= inv_scale;
    pdf *= inv_scale;
    const float mean = (pdf[0] + pdf[1] + pdf[2]) / 3;
    const float largest = std::max({f[0], f[1], f[2]}) / mean;
    // Russian roulette once every channel's weight is small (unbiased).
    if (largest < 0.05f) {
      const float survive = largest / 0.05f;
      if (unit_float(seed ^ 0x5bd1e995ull, step) >= survive) return false;
      f /= splat(survive);
    }
    pos = end + end_dir * rest;
    const std::uint64_t direction_hash = hash_values(seed ^ 0x9e3779b97f4a7c15ull, step);
    const Point2f ud{u32_to_unit_float(static_cast<std::uint32_t>(direction_hash >> 32)),
                     u32_to_unit_float(static_cast<std::uint32_t>(direction_hash))};
    guided = u32_to_unit_float(static_cast<std::uint32_t>(flight_hash)) < kGuidedFraction;
    float sin_phi, cos_phi;  // the azimuth is uniform either way
    sincos_turn(ud.y, &sin_phi, &cos_phi);
    if (guided) {
      // μ from Dwivedi's density by inversion.
      // ((ν−1)/(ν+1))^u as exp(−u·ln((ν+1)/(ν−1))), the logarithm the walk has in norm.
      const float decay = exp_lanes(splat(static_cast<float>(-ud.x * hero_log)))[0];
      const double m = std::clamp(hero_nu - (hero_nu + 1) * decay, -1.0, 1.0);
      const float sin_m = static_cast<float>(std::sqrt(std::max(0.0, 1 - m * m)));
      dir = normalize(guide.to_world(Vec3f{sin_m * cos_phi, sin_m * sin_phi, float(m)}));
    } else {
      // Uniform on the sphere: z uniform in [−1, 1].
      const float z = 1.0f - 2.0f * ud.x, r = std::sqrt(std::max(0.0f, 1.0f - z * z));
      dir = Vec3f{r * cos_phi, r * sin_phi, z};
    }
  }
  return false;
}

}  // namespace facefarm
