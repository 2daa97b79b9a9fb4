// The auricle as two height fields over one polar grid round the concha's centre:
// the lateral (front) surface carries the cartilage relief, the medial (cranial) surface
// is smooth, the two meet in a rounded rim. Heights are along the ear frame's lateral
// axis, so both surfaces stay graphs over the ear plane and the shell cannot fold.
// Sizes follow Farkas (1994, adult male: length 62 mm, width 35 mm) and the ICT-FaceKit
// scan (concha ~15 mm deep below the antihelix, helix ~20 mm off the mastoid);
// docs/face.md, "The built-in head's ears", has the numbers and how they were taken.
#include "anim/head/ear.h"

#include "anim/core/constants.h"
#include "anim/core/geometry.h"

#include <algorithm>
#include <cmath>
#include <vector>


namespace facefarm::anim {

namespace {
constexpr double kDeg = kPi / 180;

// max(a, b) with the corner rounded over ~k (same units): a hard max at the cage's
// vertices where the ear dips under the skin showed as steps along the front edge.
double smooth_max(double a, double b, double k) {
  return 0.5 * (a + b + std::sqrt((a - b) * (a - b) + k * k));
}
double gauss(double x, double centre, double sigma) {
  const double d = (x - centre) / sigma;
  return std::exp(-0.5 * d * d);
}
// 1 for polar angles (degrees, 0 = back, 90 = up, 180 = front) inside [a, b], falling
// smoothly to 0 over `fade` degrees outside; wraps round the circle.
double band(double t_deg, double a, double b, double fade) {
  auto wrap = [](double d) { return std::fmod(std::fmod(d, 360.0) + 540.0, 360.0) - 180.0; };
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  const double off = std::abs(wrap(t_deg - mid)) - half;
  return 1.0 - smoothstep(0.0, fade, off);
}

// Outline: distance (mm) from the concha's centre to the rim at polar angle t: 36 up to
// the helix's top, 26 down to the lobule's bottom (length 62), 22 back + 12 forward to
// the tragus' root (width 34). Periodic Catmull-Rom through eight directions.
double outline_mm(double t) {
  static const double r[8] = {22, 28, 36, 21, 12, 15, 26, 21};
  const double s = std::fmod(std::fmod(t / (45 * kDeg), 8.0) + 8.0, 8.0);
  const int i = static_cast<int>(s);
  const double f = s - i;
  const double p0 = r[(i + 7) % 8], p1 = r[i], p2 = r[(i + 1) % 8], p3 = r[(i + 2) % 8];
  return 0.5 * (2 * p1 + (-p0 + p2) * f + (2 * p0 - 5 * p1 + 4 * p2 - p3) * f * f +
                (-p0 + 3 * p1 - 3 * p2 + p3) * f * f * f);
}

// The relief at distance rho (mm) from the concha's centre along polar angle t.
struct Relief {
  double base;       // the smooth shell both surfaces follow (concha bowl, crus, attachment), mm
  double cartilage;  // ridges on the lateral surface only (antihelix, crura, helix, tragus...), mm
  double medial;     // how far the medial surface follows them (mm, added to base)
  double thickness;  // skin-and-cartilage thickness under the base (mm)
};

constexpr double kConchaDepth = 13.0;  // floor below the ear plane, mm

Relief relief(double rho, double t) {
  const double td = t / kDeg, R = outline_mm(t);
  // Concha: a bowl to ~half the outline (cymba above the crus, cavum below it).
  const double rc = std::clamp(0.45 * R, 5.5, 11.5);
  const double bowl = 1 - smoothstep(0.25 * rc, rc, rho);
  double base = -kConchaDepth * bowl;
  // Crus of the helix: a ridge from the front rim into the concha, dividing it. It fills
  // the bowl and stands at most 1.5 mm over the ear plane outside it: a 9 mm rise kept
  // out to the rim stood as a horn off the front edge (seen from the front).
  base += band(td, 150, 170, 20) * std::min(9.0 * smoothstep(-0.2 * rc, 1.1 * rc, rho), kConchaDepth * bowl + 1.5);
  // Intertragic notch: the concha's lower front wall stays low.
  base -= band(td, 225, 250, 18) * 3.0 * gauss(rho, rc + 1.0, 2.0);
  // Front edge: the tragus' root and the helix's root sink into the head (attachment).
  base -= band(td, 140, 232, 26) * 17.0 * smoothstep(0.55 * R, R, rho);
  // Lobule: fleshy, slightly convex, no cartilage.
  const double lobule = band(td, 235, 315, 22) * smoothstep(rc + 2.0, rc + 7.0, rho);
  base += 1.2 * lobule * smoothstep(0.5 * R, 0.85 * R, rho);

  // Cartilage relief (lateral face).
  const double anti = band(td, -70, 78, 25) * 3.0 * gauss(rho, rc + 3.0, 1.3);
  const double crura = band(td, 78, 135, 15) * (2.2 * gauss(rho, rc + 2.5, 1.3) + 1.8 * gauss(rho, rc + 10.0, 1.4));
  const double helix = band(td, -45, 160, 30) * 2.8 * gauss(rho, R - 2.4, 1.2);
  const double tragus = band(td, 172, 215, 20) * 3.0 * gauss(rho, rc + 1.5, 2.8);
  const double antitragus = band(td, 262, 300, 12) * 3.5 * gauss(rho, rc + 2.0, 1.8);
  const double cartilage = (anti + crura + helix + tragus + antitragus) * (1 - lobule);
  // The back of the ear follows the folds partly (eminences), the rim thickens.
  const double medial = 0.4 * (anti + crura) + 0.7 * tragus + 0.6 * antitragus - 0.4 * helix;
  // Behind the concha the ear is tissue on the head, not a thin shell: a thin wall there
  // only transmits light, dark and speckled in the bowl.
  const double thickness = 2.0 + 3.5 * lobule + 6.0 * (1 - smoothstep(rc - 1.0, rc + 2.5, rho));
  return {base, cartilage, medial, thickness};
}

// Heights (mm) of the lateral and medial surfaces: vertical offsets, the medial one
// widened on slopes so the shell keeps ~thickness measured along its normal.
void heights(double rho, double t, double* lateral, double* medial) {
  const Relief q = relief(rho, t);
  const double d = 0.05;
  const double slope = (relief(rho + d, t).base - relief(std::max(0.0, rho - d), t).base) / (rho + d - std::max(0.0, rho - d));
  *lateral = q.base + q.cartilage;
  *medial = q.base + q.medial - q.thickness * std::sqrt(1 + slope * slope);
}

// Height (mm along `lateral` from `foot`) where that line leaves the head's skin, or
// -1e9 when the line misses the head within 40 mm below the ear plane.
double skin_height_mm(const HeadShape& s, const Vec3& foot, const Vec3& lateral) {
  double lo = -40, hi = 25;
  if (head_field(s, foot + lateral * (lo * 1e-3)) >= 0) return -1e9;
  for (int i = 0; i < 50; ++i) {
    const double mid = 0.5 * (lo + hi);
    (head_field(s, foot + lateral * (mid * 1e-3)) < 0 ? lo : hi) = mid;
  }
  return lo;
}

void add_face(CageMesh& m, std::initializer_list<int> vs) {
  m.face_sizes.push_back(static_cast<int>(vs.size()));
  m.face_indices.insert(m.face_indices.end(), vs);
  m.face_parts.push_back(SurfacePart::Skin);
}
}  // namespace

EarFrame left_ear_frame(const HeadShape& s) {
  // Flare 8° (the back of the ear out from the head; 12° stood the helix 25.4 mm off the
  // look7-skull cranium, over the norm), lean 20° (the long axis back
  // from vertical: ~18° in a side view).
  const double flare = 8 * kDeg, lean = 20 * kDeg;
  const Vec3 back0{std::sin(flare), std::cos(flare), 0}, up0{0, 0, 1};
  EarFrame f;
  f.lateral = {std::cos(flare), -std::sin(flare), 0};
  f.up = up0 * std::cos(lean) + back0 * std::sin(lean);
  f.back = back0 * std::cos(lean) - up0 * std::sin(lean);
  // The concha's centre over the ear canal, behind the jaw's condyle; the concha floor
  // 1.5 mm under the side of the head (found along +x by bisecting the head's field), so
  // the head's own skin is the floor there: two surfaces in one place rendered speckled.
  const double y = 0.079, z = -0.016;
  double lo = 0.03, hi = 0.12;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (head_field(s, {mid, y, z}) < 0 ? lo : hi) = mid;
  }
  f.origin = Vec3{lo - 0.0015, y, z} + f.lateral * (kConchaDepth * 1e-3);
  return f;
}

