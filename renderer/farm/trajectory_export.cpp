#include "renderer/farm/trajectory_export.h"

#include "renderer/farm/frame_range.h"
#include "renderer/farm/subprocess.h"
#include "anim/core/atomic_file.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "anim/model/bones.h"
#include "anim/model/emotions.h"

namespace facefarm {

std::vector<int> resolve_trajectory_bones(const TrajectorySelection& sel) {
  if (!sel.bones.empty() && sel.group != 0)
    throw InputError({}, "--group", "give either --bones or --group, not both");
  std::vector<int> out;
  if (sel.group != 0) {
    if (sel.group < 1 || sel.group > anim::kGroupCount)
      throw InputError({}, "--group", fmt::format("expected a group number 1..8 (Fig. 5), got {}", sel.group));
    return anim::group_bones(sel.group - 1);
  }
  if (sel.bones.empty()) {
    for (int b = 0; b < anim::kBoneCount; ++b) out.push_back(b);
    return out;
  }
  for (const auto& name : sel.bones) {
    auto b = anim::bone_index(name);
    if (!b)
      throw InputError({}, "--bones",
                       fmt::format("unknown bone \"{}\"; expected the paper's names, e.g. lip.corner.l", name));
    out.push_back(*b);
  }
  return out;
}

namespace {

std::vector<double> sample_times(const anim::Timeline& tl, int samples) {
  const double d = tl.duration_seconds();
  std::vector<double> t;
  if (samples < 0 || samples == 1)
    throw InputError({}, "--samples", fmt::format("expected 0 (one per frame) or >= 2 samples, got {}", samples));
  if (samples >= 2) {
    for (int i = 0; i < samples; ++i) t.push_back(d * i / (samples - 1));
  } else {
    // One row per frame of the render: frame f at f / fps.
    const long frames = last_timeline_frame(d, tl.fps());
    for (long f = 0; f <= frames; ++f) t.push_back(static_cast<double>(f) / tl.fps());
  }
  return t;
}

}  // namespace

void write_trajectory_csv(const anim::Timeline& tl, const TrajectorySelection& sel, std::ostream& out,
                          int samples) {
  const std::vector<int> bones = resolve_trajectory_bones(sel);
  const std::vector<double> times = sample_times(tl, samples);
  out << "time_s";
  for (int b : bones)
    for (char c : anim::kCoordinateNames) out << ',' << anim::kBoneNames[b] << '.' << c;
  out << '\n';
  for (double t : times) {
    const anim::BonePose pose = tl.pose_at(t);
    out << fmt::format("{:.9g}", t);
    for (int b : bones)
      for (int k = 0; k < 3; ++k) out << fmt::format(",{:.9g}", pose.offset[b][k]);
    out << '\n';
  }
}

void write_trajectory_csv(const anim::Timeline& tl, const TrajectorySelection& sel,
                          const std::filesystem::path& file, int samples) {
  resolve_trajectory_bones(sel);  // bad selections fail before any file is touched
  write_file_atomically(file, [&](std::ostream& o) { write_trajectory_csv(tl, sel, o, samples); });
}

void write_segment_table_csv(const anim::Timeline& tl, const TrajectorySelection& sel, std::ostream& out) {
  const std::vector<int> bones = resolve_trajectory_bones(sel);
  out << "segment,kind,from,to,timing_from,start_s,duration_s,alpha,bone,coordinate,region,side,start,t_d,t_s,u\n";
  const auto& segs = tl.segments();
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const anim::SegmentMotion& s = segs[i];
    for (int b : bones)
      for (int k = 0; k < 3; ++k) {
        const anim::CoordinateMotion& c = s.coord[b][k];
        const int side = anim::bone_side(b);
        // Labels of blends contain '*' and '+', never commas or quotes.
        out << fmt::format("{},{},{},{},{},{:.9g},{:.9g},{:.9g},{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g}\n", i,
                           s.kind, s.from_state, s.to_state, s.timing_from, s.start_s, s.duration_s, s.alpha,
                           anim::kBoneNames[b], anim::kCoordinateNames[k],
                           anim::region_name(anim::bone_region(b)),
                           side > 0 ? "left" : side < 0 ? "right" : "midline", c.start, c.p.t_d, c.p.t_s,
                           c.p.u);
      }
  }
}

void write_segment_table_csv(const anim::Timeline& tl, const TrajectorySelection& sel,
                             const std::filesystem::path& file) {
  resolve_trajectory_bones(sel);
  write_file_atomically(file, [&](std::ostream& o) { write_segment_table_csv(tl, sel, o); });
}

std::string run_python_script(const std::string& name, const std::vector<std::string>& args) {
  // Scripts live with the sources; an absolute name is used as it is.
  std::string dir = std::string(FACEFARM_SOURCE_DIR) + "/scripts";
  if (const char* env = std::getenv("FACEFARM_PLOT_SCRIPT_DIR")) dir = env;
  const std::string script = std::filesystem::path(name).is_absolute() ? name : dir + "/" + name;
  if (!std::filesystem::exists(script)) return script + " not found";
  const std::string python = python_interpreter();
  const auto exe = find_program(python);
  if (!exe) return python + " not found";
  // No shell: names with spaces or quotes pass as they are; the output is discarded.
  if (run_process(python_script_argv(*exe, script, args), "/dev/null") != 0)
    return "`" + python + " " + script + "` failed (is python3-matplotlib installed?)";
  return "";
}

TrajectoryExportResult export_job_trajectories(const anim::Timeline& tl, const std::filesystem::path& dir,
                                               const std::string& title) {
  TrajectoryExportResult r;
  const auto csv = dir / "trajectory.csv";
  const auto seg = dir / "trajectory_segments.csv";
  write_trajectory_csv(tl, {}, csv);
  write_segment_table_csv(tl, {}, seg);
  r.files = {csv, seg};
  const auto prefix = dir / "trajectory";
  // FACEFARM_PLOT_SCRIPT names the trajectory script itself (older key, kept).
  std::string script = "plot_trajectories.py";
  if (const char* env = std::getenv("FACEFARM_PLOT_SCRIPT")) script = env;
  const std::string failed = run_python_script(
      script, {csv.string(), "--segments", seg.string(), "--out", prefix.string(), "--title", title});
  if (!failed.empty()) {
    r.warning = "trajectory plots skipped: " + failed + "; the CSVs are written";
    return r;
  }
  r.files.push_back(prefix.string() + ".png");
  r.files.push_back(prefix.string() + ".pdf");
  return r;
}

}  // namespace facefarm
