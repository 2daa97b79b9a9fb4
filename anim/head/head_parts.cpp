#include "anim/head/head_parts.h"

#include "anim/core/constants.h"
#include "anim/head/ear.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

namespace facefarm::anim {

namespace {

Vec3 mirror(const Vec3& p) { return {-p.x, p.y, p.z}; }

void add_face(CageMesh& m, std::initializer_list<int> vs, SurfacePart part) {
  m.face_sizes.push_back(static_cast<int>(vs.size()));
  m.face_indices.insert(m.face_indices.end(), vs);
  m.face_parts.push_back(part);
}

void crease(CageMesh& m, int a, int b, float s) {
  m.crease_edges.emplace_back(a, b);
  m.crease_sharpness.push_back(s);
}

// Surface of revolution about the axis `axis` through `centre`: one profile point
// (rho = distance from the axis, h = height along the axis) per ring, poles where rho = 0
// at the ends. `parts[k]` is the part of the band between ring k and ring k + 1.
// `creased[k]`: crease sharpness on ring k (0 = none).
void add_revolved(CageMesh& m, const Vec3& centre, const Vec3& axis, int segments,
                  const std::vector<std::pair<double, double>>& profile,
                  const std::vector<SurfacePart>& parts, const std::vector<float>& creased) {
  // Orthonormal frame: axis and two perpendiculars (e1 towards +Z where possible).
  const Vec3 a = normalize(axis);
  Vec3 e1 = Vec3{0, 0, 1} - a * a.z;
  if (length(e1) < 1e-6) e1 = Vec3{1, 0, 0} - a * a.x;
  e1 = normalize(e1);
  const Vec3 e2 = cross(a, e1);
  std::vector<int> ring_start;
  const int rings = static_cast<int>(profile.size());
  for (int r = 0; r < rings; ++r) {
    const auto [rho, h] = profile[r];
    ring_start.push_back(static_cast<int>(m.positions.size()));
    if (rho <= 0) {
      m.positions.push_back(centre + a * h);
      continue;
    }
    for (int k = 0; k < segments; ++k) {
      const double t = 2 * kPi * k / segments;
      m.positions.push_back(centre + a * h + (e1 * std::cos(t) + e2 * std::sin(t)) * rho);
    }
  }
  auto vid = [&](int r, int k) {
    return profile[r].first <= 0 ? ring_start[r] : ring_start[r] + ((k % segments) + segments) % segments;
  };
  for (int r = 0; r + 1 < rings; ++r) {
    for (int k = 0; k < segments; ++k) {
      // The axis points out of the first pole: rings advance inwards, so the winding
      // (k+1 before k on ring r) faces outwards.
      const int a0 = vid(r, k), a1 = vid(r, k + 1), b0 = vid(r + 1, k), b1 = vid(r + 1, k + 1);
      if (profile[r].first <= 0) add_face(m, {a0, b0, b1}, parts[r]);
      else if (profile[r + 1].first <= 0) add_face(m, {a0, b0, a1}, parts[r]);
      else add_face(m, {a0, b0, b1, a1}, parts[r]);
    }
  }
  for (int r = 0; r < rings; ++r) {
    if (r < static_cast<int>(creased.size()) && creased[r] > 0 && profile[r].first > 0) {
      for (int k = 0; k < segments; ++k) crease(m, vid(r, k), vid(r, k + 1), creased[r]);
    }
  }
}

// A closed box cage (8 vertices, 6 quads) with all edges semi-sharp, so Catmull-Clark
// rounds it into a tooth-like block. Local axes: w (mesio-distal), t (labial), h (up).
void add_box(CageMesh& m, const Vec3& c, const Vec3& w, const Vec3& t, const Vec3& h,
             SurfacePart part, float sharpness) {
  const int b = static_cast<int>(m.positions.size());
  for (int k = 0; k < 8; ++k) {
    const double sw = (k & 1) ? 1 : -1, st = (k & 2) ? 1 : -1, sh = (k & 4) ? 1 : -1;
    m.positions.push_back(c + w * sw + t * st + h * sh);
  }
  // Outward winding follows the handedness of (w, t, h).
  const bool right_handed = dot(cross(w, t), h) > 0;
  auto f = [&](int p, int q, int r, int s) {
    if (right_handed) add_face(m, {b + p, b + q, b + r, b + s}, part);
    else add_face(m, {b + s, b + r, b + q, b + p}, part);
  };
  f(0, 2, 3, 1);  // -h
  f(4, 5, 7, 6);  // +h
  f(0, 1, 5, 4);  // -t
  f(2, 6, 7, 3);  // +t
  f(0, 4, 6, 2);  // -w
  f(1, 3, 7, 5);  // +w
  const int edges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                            {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (const auto& e : edges) crease(m, b + e[0], b + e[1], sharpness);
}

}  // namespace

std::vector<int> mirror_partners(const CageMesh& mesh, double tol) {
  const double cell = std::max(tol * 4, 1e-5);
  std::map<std::tuple<long, long, long>, std::vector<int>> grid;
  auto key = [&](const Vec3& p) {
    return std::make_tuple(std::lround(std::floor(p.x / cell)), std::lround(std::floor(p.y / cell)),
                           std::lround(std::floor(p.z / cell)));
  };
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) grid[key(mesh.positions[v])].push_back(int(v));
  std::vector<int> out(mesh.positions.size(), -1);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3 q = mirror(mesh.positions[v]);
    const auto [kx, ky, kz] = key(q);
    double best = tol;
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({kx + dx, ky + dy, kz + dz});
          if (it == grid.end()) continue;
          for (int w : it->second) {
            const double d = length(mesh.positions[w] - q);
            if (d <= best) { best = d; out[v] = w; }
          }
        }
  }
  return out;
}