CageMesh build_ears(const HeadShape& s) {
  CageMesh ears;
  ears.name = "ears";
  ears.motion = CageMesh::Motion::Rigid;
  const EarFrame f = left_ear_frame(s);
  // Rings from the medial pole out to the rim and back in over the lateral face to the
  // lateral pole (the concha floor), as fractions of the outline; side -1 medial, +1 lateral.
  struct Ring { double r; int side; };
  std::vector<Ring> rings;
  for (double r : {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.88, 0.94, 0.975}) rings.push_back({r, -1});
  rings.push_back({1.0, 0});
  for (double r : {0.975, 0.945, 0.91, 0.875, 0.84, 0.8, 0.76, 0.715, 0.67, 0.62, 0.57, 0.52, 0.46, 0.4, 0.33,
                   0.26, 0.19, 0.12, 0.06, 0.0})
    rings.push_back({r, +1});
  const int segments = 96;
  auto point = [&](double r, int side, double t) {
    const double rho = r * outline_mm(t);
    double hl, hm;
    heights(rho, t, &hl, &hm);
    const double u = rho * std::cos(t), w = rho * std::sin(t);
    const Vec3 foot = f.origin + (f.back * u + f.up * w) * 1e-3;
    // Where the ear runs into the head (front edge, concha) it stops just under the
    // skin: the skin's random walk sees only its own mesh, so ear buried deeper would
    // swallow the light that enters the concha's walls (dark, speckled bowl).
    const double skin = skin_height_mm(s, foot, f.lateral);
    hl = smooth_max(hl, skin - 1.5, 1.5);
    hm = std::min(smooth_max(hm, skin - 1.0, 1.5), hl - 0.8);
    const double h = side > 0 ? hl : side < 0 ? hm : 0.5 * (hl + hm);
    return foot + f.lateral * (h * 1e-3);
  };
  std::vector<int> start;
  for (const Ring& ring : rings) {
    start.push_back(static_cast<int>(ears.positions.size()));
    if (ring.r <= 0) {
      ears.positions.push_back(point(0, ring.side, 0));
      continue;
    }
    for (int k = 0; k < segments; ++k) ears.positions.push_back(point(ring.r, ring.side, 2 * kPi * k / segments));
  }
  const int nr = static_cast<int>(rings.size());
  auto vid = [&](int r, int k) { return rings[r].r <= 0 ? start[r] : start[r] + ((k % segments) + segments) % segments; };
  for (int r = 0; r + 1 < nr; ++r)
    for (int k = 0; k < segments; ++k) {
      if (rings[r].r <= 0) add_face(ears, {vid(r, k), vid(r + 1, k + 1), vid(r + 1, k)});
      else if (rings[r + 1].r <= 0) add_face(ears, {vid(r, k), vid(r, k + 1), vid(r + 1, k)});
      else add_face(ears, {vid(r, k), vid(r, k + 1), vid(r + 1, k + 1), vid(r + 1, k)});
    }
  // Wind outward: the closed shell's signed volume must be positive.
  double volume = 0;
  for (std::size_t fi = 0, o = 0; fi < ears.face_sizes.size(); o += ears.face_sizes[fi], ++fi)
    for (int i = 1; i + 1 < ears.face_sizes[fi]; ++i)
      volume += dot(ears.positions[ears.face_indices[o]],
                    cross(ears.positions[ears.face_indices[o + i]], ears.positions[ears.face_indices[o + i + 1]]));
  if (volume < 0)
    for (std::size_t fi = 0, o = 0; fi < ears.face_sizes.size(); o += ears.face_sizes[fi], ++fi)
      std::reverse(ears.face_indices.begin() + o, ears.face_indices.begin() + o + ears.face_sizes[fi]);
  // The right ear: the mirror image, faces reversed to stay outward.
  const int n = static_cast<int>(ears.positions.size());
  const std::size_t faces = ears.face_sizes.size();
  for (int v = 0; v < n; ++v) {
    const Vec3 p = ears.positions[v];
    ears.positions.push_back({-p.x, p.y, p.z});
  }
  for (std::size_t fi = 0, o = 0; fi < faces; o += ears.face_sizes[fi], ++fi) {
    ears.face_sizes.push_back(ears.face_sizes[fi]);
    for (int i = ears.face_sizes[fi] - 1; i >= 0; --i) ears.face_indices.push_back(ears.face_indices[o + i] + n);
    ears.face_parts.push_back(SurfacePart::Skin);
  }
  return ears;
}

}  // namespace facefarm::anim
