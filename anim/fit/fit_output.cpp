#include "anim/fit/fit_output.h"

#include <algorithm>

#include <fmt/format.h>

#include "anim/model/emotions.h"

namespace facefarm::fit {

namespace {

int group_of(int bone) {
  for (int g = 0; g < anim::kGroupCount; ++g)
    for (int b : anim::group_bones(g))
      if (b == bone) return g + 1;
  return 0;
}

const char* scope_name(FitScope s) { return s == FitScope::bone ? "bone" : "group"; }

}  // namespace

void write_emotion_table(std::ostream& out, const std::string& emotion, const FitResult& fit,
                         const NormalisedTrack& track, const FitProvenance& from) {
  const double duration = track.segment.t1 - track.segment.t0;
  double t_d = fit.default_t_d, t_s = fit.default_t_s;
  if (t_d + t_s > 0.98) t_s = std::max(0.0, 0.98 - t_d);  // medians of valid pairs can still sum past 1
  out << fmt::format("# facefarm emotion table fitted by `facefarm fit` (format: anim/data/emotions.toml).\n");
  out << fmt::format("# Tracks: {} ({}), {} frames used, {} dropped (success=0: {}, low confidence: {}, NaN: {}, "
                     "incomplete: {}).\n",
                     from.tracks_file, from.format, from.frames_used, from.dropped.total(), from.dropped.failed,
                     from.dropped.low_confidence, from.dropped.not_finite, from.dropped.incomplete);
  out << fmt::format("# Onset-to-apex segment {:.4f}..{:.4f} s ({}), neutral = {} frames before it; IPD {:.4g} "
                     "(input units).\n",
                     track.segment.t0, track.segment.t1, track.segment.automatic ? "detected" : "given",
                     track.neutral_frames, track.ipd);
  out << fmt::format("# Fit per {}: RMSE {:.4g} face units, R2 {:.4f} (per bone: RMSE {:.4g}, R2 {:.4f}).\n",
                     scope_name(fit.scope), fit.rmse, fit.r2, fit.rmse_per_bone, fit.r2_per_bone);
  out << fmt::format("# Use: animation.emotions_table = \"<this file>\" and a timeline segment\n"
                     "#   {{ to = \"{}\", duration = {:.4f} }}   (the recorded onset duration, seconds).\n",
                     emotion, duration);
  out << "# u is in face units (1 = inter-pupillary distance), face frame (+X subject's left,\n"
         "# -Y out of the face, +Z up). Coordinates marked static barely moved: their timing\n"
         "# is the default below (the median of the moving ones), their u the fitted value.\n\n";
  out << fmt::format("[{}]\n", emotion);
  // A TOML basic string: the file name may hold quotes or backslashes.
  std::string name = from.tracks_file.substr(from.tracks_file.find_last_of('/') + 1);
  std::string quoted;
  for (char ch : name) quoted += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
  out << fmt::format("description = \"Fitted from {} ({:.3f} s onset)\"\n", quoted, duration);
  out << "action_units = []\n";
  out << fmt::format("t_d = {:.6g}\nt_s = {:.6g}\ntiming = [\n", t_d, t_s);
  for (int b = 0; b < anim::kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) {
      const CoordinateFit& c = fit.coord[b][k];
      const std::string sel =
          fmt::format("bone = \"{}\", coordinate = \"{}\"", anim::kBoneNames[b], anim::kCoordinateNames[k]);
      if (c.moving)
        out << fmt::format("  {{ {}, t_d = {:.6g}, t_s = {:.6g}, u = {:.6g} }},  # RMSE {:.3g}, R2 {:.3f}\n", sel,
                           c.p.t_d, c.p.t_s, c.p.u, c.rmse, c.r2);
      else
        out << fmt::format("  {{ {}, u = {:.6g} }},  # static (R2 {:.3f})\n", sel, c.p.u, c.r2);
    }
  out << "]\n";
}

void write_fit_report(std::ostream& out, const FitResult& fit, const NormalisedTrack& track) {
  out << "bone,coordinate,group,region,scope,t_d,t_s,u,rmse,r2,samples,moving,"
         "bone_t_d,bone_t_s,bone_u,bone_rmse,bone_r2,t0_s,t1_s\n";
  for (int b = 0; b < anim::kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) {
      const CoordinateFit& c = fit.coord[b][k];
      const CoordinateFit& p = fit.per_bone[b][k];
      out << fmt::format("{},{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n",
                         anim::kBoneNames[b], anim::kCoordinateNames[k], group_of(b),
                         anim::region_name(anim::bone_region(b)), scope_name(fit.scope), c.p.t_d, c.p.t_s, c.p.u,
                         c.rmse, c.r2, c.samples, c.moving ? 1 : 0, p.p.t_d, p.p.t_s, p.p.u, p.rmse, p.r2,
                         track.segment.t0, track.segment.t1);
    }
  out << fmt::format("overall,all,0,all,{},{:.6g},{:.6g},,{:.6g},{:.6g},,,,,,{:.6g},{:.6g},{:.6g},{:.6g}\n",
                     scope_name(fit.scope), fit.default_t_d, fit.default_t_s, fit.rmse, fit.r2, fit.rmse_per_bone,
                     fit.r2_per_bone, track.segment.t0, track.segment.t1);
}

void write_measured_csv(std::ostream& out, const NormalisedTrack& track) {
  out << "time_s";
  for (int b = 0; b < anim::kBoneCount; ++b)
    for (char c : anim::kCoordinateNames) out << ',' << anim::kBoneNames[b] << '.' << c;
  out << '\n';
  for (std::size_t f = 0; f < track.time_s.size(); ++f) {
    out << fmt::format("{:.9g}", track.time_s[f]);
    for (int b = 0; b < anim::kBoneCount; ++b)
      for (int k = 0; k < 3; ++k) out << fmt::format(",{:.9g}", track.offsets[f][b][k]);
    out << '\n';
  }
}

}  // namespace facefarm::fit