void symmetrize(CageMesh& mesh) {
  const auto partner = mirror_partners(mesh, 2e-5);
  std::vector<Vec3> out = mesh.positions;
  for (std::size_t v = 0; v < out.size(); ++v) {
    const int w = partner[v];
    if (w < 0 || partner[w] != static_cast<int>(v)) {
      throw std::logic_error("head builder: vertex " + std::to_string(v) + " of " + mesh.name +
                             " has no mirror partner");
    }
    const Vec3 p = mesh.positions[v], q = mirror(mesh.positions[w]);
    out[v] = (p + q) * 0.5;
    if (w == static_cast<int>(v)) out[v].x = 0;
  }
  // Partners now hold each other's exact mirror images.
  for (std::size_t v = 0; v < out.size(); ++v) {
    const int w = partner[v];
    if (w > static_cast<int>(v)) out[w] = mirror(out[v]);
  }
  mesh.positions = out;
}

void add_cylindrical_uvs(CageMesh& mesh, const Vec3& centre) {
  double zmin = 1e9, zmax = -1e9;
  for (const auto& p : mesh.positions) { zmin = std::min(zmin, p.z); zmax = std::max(zmax, p.z); }
  std::vector<std::array<float, 2>> uv(mesh.positions.size());
  for (std::size_t v = 0; v < uv.size(); ++v) {
    const Vec3 d = mesh.positions[v] - centre;
    const double theta = std::atan2(d.x, -d.y);  // 0 at the front, +-pi at the back
    uv[v] = {static_cast<float>(0.5 + theta / (2 * kPi)),
             static_cast<float>((mesh.positions[v].z - zmin) / (zmax - zmin))};
  }
  mesh.uvs.clear();
  mesh.face_uv_indices.clear();
  // Shared UVs per vertex; faces straddling the back seam get their own copies with u + 1.
  for (const auto& t : uv) { mesh.uvs.push_back(t[0]); mesh.uvs.push_back(t[1]); }
  std::size_t offset = 0;
  for (int n : mesh.face_sizes) {
    float umin = 2, umax = -1;
    for (int k = 0; k < n; ++k) {
      const float u = uv[mesh.face_indices[offset + k]][0];
      umin = std::min(umin, u); umax = std::max(umax, u);
    }
    const bool wraps = umax - umin > 0.5f;
    for (int k = 0; k < n; ++k) {
      const int v = mesh.face_indices[offset + k];
      if (wraps && uv[v][0] < 0.5f) {
        mesh.face_uv_indices.push_back(static_cast<int>(mesh.uvs.size() / 2));
        mesh.uvs.push_back(uv[v][0] + 1.0f);
        mesh.uvs.push_back(uv[v][1]);
      } else {
        mesh.face_uv_indices.push_back(v);
      }
    }
    offset += n;
  }
}

