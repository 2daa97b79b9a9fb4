// The analytic skin field of the built-in head: a smooth union of ellipsoids, capsules
// and cones for the skull, face, nose, lips, chin, jaw and neck, carved at the
// orbits. Only the subject's left half is modelled; x is mirrored, so the head is
// exactly symmetric.
#include <algorithm>
#include <cmath>

#include "anim/head/head_shape.h"

namespace facefarm::anim {

namespace {

double sd_ellipsoid(const Vec3& p, const Vec3& c, const Vec3& r) {
  const Vec3 q = p - c;
  const double k0 = length(Vec3{q.x / r.x, q.y / r.y, q.z / r.z});
  const double k1 = length(Vec3{q.x / (r.x * r.x), q.y / (r.y * r.y), q.z / (r.z * r.z)});
  if (k1 <= 0) return -std::min(r.x, std::min(r.y, r.z));
  return k0 * (k0 - 1.0) / k1;
}

// Superellipsoid-like blob (exponent n > 2 flattens the sides); distance scaled by the
// smallest radius, good enough for marching with a safety factor.
double sd_blob(const Vec3& p, const Vec3& c, const Vec3& r, double n) {
  const Vec3 q = p - c;
  const double k = std::pow(std::pow(std::abs(q.x / r.x), n) + std::pow(std::abs(q.y / r.y), n) +
                                std::pow(std::abs(q.z / r.z), n), 1.0 / n);
  return (k - 1.0) * std::min(r.x, std::min(r.y, r.z));
}

double sd_capsule(const Vec3& p, const Vec3& a, const Vec3& b, double r) {
  const Vec3 pa = p - a, ba = b - a;
  const double h = std::clamp(dot(pa, ba) / dot(ba, ba), 0.0, 1.0);
  return length(pa - ba * h) - r;
}

// Cone between two spheres (radii r1 at a, r2 at b), rounded ends.
double sd_round_cone(const Vec3& p, const Vec3& a, const Vec3& b, double r1, double r2) {
  const Vec3 ba = b - a;
  const double l2 = dot(ba, ba);
  const double rr = r1 - r2;
  const double a2 = l2 - rr * rr;
  const double il2 = 1.0 / l2;
  const Vec3 pa = p - a;
  const double y = dot(pa, ba);
  const double z = y - l2;
  const Vec3 xv = pa * l2 - ba * y;
  const double x2 = dot(xv, xv);
  const double y2 = y * y * l2;
  const double z2 = z * z * l2;
  const double k = (rr > 0 ? 1.0 : -1.0) * rr * rr * x2;
  if ((z > 0 ? 1.0 : -1.0) * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - r2;
  if ((y > 0 ? 1.0 : -1.0) * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - r1;
  return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - r1;
}

double smin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}
double smax(double a, double b, double k) { return -smin(-a, -b, k); }

}  // namespace

HeadShape make_head_shape(const IdentitySpec& id) {
  HeadShape s;
  s.eye_x *= id.eye_spacing;
  // Canthi follow the eyes; the fissure length stays 29 mm.
  s.en_x = s.eye_x - 0.0155;
  s.ex_x = s.eye_x + 0.0135;
  s.face_width = id.face_width;
  // The cranium scales by half of a narrower face, but holds a wider one: at 0.5 + 0.5 fw
  // a broad face (1.1, jaw 1.25) stood 5 mm past the cranium on each side, a box under
  // an egg. The neck follows the face and jaw widths so the jaw's angle does not stand
  // out from it (the collar follows the neck).
  s.head_half_width *= std::max(0.5 + 0.5 * id.face_width, id.face_width);
  s.neck_half_width *= 0.6 + 0.4 * id.face_width * id.jaw_width;
  s.face_height = id.face_height;
  s.jaw_width = id.jaw_width;
  s.brow_ridge = id.brow_ridge;
  s.nose_length = id.nose_length;
  s.nose_width = id.nose_width;
  s.alar_half_width *= id.nose_width;
  s.lip_fullness = id.lip_fullness;
  s.mouth_half_width *= id.face_width;
  // Lower face heights scale about the nasion.
  auto below_nasion = [&](double z) { return s.nasion_z + (z - s.nasion_z) * id.face_height; };
  s.stomion_z = below_nasion(s.stomion_z);
  s.gnathion_z = below_nasion(s.gnathion_z);
  s.stomion_y -= 0.002 * (id.lip_fullness - 1.0);
  return s;
}

Vec3 mouth_seam_point(const HeadShape& s, double u) {
  const double x = u * s.mouth_half_width;
  return {x, s.stomion_y + s.arch_depth * u * u, s.stomion_z + 0.0008 * u * u};
}

Vec3 nose_tip_centre(const HeadShape& s) {
  const double nl = s.nose_length, fh = s.face_height;
  const double z = s.nasion_z + (-0.0300 - s.nasion_z) * fh - 0.010 * (nl - 1.0) * fh;
  return {0, -0.0420 - 0.004 * (nl - 1.0), z};
}

double head_field(const HeadShape& s, const Vec3& p_in) {
  const Vec3 p{std::abs(p_in.x), p_in.y, p_in.z};
  const double fw = s.face_width, fh = s.face_height;
  // Heights below the nasion scale with face_height.
  auto zl = [&](double z) { return s.nasion_z + (z - s.nasion_z) * fh; };

  // Cranium and neck.
  // The vault: a rounder blob than a box, widest over the parietal eminences (above and
  // behind the ears), with the occiput bulging behind; not a capsule.
  // The vault is 195 mm long from the glabella (Farkas g-op 190-197): its front stays
  // where the forehead was, its back (parietal, occiput) sits ~20 mm further forward
  // than before so the face is not a mask on an egg.
  double head = sd_blob(p, {0, 0.065, 0.033}, {s.head_half_width * 0.93, 0.091, 0.080}, 2.05);
  const double parietal = sd_ellipsoid(p, {0, 0.080, 0.046}, {s.head_half_width * 0.91, 0.080, 0.062});
  head = smin(head, parietal, 0.03);
  const double occiput = sd_ellipsoid(p, {0, 0.110, 0.004}, {0.050, 0.050, 0.054});
  head = smin(head, occiput, 0.03);
  // The neck leans forward: its section is an ellipse about the leaning axis, in a frame
  // sheared along y so horizontal sections keep their size; it narrows towards the jaw
  // (15 mm of width per 100 mm of height) so it does not fill out the jaw's angle.
  {
    const double half_width = s.neck_half_width + (-0.145 - p.z) * 0.15;
    const Vec3 q{p.x * (s.neck_half_depth / half_width), p.y - neck_axis_y_at(s, p.z), p.z};
    const double neck = sd_capsule(q, {0, 0, -0.095}, {0, 0, -0.32}, s.neck_half_depth) *
                        std::cos(std::atan(s.neck_lean));
    head = smin(head, neck, 0.035);
  }

  // Face skeleton under soft tissue: midface, cheekbones and arches, cheek pads,
  // mandible and chin, blended generously among themselves, then more tightly into
  // the skull and neck so the jaw line and the chin-neck angle stay defined.
  double face = sd_ellipsoid(p, {0, 0.042, zl(-0.032)}, {0.058 * fw, 0.062, 0.066 * fh});
  const double malar = sd_ellipsoid(p, {0.044 * fw, 0.012, -0.020}, {0.019 * fw, 0.017, 0.014});
  face = smin(face, malar, 0.022);
  const double arch = sd_capsule(p, {0.050 * fw, 0.020, -0.013}, {0.060 * fw, 0.052, -0.011}, 0.0075);
  face = smin(face, arch, 0.02);
  const double cheek_pad = sd_ellipsoid(p, {0.031 * fw, 0.004, zl(-0.033)}, {0.020 * fw, 0.015, 0.019 * fh});
  face = smin(face, cheek_pad, 0.016);
  // Masseter and parotid over the ramus, between the cheekbone and the ear.
  const double masseter = sd_ellipsoid(p, {0.050 * fw, 0.039, zl(-0.036)}, {0.015 * fw, 0.018, 0.028 * fh});
  face = smin(face, masseter, 0.016);
  const double premaxilla = sd_ellipsoid(p, {0, -0.0115, zl(-0.060)}, {0.030 * fw, 0.018, 0.022 * fh});
  face = smin(face, premaxilla, 0.015);
  const double buccal = sd_ellipsoid(p, {0.040 * fw, 0.030, zl(-0.050)}, {0.020 * fw, 0.032, 0.027 * fh});
  face = smin(face, buccal, 0.03);
  // Anterior mandible under the lower lip and chin: rounds the lower face out laterally.
  // Blended as widely as the buccal pad: at 15 mm it met the cheek in a groove running
  // down from the mouth corner over a lit bulge (tests/head/lower_face_test.cpp).
  const double mentum = sd_ellipsoid(p, {0, 0.006, zl(-0.093)}, {0.035 * fw, 0.024, 0.022 * fh});
  face = smin(face, mentum, 0.030);
  const double jw = s.jaw_width;
  const Vec3 gonion{0.036 * jw * fw, 0.052, zl(-0.084)};
  const Vec3 chin_side{0.0, -0.006, s.gnathion_z + 0.011};
  const double mandible = sd_capsule(p, gonion, chin_side, 0.0095);
  face = smin(face, mandible, 0.03);
  // The condyle sits under the cranium: a wide jaw widens the ramus' top by half as much.
  const double ramus = sd_capsule(p, gonion, {0.050 * (0.5 + 0.5 * jw) * fw, 0.062, zl(-0.035)}, 0.0095);
  face = smin(face, ramus, 0.03);
  // The mandible's lower border: everything above the plane through the menton and the
  // gonion, edge rounded; the chin pad then rounds the front.
  {
    const Vec3 menton{0, -0.020, s.gnathion_z + 0.002};
    const Vec3 gon{0, gonion.y + 0.004, gonion.z - 0.006};
    const Vec3 along = gon - menton;
    const Vec3 n = normalize(Vec3{0, -along.z, along.y});  // up and forward
    face = smax(face, -dot(n, p - menton), 0.008);
  }
  const double chin = sd_ellipsoid(p, {0, -0.0135, s.gnathion_z + 0.0125}, {0.019 * fw, 0.0135, 0.0125 * fh});
  face = smin(face, chin, 0.025);
  double d = smin(head, face, 0.026);

  // Orbits: carve the socket, then lay the lids over the globe.
  const Vec3 eye{s.eye_x, 0, 0};
  const double socket = sd_ellipsoid(p, eye + Vec3{0.0, -0.014, 0.001}, {0.0185, 0.0105, 0.0145});
  d = smax(d, -socket, 0.011);
  const double lids = length(p - eye) - (s.eye_radius + 0.0019);
  d = smin(d, lids, 0.004);
  // The infraorbital fat fills the hollow under the lower lid, so the lid meets the
  // cheek in a gentle slope: the socket's carve left a lit shelf under each eye over a
  // step 4.3 mm deep in 5 mm (read with the shadowed socket above as a mask; the ICT
  // scan's steepest 5 mm there is 1.5 mm, this head's now 2.9 mm; face_sides_test.cpp).
  const double infraorbital = sd_ellipsoid(p, eye + Vec3{0.001, -0.005, -0.0165}, {0.0150, 0.0090, 0.0065});
  d = smin(d, infraorbital, 0.006);
  // The upper lid's fullness (the preaponeurotic fat behind the septum) over the crease:
  // it holds the brow's head off the lid when anger pulls it down (without it the anger
  // apex crossed its own skin 0.18 mm deep, ApexIntersections), at the price of a steeper
  // rise above the crease (3.2 -> 3.7 mm per 4 mm through the pupil, upper_face_test.cpp).
  const double preaponeurotic = sd_ellipsoid(p, eye + Vec3{0.0005, -0.0070, 0.0105}, {0.0150, 0.0080, 0.0070});
  d = smin(d, preaponeurotic, 0.006);
  // Brow ridge over the orbits, meeting at the glabella.
  const double br = s.brow_ridge;
  const double brow_r = 0.0058 * (0.6 + 0.4 * br);
  const double brow_y = 0.0015 + 0.003 * (1.0 - br);
  double brow = sd_capsule(p, {0.0, -0.0205 + brow_y, 0.020}, {0.022, -0.0185 + brow_y, 0.0215}, brow_r);
  brow = std::min(brow, sd_capsule(p, {0.022, -0.0185 + brow_y, 0.0215}, {0.044, -0.010 + brow_y, 0.0195}, brow_r));
  brow = std::min(brow, sd_capsule(p, {0.044, -0.010 + brow_y, 0.0195}, {0.055, 0.006, 0.011}, brow_r * 0.8));
  d = smin(d, brow, 0.010);

  // Nose: dorsum cone from nasion to tip lobule, alar lobes, blended into the cheeks.
  const double nw = s.nose_width;
  const Vec3 tip = nose_tip_centre(s);
  double nose = sd_round_cone(p, {0, -0.0150, s.nasion_z - 0.004}, tip, 0.0050 * nw, 0.0093 * nw);
  const double ala = sd_ellipsoid(p, {s.alar_half_width - 0.0068 * nw, -0.0255, tip.z - 0.0075},
                                  {0.0068 * nw, 0.0095, 0.0072});
  // Lower nose between the alae and the lobule (the nostrils' vestibules live in it).
  const double nasal_base = sd_ellipsoid(p, {0, -0.0330, tip.z - 0.0035}, {0.0100 * nw, 0.0100, 0.0068});
  nose = smin(nose, nasal_base, 0.004);
  d = smin(d, nose, 0.0075);
  // The alae sit on the cheek with a tighter blend: the alar-facial groove.
  d = smin(d, smin(ala, nose + 0.001, 0.004), 0.0035);

  // Philtral columns between subnasale and the Cupid's bow.
  const double sz = s.stomion_z;
  const double philtrum = sd_capsule(p, {0.0026, s.stomion_y + 0.0030, sz + 0.0195},
                                     {0.0050, s.stomion_y - 0.0018, sz + 0.0098}, 0.0011);
  d = smin(d, philtrum, 0.004);

  // Lips, in a frame bent along the dental arch.
  const double u = std::min(p.x / s.mouth_half_width, 1.6);
  const Vec3 pb{p.x, p.y - s.arch_depth * u * u, p.z};
  const double lf = s.lip_fullness;
  const double upper = sd_ellipsoid(pb, {0, s.stomion_y + 0.0012, sz + 0.0058},
                                    {s.mouth_half_width * 0.88, 0.0047 * lf, 0.0052 * lf});
  const double lower = sd_ellipsoid(pb, {0, s.stomion_y + 0.0015, sz - 0.0050},
                                    {s.mouth_half_width * 0.82, 0.0050 * lf, 0.0058 * lf});
  d = smin(d, std::min(upper, lower), 0.007);

  // The ears are separate thin meshes (head_parts.cpp, add_ears): a field can only make
  // a plate glued to the head, too thick to show the auricle's translucency.

  // The neck stub ends in a flat cut.
  d = smax(d, -(p.z + 0.190), 0.004);
  return d;
}

}  // namespace facefarm::anim
