#include "anim/fit/normalise.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "anim/core/input_error.h"

namespace facefarm::fit {

namespace {

using Mat4 = std::array<std::array<double, 4>, 4>;

// Eigenvector of the largest eigenvalue of a symmetric 4x4 matrix (cyclic Jacobi).
std::array<double, 4> dominant_eigenvector(Mat4 a) {
  Mat4 v{};
  for (int i = 0; i < 4; ++i) v[i][i] = 1;
  for (int sweep = 0; sweep < 50; ++sweep) {
    double off = 0;
    for (int p = 0; p < 4; ++p)
      for (int q = p + 1; q < 4; ++q) off += a[p][q] * a[p][q];
    if (off < 1e-30) break;
    for (int p = 0; p < 4; ++p)
      for (int q = p + 1; q < 4; ++q) {
        if (std::abs(a[p][q]) < 1e-300) continue;
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = (theta >= 0 ? 1 : -1) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 4; ++k) {  // columns p, q
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 4; ++k) {  // rows p, q
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 4; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  int best = 0;
  for (int i = 1; i < 4; ++i)
    if (a[i][i] > a[best][best]) best = i;
  return {v[0][best], v[1][best], v[2][best], v[3][best]};
}

double rotation_angle_deg(const RigidTransform& r) {
  const double c = std::clamp((r.R[0][0] + r.R[1][1] + r.R[2][2] - 1) / 2, -1.0, 1.0);
  return std::acos(c) * 180 / std::numbers::pi;
}

using Bones = std::array<Vec3, anim::kBoneCount>;
using Points = std::array<Vec3, kLandmarkCount>;

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Frames averaged as the provisional neutral before the segment is known.
std::size_t provisional_neutral_count(std::size_t n) { return std::clamp<std::size_t>(n / 10, 3, n); }

void check_frames(std::size_t n) {
  if (n < 6)
    throw std::runtime_error(fmt::format("only {} usable frames; the fit needs at least 6 (neutral and movement)", n));
}

Segment resolve_segment(const std::vector<double>& time, const std::vector<Bones>& provisional,
                        const NormaliseOptions& o) {
  if (!o.segment) return detect_segment(time, provisional);
  const Segment s = *o.segment;
  if (!(s.t1 > s.t0))
    throw InputError({}, "--segment", fmt::format("expected T0 < T1 (seconds), got {},{}", s.t0, s.t1));
  const auto inside = std::count_if(time.begin(), time.end(), [&](double t) { return t >= s.t0 && t <= s.t1; });
  if (inside < 4)
    throw InputError({}, "--segment",
                     fmt::format("{},{} s holds {} usable frames of the track ({:.3f}..{:.3f} s); the fit needs at least 4",
                                 s.t0, s.t1, inside, time.front(), time.back()));
  return s;
}

// Offsets of every frame from the mean of the frames before t0 (at least the first).
std::vector<Bones> offsets_from_neutral(const std::vector<double>& time, const std::vector<Bones>& bones,
                                        double t0, int* neutral_frames) {
  Bones rest{};
  int n = 0;
  for (std::size_t f = 0; f < bones.size() && (time[f] <= t0 || n == 0); ++f, ++n)
    for (int b = 0; b < anim::kBoneCount; ++b) rest[b] += bones[f][b];
  for (auto& r : rest) r = r / n;
  std::vector<Bones> out(bones.size());
  for (std::size_t f = 0; f < bones.size(); ++f)
    for (int b = 0; b < anim::kBoneCount; ++b) out[f][b] = bones[f][b] - rest[b];
  if (neutral_frames) *neutral_frames = n;
  return out;
}

std::vector<Bones> provisional_offsets(const std::vector<Bones>& bones) {
  const std::size_t k = provisional_neutral_count(bones.size());
  std::vector<double> time(bones.size());
  for (std::size_t f = 0; f < bones.size(); ++f) time[f] = f < k ? 0 : 1;
  return offsets_from_neutral(time, bones, 0, nullptr);
}

}  // namespace

RigidTransform rigid_align(const std::vector<Vec3>& src, const std::vector<Vec3>& dst) {
  if (src.size() != dst.size() || src.size() < 3) throw std::invalid_argument("rigid_align needs >= 3 point pairs");
  Vec3 cs, cd;
  for (std::size_t i = 0; i < src.size(); ++i) {
    cs += src[i];
    cd += dst[i];
  }
  cs = cs / static_cast<double>(src.size());
  cd = cd / static_cast<double>(src.size());
  double S[3][3] = {};
  for (std::size_t i = 0; i < src.size(); ++i) {
    const Vec3 a = src[i] - cs, b = dst[i] - cd;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) S[r][c] += a[r] * b[c];
  }
  // Horn (1987): the rotation is the unit quaternion maximising q^T N q.
  const double xx = S[0][0], xy = S[0][1], xz = S[0][2], yx = S[1][0], yy = S[1][1], yz = S[1][2],
               zx = S[2][0], zy = S[2][1], zz = S[2][2];
  const Mat4 N = {{{xx + yy + zz, yz - zy, zx - xz, xy - yx},
                   {yz - zy, xx - yy - zz, xy + yx, zx + xz},
                   {zx - xz, xy + yx, -xx + yy - zz, yz + zy},
                   {xy - yx, zx + xz, yz + zy, -xx - yy + zz}}};
  const auto q = dominant_eigenvector(N);
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  RigidTransform r;
  r.R = {{{w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)},
          {2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)},
          {2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z}}};
  r.t = cd - r.apply(cs);  // r.t is still zero here: t = cd - R cs
  return r;
}

