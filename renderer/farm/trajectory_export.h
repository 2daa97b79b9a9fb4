#pragma once
// Bone trajectories of a timeline as CSV (for `facefarm trajectory` and the plots next
// to a job's frames): offsets from rest in face units (1 = inter-pupillary distance),
// face frame (+X subject's left, -Y out of the face, +Z up), time in seconds.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "anim/model/timeline.h"

namespace facefarm {


// Runs scripts/<name> from the source tree (FACEFARM_PLOT_SCRIPT_DIR overrides the
// folder) with Debian's /usr/bin/python3 (FACEFARM_PYTHON overrides), its output
// discarded. Returns "" on success, else why it failed (missing script, exit status).
std::string run_python_script(const std::string& name, const std::vector<std::string>& args);

// Which bones an export writes: names, or one group of Fig. 5; neither = all 21.
struct TrajectorySelection {
  std::vector<std::string> bones;  // paper names, e.g. "lip.corner.l"
  int group = 0;                   // 1..8; 0 = not used
};

// Bone indices in kBoneNames order for names, group order for a group. Throws
// InputError (field "--bones" / "--group") for an unknown name, a group outside 1..8,
// or both given.
std::vector<int> resolve_trajectory_bones(const TrajectorySelection& selection);

// CSV: header `time_s,<bone>.x,<bone>.y,<bone>.z,...`, one row per sample.
// samples = 0: one row per frame at timeline.fps(), frame f at f / fps, f = 0 ..
// floor(duration * fps); samples >= 2: that many evenly spaced times over
// [0, duration] including both ends. Throws InputError for samples == 1 or < 0.
void write_trajectory_csv(const anim::Timeline& timeline, const TrajectorySelection& selection,
                          std::ostream& out, int samples = 0);
// The same into a file, written atomically (temporary file, then rename).
void write_trajectory_csv(const anim::Timeline& timeline, const TrajectorySelection& selection,
                          const std::filesystem::path& file, int samples = 0);

// Per-segment table, one row per selected bone coordinate of each segment:
// segment,kind,from,to,timing_from,start_s,duration_s,alpha,bone,coordinate,region,
// side,start,t_d,t_s,u   (start and u in face units; t_d, t_s normalised).
void write_segment_table_csv(const anim::Timeline& timeline, const TrajectorySelection& selection,
                             std::ostream& out);
void write_segment_table_csv(const anim::Timeline& timeline, const TrajectorySelection& selection,
                             const std::filesystem::path& file);

// For a render job's output folder: writes <dir>/trajectory.csv and
// <dir>/trajectory_segments.csv (all bones, one row per frame) and runs
// scripts/plot_trajectories.py to draw <dir>/trajectory.png and .pdf. The CSVs are
// required (throws std::runtime_error if they cannot be written); the plot is not:
// if python3/matplotlib are missing, `warning` says so and the PNG/PDF are absent.
struct TrajectoryExportResult {
  std::vector<std::filesystem::path> files;  // everything written
  std::string warning;                       // empty when the plots were drawn
};
TrajectoryExportResult export_job_trajectories(const anim::Timeline& timeline,
                                               const std::filesystem::path& dir,
                                               const std::string& title);

}  // namespace facefarm