void add_eyes_and_teeth(const HeadShape& s, FaceModel* model) {
  const double R = s.eye_radius;
  // Catmull-Clark pulls a ring of 24 inwards by ~1.1 %; the cage is set out to match.
  const double Rc = R * 1.012;
  const double limbus_h = std::sqrt(R * R - s.iris_radius * s.iris_radius);  // depth of the limbus
  const double iris_h = limbus_h - 0.0002;   // iris plane just behind the limbus
  const double pupil_h = iris_h - 0.0001;
  for (int side = 1; side >= -1; side -= 2) {
    const Vec3 centre{side * s.eye_x, 0, 0};
    // Globe: axis out of the face (-Y); profile from the pupil centre round to the back.
    CageMesh eye;
    eye.name = side > 0 ? "eye.l" : "eye.r";
    eye.motion = CageMesh::Motion::Rigid;
    std::vector<std::pair<double, double>> prof = {
        {0, pupil_h}, {s.pupil_radius * 0.55, pupil_h}, {s.pupil_radius, pupil_h},
        {s.pupil_radius + 0.0004, iris_h}, {0.0036, iris_h + 0.0001}, {s.iris_radius - 0.0005, iris_h},
        {s.iris_radius * 1.005, iris_h - 0.0001}};
    std::vector<SurfacePart> parts = {SurfacePart::Pupil, SurfacePart::Pupil, SurfacePart::Iris,
                                      SurfacePart::Iris,  SurfacePart::Iris,  SurfacePart::Iris};
    std::vector<float> cr = {0, 0, 2.0f, 0, 0, 0, 2.5f};
    const double alpha_l = std::asin(s.iris_radius / R);
    for (double a : {alpha_l, 0.62, 0.85, 1.1, 1.4, 1.75, 2.1, 2.5, 2.85}) {
      prof.push_back({Rc * std::sin(a), Rc * std::cos(a)});
      parts.push_back(SurfacePart::Sclera);
      cr.push_back(0);
    }
    prof[7].first = s.iris_radius * 1.012;  // limbus ring on the globe
    prof[7].second = limbus_h;
    cr[7] = 2.5f;
    parts[6] = SurfacePart::Iris;  // the limbal wall from the recessed iris up to the globe
    prof.push_back({0, -Rc});
    parts.push_back(SurfacePart::Sclera);
    add_revolved(eye, centre, {0, -1, 0}, 24, prof, parts, cr);
    model->meshes.push_back(std::move(eye));

    // Cornea: a closed lens, spherical cap (radius of curvature 7.8 mm) through the
    // limbus, its rim buried just inside the globe, flat back just in front of the iris.
    CageMesh cornea;
    cornea.name = side > 0 ? "cornea.l" : "cornea.r";
    cornea.motion = CageMesh::Motion::Rigid;
    const double rc = s.cornea_radius;
    const double cc = limbus_h - std::sqrt(rc * rc - s.iris_radius * s.iris_radius);  // centre depth
    const double back_h = iris_h + 0.00025;
    const double rim = s.iris_radius + 0.0003;
    std::vector<std::pair<double, double>> cp = {{0, cc + rc}};
    for (double f : {0.3, 0.55, 0.8, 1.0}) {
      const double rho = rim * f;
      cp.push_back({rho, cc + std::sqrt(rc * rc - rho * rho)});
    }
    cp.push_back({s.iris_radius - 0.0004, back_h});
    cp.push_back({0.0025, back_h});
    cp.push_back({0, back_h});
    add_revolved(cornea, centre, {0, -1, 0}, 24, cp, std::vector<SurfacePart>(7, SurfacePart::Cornea),
                 {0, 0, 0, 0, 10.0f, 0, 0, 0});
    model->meshes.push_back(std::move(cornea));
  }

  // Teeth along a parabolic dental arch; crowns half hidden in the gums.
  CageMesh upper, lower;
  upper.name = "teeth.upper";
  upper.motion = CageMesh::Motion::Rigid;
  lower.name = "teeth.lower";
  lower.motion = CageMesh::Motion::Jaw;
  const double k_arch = 40.0;  // y = y0 + k x^2 (1/m)
  auto place_row = [&](CageMesh& m, double y0, double edge_z, bool is_upper,
                       const std::vector<std::array<double, 3>>& teeth) {
    // March along the arch by arc length.
    double x = 0;
    for (const auto& [width, height, depth] : teeth) {
      // Advance half a tooth, place, advance the other half.
      auto advance = [&](double len) {
        double done = 0;
        while (done < len) {
          const double dx = 0.00005;
          done += dx * std::sqrt(1 + 4 * k_arch * k_arch * x * x);
          x += dx;
        }
      };
      advance(width / 2);
      const double slope = 2 * k_arch * x;
      const Vec3 tangent = normalize(Vec3{1, slope, 0});
      const Vec3 labial = normalize(Vec3{slope, -1, 0});
      const double hz = is_upper ? edge_z + height / 2 : edge_z - height / 2;
      const Vec3 c = Vec3{x, y0 + k_arch * x * x, hz} + labial * (-depth / 2);
      for (int side = 1; side >= -1; side -= 2) {
        const Vec3 cs = side > 0 ? c : mirror(c);
        const Vec3 ts = side > 0 ? tangent : mirror(tangent);
        const Vec3 ls = side > 0 ? labial : mirror(labial);
        add_box(m, cs, ts * (width * 0.47), ls * (depth / 2), Vec3{0, 0, height / 2}, SurfacePart::Teeth, 1.2f);
      }
      advance(width / 2);
    }
  };
  const double y_front = s.stomion_y + 0.0075;
  place_row(upper, y_front, s.stomion_z - 0.0015, true,
            {{0.0086, 0.0105, 0.0065}, {0.0067, 0.0090, 0.0060}, {0.0077, 0.0100, 0.0075},
             {0.0070, 0.0085, 0.0085}, {0.0066, 0.0080, 0.0085}, {0.0100, 0.0075, 0.0100}});
  // The rows meet edge to edge with 0.3 mm between them (the rest bite): the lower row's
  // edge 2 mm above the upper's put 985 level-2 triangle pairs of the rows through each
  // other at rest (issue 8, defect 7), and the mandible never closes past this bite.
  place_row(lower, y_front + 0.0022, s.stomion_z - 0.0018, false,
            {{0.0055, 0.0090, 0.0060}, {0.0060, 0.0090, 0.0060}, {0.0068, 0.0100, 0.0070},
             {0.0070, 0.0085, 0.0080}, {0.0070, 0.0080, 0.0085}, {0.0105, 0.0075, 0.0100}});
  model->meshes.push_back(std::move(upper));
  model->meshes.push_back(std::move(lower));
}

