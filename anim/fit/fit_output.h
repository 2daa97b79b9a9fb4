#pragma once
// What facefarm fit writes: an emotion table in the format of anim/data/emotions.toml
// (one emotion, a timing rule with t_d, t_s and u per bone coordinate; a scene uses it
// with animation.emotions_table), a per-coordinate report CSV, and the measured
// samples for the plot.
#include <ostream>
#include <string>

#include "anim/fit/normalise.h"
#include "anim/fit/trajectory_fit.h"

namespace facefarm::fit {

// Where the fit came from, for the table's header comment and the report.
struct FitProvenance {
  std::string tracks_file;
  std::string format;  // openface | bones | facefarm
  int frames_used = 0;
  DroppedRows dropped;
};

// The emotion table. The emotion's segment duration (t1 - t0 seconds) is stated in the
// header comment: a timeline segment of that duration reproduces the recorded timing.
void write_emotion_table(std::ostream& out, const std::string& emotion, const FitResult& fit,
                         const NormalisedTrack& track, const FitProvenance& from);

// Report CSV: one row per bone coordinate, then one `overall` row:
// bone,coordinate,group,region,scope,t_d,t_s,u,rmse,r2,samples,moving,
// bone_t_d,bone_t_s,bone_u,bone_rmse,bone_r2,t0_s,t1_s   (u, rmse face units)
void write_fit_report(std::ostream& out, const FitResult& fit, const NormalisedTrack& track);

// Measured offsets of every frame (face units): time_s,<bone>.x,... as the trajectory CSV.
void write_measured_csv(std::ostream& out, const NormalisedTrack& track);

}  // namespace facefarm::fit
