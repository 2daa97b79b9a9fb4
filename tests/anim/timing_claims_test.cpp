// The paper's qualitative timing claims, checked per emotion on the tables and
// trajectories *as exported* (write_segment_table_csv / write_trajectory_csv) from
// the product's scenes/emotions/<emotion>.toml (neutral -> emotion -> hold -> neutral):
// - the eye region initiates fear, surprise and disgust; the mouth joy, sadness, anger;
// - the depth coordinate Y reaches its target before X and Z of the same bone;
// - disgust is asymmetric (right side larger t_s, saturating earlier); the other five
//   are symmetric.
// Set FACEFARM_TRAJECTORY_DIR to keep the CSVs (scripts/plot_trajectories.py reads them).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "anim/model/timeline.h"
#include "renderer/farm/trajectory_export.h"
#include "renderer/scene/scene_parser.h"

namespace facefarm {
namespace {

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

Csv parse_csv(const std::string& text) {
  Csv csv;
  std::stringstream ss(text);
  std::string line;
  std::getline(ss, line);
  csv.header = split(line);
  while (std::getline(ss, line))
    if (!line.empty()) csv.rows.push_back(split(line));
  return csv;
}

struct Coord {
  double t_d, t_s, u;
  std::string region, side;
};

// The neutral -> emotion segment (segment 0) of the exported table, by "bone.c".
std::map<std::string, Coord> onset_table(const Csv& seg) {
  std::map<std::string, Coord> out;
  const int s = seg.column("segment"), b = seg.column("bone"), c = seg.column("coordinate"),
            td = seg.column("t_d"), ts = seg.column("t_s"), u = seg.column("u"), r = seg.column("region"),
            side = seg.column("side");
  for (const auto& row : seg.rows)
    if (row[s] == "0")
      out[row[b] + "." + row[c]] = {std::stod(row[td]), std::stod(row[ts]), std::stod(row[u]), row[r], row[side]};
  return out;
}

struct Exported {
  std::map<std::string, Coord> table;
  Csv segments, trajectory;
};

const std::vector<std::string> kSix = {"joy", "sadness", "surprise", "fear", "anger", "disgust"};

Exported export_emotion(const std::string& emotion) {
  const auto file = std::filesystem::path(FACEFARM_SOURCE_DIR) / "scenes/emotions" / (emotion + ".toml");
  const SceneSpec scene = load_scene(file);
  const anim::Timeline tl(scene.animation);
  std::ostringstream seg, traj;
  write_segment_table_csv(tl, {}, seg);
  write_trajectory_csv(tl, {}, traj, 2501);  // 1 ms steps over the 2.5 s scene
  // The file variants (atomic writes) into a kept or a temporary folder.
  const char* keep = std::getenv("FACEFARM_TRAJECTORY_DIR");
  const auto dir = keep ? std::filesystem::path(keep)
                        : std::filesystem::temp_directory_path() /
                              ("facefarm_timing_claims_" + std::to_string(::getpid()));
  write_trajectory_csv(tl, {}, dir / (emotion + ".csv"));
  write_segment_table_csv(tl, {}, dir / (emotion + "_segments.csv"));
  if (keep) write_trajectory_csv(tl, {}, dir / (emotion + "_fine.csv"), 1001);  // smooth curves for figures
  std::ifstream in(dir / (emotion + ".csv"));
  std::stringstream frames;
  frames << in.rdbuf();
  // One row per frame at 24 fps: frames 0..60 of the 2.5 s scene, plus the header.
  const std::string text = frames.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 62) << emotion;
  Exported e;
  e.segments = parse_csv(seg.str());
  e.trajectory = parse_csv(traj.str());
  e.table = onset_table(e.segments);
  return e;
}

std::string fmt_family_name(std::size_t i) { return "fig4_" + std::to_string(i) + ".csv"; }

// p(s) at normalised time t for the given timing (the value q̂ / u).
double hermite_at(double t, const anim::TrajectoryParams& p) { return anim::q_hat(t, p.t_d, p.t_s, 1.0); }

bool moving(const Coord& c) { return std::abs(c.u) > 1e-12; }

// Time of the first sample where column `col` leaves 0, and of the first where it has
// reached its onset target `u` (within the first second, segment 0).
std::pair<double, double> onset_and_saturation(const Csv& traj, const std::string& col, double u) {
  const int t = traj.column("time_s"), c = traj.column(col);
  double onset = -1, saturated = -1;
  for (const auto& row : traj.rows) {
    const double time = std::stod(row[t]);
    if (time > 1.0 + 1e-9) break;
    const double v = std::stod(row[c]);
    if (onset < 0 && std::abs(v) > 1e-9) onset = time;
    if (saturated < 0 && std::abs(v - u) < 1e-9 * std::max(1.0, std::abs(u))) saturated = time;
  }
  return {onset, saturated};
}

TEST(TimingClaims, TheInitiatingRegionStartsFirst) {
  const std::map<std::string, std::string> leader = {{"fear", "eyes"}, {"surprise", "eyes"}, {"disgust", "eyes"},
                                                     {"joy", "mouth"}, {"sadness", "mouth"}, {"anger", "mouth"}};
  for (const auto& emotion : kSix) {
    const Exported e = export_emotion(emotion);
    double lead_max = -1, other_min = 2, lead_onset = 2, other_onset = 2;
    int lead_n = 0, other_n = 0;
    for (const auto& [name, c] : e.table) {
      if (!moving(c)) continue;
      const double onset = onset_and_saturation(e.trajectory, name, c.u).first;
      if (c.region == leader.at(emotion)) {
        lead_max = std::max(lead_max, c.t_d);
        lead_onset = std::min(lead_onset, onset);
        ++lead_n;
      } else {
        other_min = std::min(other_min, c.t_d);
        other_onset = std::min(other_onset, onset);
        ++other_n;
      }
    }
    ASSERT_GT(lead_n, 0) << emotion;
    ASSERT_GT(other_n, 0) << emotion;
    // Every moving coordinate of the leading region is delayed less than any other.
    EXPECT_LT(lead_max, other_min) << emotion;
    // And in the sampled trajectory the leading region leaves rest first.
    EXPECT_LT(lead_onset, other_onset) << emotion;
  }
}

TEST(TimingClaims, DepthSaturatesFirst) {
  for (const auto& emotion : kSix) {
    const Exported e = export_emotion(emotion);
    int checked = 0;
    for (const auto name : anim::kBoneNames) {
      const std::string b(name);
      const Coord& y = e.table.at(b + ".y");
      if (!moving(y)) continue;
      const double y_sat = onset_and_saturation(e.trajectory, b + ".y", y.u).second;
      for (const char* c : {".x", ".z"}) {
        const Coord& o = e.table.at(b + c);
        if (!moving(o)) continue;
        // Saturation starts at 1 - t_s: Y's comes earlier than X's and Z's.
        EXPECT_LT(1 - y.t_s, 1 - o.t_s) << emotion << " " << b << c;
        EXPECT_LT(y_sat, onset_and_saturation(e.trajectory, b + c, o.u).second) << emotion << " " << b << c;
        ++checked;
      }
    }
    EXPECT_GT(checked, 3) << emotion;
  }
}

TEST(TimingClaims, DisgustIsAsymmetricTheOthersSymmetric) {
  for (const auto& emotion : kSix) {
    const Exported e = export_emotion(emotion);
    int pairs = 0;
    for (int b = 0; b < anim::kBoneCount; ++b) {
      if (anim::bone_side(b) != 1) continue;
      const std::string l(anim::kBoneNames[b]), r(anim::kBoneNames[anim::mirror_bone(b)]);
      for (const char* c : {".x", ".y", ".z"}) {
        const Coord& cl = e.table.at(l + c);
        const Coord& cr = e.table.at(r + c);
        if (!moving(cl)) continue;
        EXPECT_DOUBLE_EQ(cl.u, std::string(c) == ".x" ? -cr.u : cr.u);  // displacements mirror
        if (emotion == "disgust" && std::string(c) != ".y") {
          EXPECT_GT(cr.t_s, cl.t_s) << l << c;  // the right side saturates earlier
        } else if (emotion != "disgust") {
          EXPECT_DOUBLE_EQ(cr.t_s, cl.t_s) << emotion << " " << l << c;
        }
        ++pairs;
      }
    }
    EXPECT_GT(pairs, 3) << emotion;
    if (emotion == "disgust") {
      // Fig. 7: lip.corner.z and upperlid.z, right side reaching its target first.
      for (const std::string b : {"lip.corner", "upperlid"}) {
        const double sat_r = onset_and_saturation(e.trajectory, b + ".r.z", e.table.at(b + ".r.z").u).second;
        const double sat_l = onset_and_saturation(e.trajectory, b + ".l.z", e.table.at(b + ".l.z").u).second;
        EXPECT_LT(sat_r, sat_l) << b;
        EXPECT_NEAR(sat_r, 1.0 - 0.25, 1.5e-3) << b;  // t_s right 0.25, 1 ms sampling
        EXPECT_NEAR(sat_l, 1.0 - 0.10, 1.5e-3) << b;  // t_s left 0.10
      }
    }
  }
}

TEST(TimingClaims, ReturnToNeutralUsesTheEmotionsTiming) {
  for (const auto& emotion : kSix) {
    const Exported e = export_emotion(emotion);
    const int s = e.segments.column("segment"), tf = e.segments.column("timing_from"),
              to = e.segments.column("to");
    for (const auto& row : e.segments.rows) {
      if (row[s] == "2") {
        EXPECT_EQ(row[to], "neutral");
        EXPECT_EQ(row[tf], emotion);
      }
    }
  }
}

TEST(TrajectoryExport, SelectionAndErrors) {
  anim::AnimationSpec a;
  a.fps = 10;
  anim::SegmentSpec s;
  s.target.push_back({"joy", "", 1.0});
  s.duration_s = 1.0;
  a.timeline.push_back(s);
  const anim::Timeline tl(a);
  std::ostringstream out;
  write_trajectory_csv(tl, {{}, 3}, out);
  const Csv csv = parse_csv(out.str());
  EXPECT_EQ(csv.header, (std::vector<std::string>{"time_s", "lip.corner.l.x", "lip.corner.l.y", "lip.corner.l.z",
                                                  "cheek2.l.x", "cheek2.l.y", "cheek2.l.z"}));
  ASSERT_EQ(csv.rows.size(), 11u);  // frames 0..10 at 10 fps
  EXPECT_EQ(csv.rows[3][0], "0.3");
  // Frame 10 (t = 1 s) is at joy's target (6C 12E 25C 26A):
  // lip.corner.l.z = 0.6*0.0087 + 1.0*0.1661 - 0.6*0.005 - 0.2*0.0728.
  EXPECT_DOUBLE_EQ(std::stod(csv.rows[10][3]), 0.15376);
  std::ostringstream few;
  write_trajectory_csv(tl, {{"jaw", "lip.bottom"}, 0}, few, 5);
  const Csv f = parse_csv(few.str());
  EXPECT_EQ(f.header.size(), 7u);
  EXPECT_EQ(f.rows.size(), 5u);
  EXPECT_EQ(f.rows[2][0], "0.5");
  const auto err = [&](TrajectorySelection sel, int n) -> std::string {
    try {
      std::ostringstream o;
      write_trajectory_csv(tl, sel, o, n);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(err({{"lip.corner"}, 0}, 0), "--bones: unknown bone \"lip.corner\"; expected the paper's names, e.g. lip.corner.l");
  EXPECT_EQ(err({{}, 9}, 0), "--group: expected a group number 1..8 (Fig. 5), got 9");
  EXPECT_EQ(err({{"jaw"}, 2}, 0), "--group: give either --bones or --group, not both");
  EXPECT_EQ(err({}, 1), "--samples: expected 0 (one per frame) or >= 2 samples, got 1");
}

// A job's output folder gets the CSVs and (with python3-matplotlib) the plots.
TEST(TrajectoryExport, JobFolderGetsCsvAndPlots) {
  const SceneSpec scene = load_scene(std::filesystem::path(FACEFARM_SOURCE_DIR) / "scenes/emotions/joy.toml");
  const anim::Timeline tl(scene.animation);
  const auto dir = std::filesystem::temp_directory_path() / ("facefarm_job_trajectories_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const TrajectoryExportResult r = export_job_trajectories(tl, dir, "joy");
  EXPECT_TRUE(std::filesystem::exists(dir / "trajectory.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "trajectory_segments.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "trajectory.csv.tmp"));
  if (!r.warning.empty()) GTEST_SKIP() << r.warning;
  ASSERT_EQ(r.files.size(), 4u);
  EXPECT_GT(std::filesystem::file_size(dir / "trajectory.png"), 10000u);
  EXPECT_GT(std::filesystem::file_size(dir / "trajectory.pdf"), 5000u);
}

// Fig. 4 of the paper: one coordinate (joy, cheek2.l x) for different t_d, t_s, u set
// by segment overrides; each reaches its u at normalised time 1 - t_s and leaves 0 at t_d.
TEST(TrajectoryExport, FigureFourFamily) {
  const std::vector<anim::TrajectoryParams> family = {
      {0.0, 0.0, 0.05}, {0.2, 0.1, 0.05}, {0.1, 0.4, 0.05}, {0.3, 0.3, 0.03}};
  const char* keep = std::getenv("FACEFARM_TRAJECTORY_DIR");
  for (std::size_t i = 0; i < family.size(); ++i) {
    const auto& f = family[i];
    anim::AnimationSpec a;
    anim::SegmentSpec s;
    s.target.push_back({"joy", "", 1.0});
    anim::TimingOverrideSpec o;
    o.scope = "bone";
    o.name = "cheek2.l";
    o.coordinate = "x";
    o.t_d = f.t_d;
    o.t_s = f.t_s;
    o.u = f.u;
    s.overrides.push_back(o);
    a.timeline.push_back(s);
    const anim::Timeline tl(a);
    std::ostringstream out;
    write_trajectory_csv(tl, {{"cheek2.l"}, 0}, out, 1001);
    if (keep) write_trajectory_csv(tl, {{"cheek2.l"}, 0}, std::filesystem::path(keep) / fmt_family_name(i), 1001);
    const Csv csv = parse_csv(out.str());
    const auto [onset, saturated] = onset_and_saturation(csv, "cheek2.l.x", f.u);
    EXPECT_NEAR(onset, f.t_d + 1e-3, 1e-9) << i;  // first 1 ms sample after t_d
    EXPECT_NEAR(saturated, 1.0 - f.t_s, 1e-9) << i;
    EXPECT_NEAR(std::stod(csv.rows[500][1]), f.u * hermite_at(0.5, f), 1e-9) << i;
  }
}

}  // namespace
}  // namespace facefarm