Segment detect_segment(const std::vector<double>& time, const std::vector<Bones>& offsets) {
  const std::size_t n = offsets.size();
  check_frames(n);
  std::vector<double> m(n);
  for (std::size_t f = 0; f < n; ++f) {
    double s = 0;
    for (const auto& o : offsets[f]) s += dot(o, o);
    m[f] = std::sqrt(s);
  }
  // A 3-frame median keeps single outliers from starting or ending the segment.
  std::vector<double> ms(n);
  for (std::size_t f = 0; f < n; ++f) {
    const std::size_t a = f == 0 ? 0 : f - 1, b = std::min(n - 1, f + 1);
    ms[f] = median(std::vector<double>(m.begin() + a, m.begin() + b + 1));
  }
  const std::size_t k = provisional_neutral_count(n);
  const std::vector<double> head(ms.begin(), ms.begin() + k);
  const double base = median(head);
  std::vector<double> dev;
  for (double v : head) dev.push_back(std::abs(v - base));
  const double noise = 1.4826 * median(dev);
  const auto peak_it = std::max_element(ms.begin(), ms.end());
  const double peak = *peak_it;
  if (!(peak - base > std::max(6 * noise, 1e-6)))
    throw std::runtime_error(fmt::format(
        "no movement found: the largest offset from the first frames is {:.3g} face units against a noise of {:.3g}; "
        "give the segment with --segment T0,T1",
        peak - base, noise));
  // Thresholds just outside the noise, then a pad of 10 % of the span on both sides:
  // a segment a little too wide costs nothing (q̂ is 0 before t_d and u after 1 - t_s,
  // so the fit takes the extra frames into t_d and t_s); one too narrow cuts motion off.
  const double margin = std::max(0.005 * (peak - base), 4 * noise);
  std::size_t i1 = 0;
  while (ms[i1] < peak - margin) ++i1;
  std::size_t i0 = i1;
  while (i0 > 0 && ms[i0] > base + margin) --i0;
  if (i1 - i0 < 3)
    throw std::runtime_error(fmt::format("the detected movement {:.3f}..{:.3f} s spans fewer than 4 frames; "
                                         "give the segment with --segment T0,T1", time[i0], time[i1]));
  const double pad = 0.1 * (time[i1] - time[i0]);
  Segment s{std::max(time.front(), time[i0] - pad), std::min(time.back(), time[i1] + pad), true};
  return s;
}

