#pragma once
// Skin: a rough dielectric specular layer of two GGX reflection lobes over a scattering
// volume, the inside of the closed skin mesh, simulated by a random walk.
//
// Subsurface model. The volume is homogeneous with isotropic scattering; its boundary
// is index-matched (the specular layer's Fresnel is applied once, at entry). Light
// enters at the shaded point in a cosine-weighted direction about the inward normal, so
// the total diffuse reflectance of a semi-infinite slab is the spherical albedo of an
// isotropic half-space, A(ω) = 1 − 2·√(1−ω)·∫₀¹ H(μ) μ dμ (Chandrasekhar's H-function).
// That relation is inverted exactly (a table of A over √(1−ω), solved once) so a base
// colour C renders as diffuse colour C: ω = single_scattering_albedo(C).
// The extinction per channel is 1 / mean free path (σt = 1/ℓ). Each walk samples its
// free-flight distances with one channel chosen uniformly (hero channel) and weights
// every channel by the balance heuristic over the whole path's densities (unguided, a
// channel's weight is bounded by 3·ω^n). After the entry flight, kGuidedFraction (70 %) of the
// steps are Dwivedi-guided back toward the entry surface (Křivánek & d'Eon 2014): the densities
// are the guided/classical mixture, so the estimate stays unbiased (its mean never
// exceeds the energy that entered) while walks get shorter; a single walk's weight can
// then exceed that bound.
// Open meshes: the openings (an imported head's neck cut) are capped for walk rays only
// (walk_caps.h). A cap is a cut through a body that continues, not a hole: a flight that
// reaches it goes on mirrored in the cap's plane (the medium's mirror image stands in for
// the body past the cut), so no light is lost there. A walk ray that meets the mesh from
// outside had leaked: it ends with zero weight.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "renderer/core/math.h"
#include "renderer/core/sampling.h"
#include "renderer/trace/embree_scene.h"
#include "renderer/trace/skin_slab.h"
#include "renderer/trace/skin_specular.h"

namespace facefarm {

// --- Albedo inversion --------------------------------------------------------------
// Gauss-Legendre nodes x and weights w on [0, 1] (n points; exact for degree 2n − 1).
struct Quadrature {
  std::vector<double> x, w;
};
Quadrature gauss_legendre_01(int n);
// Total diffuse reflectance of an index-matched isotropic half-space of single-scattering
// albedo ω ∈ [0, 1], for cosine-weighted (diffuse) incidence.
double halfspace_diffuse_reflectance(double omega);
// ∫₀¹ H(μ) dμ of the same H-function (closed form (2/ω)(1 − √(1−ω)); for the test).
double h_function_moment0(double omega);
// The ω whose half-space reflectance is `reflectance` (clamped to [0, 1]).
float single_scattering_albedo(float reflectance);
// The table single_scattering_albedo inverts: halfspace_diffuse_reflectance(1 − s²) at
// s = i / 256, i = 0..256 (a constant; for the test that recomputes it).
std::span<const double> albedo_inversion_table();

// --- Random walk --------------------------------------------------------------------
struct SubsurfaceMedium {
  Rgbf sigma_t;  // extinction per metre, per channel
  Rgbf omega;    // single-scattering albedo per channel
  Rgbf dwivedi_nu;  // diffusion eigenvalue ν > 1 per channel (Dwivedi-guided sampling)
  // 2π ln((ν + 1)/(ν − 1)) per channel: the normalisation of Dwivedi's direction density
  // (per steradian, 1 / (norm · (ν − μ))), once per medium rather than once per walk.
  std::array<double, 3> dwivedi_norm{};
};
// The medium that renders base colour `base` (reflectances in [0, 1]) with mean free
// paths `mean_free_path_m` (metres, per channel, > 0) on skin `thickness_m` thick
// (metres; INFINITY: a half-space). Thin skin gets the slab inversion (skin_slab.h):
// a higher albedo and, where that is not enough, a shorter mean free path.
SubsurfaceMedium skin_medium(const Rgbf& base, const Rgbf& mean_free_path_m, float thickness_m = INFINITY);

// The skin's thickness at surface point `p` (metres): how far a ray into the mesh of
// `geometry` along the inward geometric normal −ng runs before it leaves the mesh;
// INFINITY when it reaches an opening's cap (the body continues past it). One ray,
// counted in *rays.
float skin_thickness(const EmbreeScene& scene, unsigned geometry, const Vec3f& p, const Vec3f& ng,
                     std::uint64_t* rays, float time = 0);

struct WalkExit {
  SurfaceHit hit;  // where the walk leaves the mesh; ng and ns outward
  Rgbf weight;     // per-channel throughput of the walk (expected value ≤ reflectance)
  int steps = 0;   // scattering events
};

// Probability that a scattering event draws its direction and distance guided back
// toward the entry surface (Dwivedi sampling) instead of classically. 0.7 rather than
// Cycles' 0.5: walks leave sooner (row 6's skin frame: 14 % fewer walk instructions,
// 7.7 % of the render phase) at the same or lower noise (seed pairs at 128², 64 spp:
// 12.43 % against 12.76 %); 0.8 saved 3 % more but its seed pairs spread wider.
constexpr double kGuidedFraction = 0.7;
// Longest walk (scattering events) before it is abandoned with zero weight.
constexpr int kMaxWalkSteps = 65536;
// After this many flights in a row that met nothing, a walk checks it is still inside
// (its last flight's ray run on to infinity must meet the mesh or a cap from inside);
// one that leaked through a gap the caps do not close ends there, counted.
constexpr int kLeakProbeSteps = 16;
// Walks ended as leaked since the process started (all threads): by the check above, or
// by meeting the mesh from outside.
std::uint64_t leaked_walk_count();

// e^x as the walk evaluates its flights (a polynomial in single precision, all channels
// at once; x ≤ 0, clamped at −87); exposed for the accuracy test.
float exp_lanes_for_test(float x);
// −ln(1 − u), the walk's flight depth from u ∈ [0, 1) (a polynomial logarithm), and
// (sin 2πv, cos 2πv, 0), its azimuths (polynomials); exposed for the accuracy tests.
float flight_depth_for_test(float u);
Vec3f sincos_turn_for_test(float v);

// A walk from surface point `p` (outward geometric normal `ng`) into the mesh of Embree
// geometry `geometry`, only that geometry bounding the volume. u_entry: the 2D sample of
// the cosine-weighted entry direction; u_channel ∈ [0, 1): the hero channel; seed: the
// stream of the remaining random numbers. False when the walk ends inside (absorbed,
// abandoned) or leaks out of the mesh. *rays counts the rays traced; time: the
// shutter time of the path (motion blur), the mesh as it is then.
bool random_walk(const EmbreeScene& scene, unsigned geometry, const Vec3f& p, const Vec3f& ng,
                 const SubsurfaceMedium& medium, Point2f u_entry, float u_channel, std::uint64_t seed,
                 WalkExit* exit, std::uint64_t* rays, float time = 0);

}  // namespace facefarm