void add_garment(const HeadShape& s, FaceModel* model) {
  CageMesh g;
  g.name = "garment";
  g.motion = CageMesh::Motion::Rigid;
  // Rings top to bottom: {z, half width x, half depth y, centre y, superellipse exponent}.
  // Ring 0 lies inside the neck at the collar's height, ring 1 is the collar's lip: the
  // flat band between them meets the neck all round, so no gap shows the neck's cut.
  const double w = s.head_half_width / 0.0745;
  struct Ring { double z, a, b, yc, n; };
  // The collar hugs the neck (7 mm proud of it at the lip) and the whole bust sits under
  // the neck's leaning axis (tests/head/bust_test.cpp: the collar hides the cut).
  const double nw = s.neck_half_width, nd = s.neck_half_depth;
  const double shift = neck_axis_y_at(s, -0.158) - 0.066;
  std::vector<Ring> rings = {
      {-0.158, nw - 0.016, nd - 0.014, 0.066, 2.0},     {-0.158, nw + 0.007 * w, nd + 0.007, 0.066, 2.2},
      {-0.168, nw + 0.016 * w, nd + 0.014, 0.067, 2.3}, {-0.184, 0.112 * w, 0.080, 0.070, 2.6},
      {-0.204, 0.160 * w, 0.092, 0.072, 3.0}, {-0.236, 0.190 * w, 0.100, 0.075, 3.4},
      {-0.290, 0.204 * w, 0.106, 0.076, 3.4}, {-0.380, 0.198 * w, 0.110, 0.076, 3.2},
      {-0.425, 0.150 * w, 0.085, 0.076, 2.6}};
  for (Ring& r : rings) r.yc += shift;
  const int segments = 32;
  const double kTwoPi = 2 * kPi;
  // Pole at each end, rings between; faces wound outward (normals away from the axis).
  const int top = 0;
  g.positions.push_back({0, rings.front().yc, rings.front().z});
  for (const Ring& r : rings) {
    for (int k = 0; k < segments; ++k) {
      const double t = kTwoPi * k / segments;
      const double c = std::cos(t), sn = std::sin(t);
      const double e = 2.0 / r.n;
      g.positions.push_back({r.a * std::copysign(std::pow(std::abs(c), e), c),
                             r.yc + r.b * std::copysign(std::pow(std::abs(sn), e), sn), r.z});
    }
  }
  const int bottom = static_cast<int>(g.positions.size());
  g.positions.push_back({0, rings.back().yc, rings.back().z - 0.008});
  auto v = [&](int ring, int k) { return 1 + ring * segments + ((k % segments) + segments) % segments; };
  const int nr = static_cast<int>(rings.size());
  // Angle increases from +X towards +Y (counter-clockwise seen from above), rings go
  // down: (k, next ring, k + 1) order faces outward.
  for (int k = 0; k < segments; ++k) add_face(g, {top, v(0, k), v(0, k + 1)}, SurfacePart::Garment);
  for (int r = 0; r + 1 < nr; ++r) {
    for (int k = 0; k < segments; ++k)
      add_face(g, {v(r, k), v(r + 1, k), v(r + 1, k + 1), v(r, k + 1)}, SurfacePart::Garment);
  }
  for (int k = 0; k < segments; ++k) add_face(g, {bottom, v(nr - 1, k + 1), v(nr - 1, k)}, SurfacePart::Garment);
  // The collar's fold stays crisp.
  for (int k = 0; k < segments; ++k) crease(g, v(1, k), v(1, k + 1), 1.5f);
  symmetrize(g);
  model->meshes.push_back(std::move(g));
}

void add_ears(const HeadShape& s, FaceModel* model) { model->meshes.push_back(build_ears(s)); }

}  // namespace facefarm::anim