NormalisedTrack normalise_landmarks(const LandmarkTrack& track, const NormaliseOptions& o) {
  const std::size_t n = track.points.size();
  check_frames(n);
  const auto& stable = stable_landmarks();
  // Aligns every frame's stable points onto `ref`; returns the aligned landmarks.
  auto align_all = [&](const Points& ref, NormalisedTrack* out) {
    std::vector<Vec3> dst;
    for (int i : stable) dst.push_back(ref[i]);
    std::vector<Points> aligned(n);
    double sq = 0;
    for (std::size_t f = 0; f < n; ++f) {
      std::vector<Vec3> src;
      for (int i : stable) src.push_back(track.points[f][i]);
      const RigidTransform r = rigid_align(src, dst);
      for (int i = 0; i < kLandmarkCount; ++i) aligned[f][i] = r.apply(track.points[f][i]);
      for (std::size_t j = 0; j < stable.size(); ++j) {
        const Vec3 d = aligned[f][stable[j]] - dst[j];
        sq += dot(d, d);
      }
      if (out) out->head_rotation_deg = std::max(out->head_rotation_deg, rotation_angle_deg(r));
    }
    if (out) out->alignment_rms = std::sqrt(sq / (n * stable.size()));
    return aligned;
  };
  auto mean_points = [&](const std::vector<Points>& pts, std::size_t count) {
    Points mean{};
    for (std::size_t f = 0; f < count; ++f)
      for (int i = 0; i < kLandmarkCount; ++i) mean[i] += pts[f][i];
    for (auto& p : mean) p = p / static_cast<double>(count);
    return mean;
  };
  auto face_bones = [&](const std::vector<Points>& pts, const FaceFrame& frame) {
    std::vector<Bones> bones(n);
    for (std::size_t f = 0; f < n; ++f) {
      const Bones b = bones_from_landmarks(pts[f]);
      for (int i = 0; i < anim::kBoneCount; ++i) bones[f][i] = frame.face_point(b[i]);
    }
    return bones;
  };

  // Pass 1: align to the first frame, find the segment from a provisional neutral.
  std::vector<Points> aligned = align_all(track.points.front(), nullptr);
  Points ref = mean_points(aligned, provisional_neutral_count(n));
  const Segment seg = resolve_segment(track.time_s, provisional_offsets(face_bones(aligned, face_frame_from_landmarks(ref))), o);
  // Pass 2: the neutral is the mean of the frames before t0; align to it, twice so the
  // reference is itself the mean of aligned neutral frames.
  NormalisedTrack out;
  std::size_t neutral = 0;
  while (neutral < n && track.time_s[neutral] <= seg.t0) ++neutral;
  neutral = std::max<std::size_t>(neutral, 1);
  for (int pass = 0; pass < 2; ++pass) {
    ref = mean_points(aligned, neutral);
    out.head_rotation_deg = 0;
    aligned = align_all(ref, &out);
  }
  const FaceFrame frame = face_frame_from_landmarks(mean_points(aligned, neutral));
  out.time_s = track.time_s;
  out.segment = seg;
  out.ipd = frame.ipd;
  out.alignment_rms /= frame.ipd;
  out.offsets = offsets_from_neutral(track.time_s, face_bones(aligned, frame), seg.t0, &out.neutral_frames);
  return out;
}

NormalisedTrack normalise_bones(const BoneTrack& track, const NormaliseOptions& o) {
  const std::size_t n = track.bones.size();
  check_frames(n);
  if (!(o.ipd > 0)) throw InputError({}, "--ipd", "expected a positive inter-pupillary distance in the file's units");
  std::vector<Bones> bones(n);
  for (std::size_t f = 0; f < n; ++f)
    for (int b = 0; b < anim::kBoneCount; ++b) bones[f][b] = track.bones[f][b] / o.ipd;
  NormalisedTrack out;
  out.time_s = track.time_s;
  out.ipd = o.ipd;
  out.segment = resolve_segment(track.time_s, provisional_offsets(bones), o);
  out.offsets = offsets_from_neutral(track.time_s, bones, out.segment.t0, &out.neutral_frames);
  return out;
}

}  // namespace facefarm::fit
