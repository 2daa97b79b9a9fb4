// `facefarm fit` end to end: a synthetic OpenFace CSV (written here from a known motion,
// with failed, low-confidence and NaN rows) -> emotion table -> a scene that uses it ->
// `facefarm trajectory` and a tiny render, whose exported trajectories match the fit;
// and bad files rejected with one line naming file:line:column, exit 2, nothing written.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "anim/fit/tracks.h"
#include "fit_test_util.h"
#include "tests/support/scratch_dir.h"

namespace facefarm::fit {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

class FitCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = facefarm::test::fresh_scratch_dir("fit");
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun run(const std::string& args) {
    const std::string cmd = fmt::format("cd '{}' && '{}' {} > out.txt 2> err.txt", dir_.string(), FACEFARM_BINARY, args);
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir_ / "out.txt"), slurp(dir_ / "err.txt")};
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  fs::path dir_;
};

// An OpenFace 2.x FeatureExtraction CSV of `track` (columns as OpenFace writes them,
// ", "-separated header), plus one failed, one low-confidence and one NaN row.
std::string openface_csv(const LandmarkTrack& track) {
  std::ostringstream s;
  s << "frame, face_id, timestamp, confidence, success, gaze_0_x, pose_Tx";
  for (const char* axis : {"x", "y", "X", "Y", "Z"})
    for (int i = 0; i < kLandmarkCount; ++i) s << ", " << axis << "_" << i;
  s << ", AU01_r\n";
  auto row = [&](int frame, double t, double conf, int ok, const std::array<Vec3, kLandmarkCount>& p, bool nan) {
    s << fmt::format("{}, 0, {:.3f}, {:.2f}, {}, 0.01, 12.5", frame, t, conf, ok);
    for (int i = 0; i < kLandmarkCount; ++i) s << fmt::format(", {:.3f}", 320 + 500 * p[i].x / p[i].z);
    for (int i = 0; i < kLandmarkCount; ++i) s << fmt::format(", {:.3f}", 240 + 500 * p[i].y / p[i].z);
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < kLandmarkCount; ++i)
        s << ((nan && i == 5 && k == 1) ? std::string(", nan") : fmt::format(", {:.4f}", p[i][k]));
    s << ", 0.5\n";
  };
  int frame = 1;
  for (std::size_t f = 0; f < track.time_s.size(); ++f) {
    row(frame++, track.time_s[f], 0.98, 1, track.points[f], false);
    if (f == 5) row(frame++, track.time_s[f] + 0.001, 0.0, 0, track.points[f], false);
    if (f == 9) row(frame++, track.time_s[f] + 0.001, 0.3, 1, track.points[f], false);
    if (f == 20) row(frame++, track.time_s[f] + 0.001, 0.97, 1, track.points[f], true);
  }
  return s.str();
}

// CSV -> column name -> values.
std::map<std::string, std::vector<double>> read_columns(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  std::map<std::string, std::vector<double>> out;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string c;
    for (std::size_t i = 0; i < names.size() && std::getline(ls, c, ','); ++i)
      out[names[i]].push_back(c.empty() ? 0.0 : std::strtod(c.c_str(), nullptr));
  }
  return out;
}

TEST_F(FitCli, OpenFaceToEmotionTableToRenderedTrajectory) {
  // Known motion: 0.4 s neutral, 1 s onset, 0.4 s apex at 30 fps, head turning ±5°,
  // 0.02 mm noise. Fitting with the segment given, then rendering the fitted emotion
  // for 1 s at 30 fps must export (a) exactly the fitted q̂ (to the table's 6 digits)
  // and (b) the true motion within 0.004 face units (0.25 mm) on every non-cheek bone.
  test::Params truth = test::random_params(41);
  test::Recording rec;
  rec.noise_mm = 0.02;
  rec.head_deg = 5;
  rec.head_mm = 10;
  write("rec.csv", openface_csv(test::synthesise_landmarks(truth, rec)));
  const CliRun fit = run("fit rec.csv --emotion smile --segment 0.4,1.4 --out smile.toml --report report.csv --plot fit.png");
  ASSERT_EQ(fit.code, 0) << fit.err;
  EXPECT_NE(fit.out.find("3 dropped: success=0 1, low confidence 1, NaN 1"), std::string::npos) << fit.out;
  EXPECT_TRUE(fs::exists(dir_ / "fit.png"));
  EXPECT_TRUE(fs::exists(dir_ / "fit.pdf"));

  write("scene.toml", R"([face]
subdivision_level = 1
[animation]
fps = 30
emotions_table = "smile.toml"
[[animation.timeline]]
to = "smile"
duration = 1.0
[render]
resolution = [16, 16]
spp = 1
[output]
shot = "smile"
)");
  const CliRun traj = run("trajectory scene.toml --csv traj.csv");
  ASSERT_EQ(traj.code, 0) << traj.err;
  const auto exported = read_columns(dir_ / "traj.csv");
  const auto report = read_columns(dir_ / "report.csv");
  ASSERT_EQ(exported.at("time_s").size(), 31u);
  double to_fit = 0, to_truth = 0;
  for (int b = 0; b < anim::kBoneCount; ++b)
    for (int k = 0; k < 3; ++k) {
      const int row = b * 3 + k;
      const anim::TrajectoryParams p{report.at("t_d")[row], report.at("t_s")[row], report.at("u")[row]};
      const std::string col = fmt::format("{}.{}", anim::kBoneNames[b], "xyz"[k]);
      const bool moving = report.at("moving")[row] == 1;
      for (std::size_t i = 0; i < exported.at("time_s").size(); ++i) {
        const double t = exported.at("time_s")[i];
        const double v = exported.at(col)[i];
        if (moving) to_fit = std::max(to_fit, std::abs(v - anim::q_hat(t, p)));
        if (!test::is_cheek(b)) to_truth = std::max(to_truth, std::abs(v - test::expected_offsets(truth, t)[b][k]));
      }
    }
  EXPECT_LT(to_fit, 2e-6);
  EXPECT_LT(to_truth, 0.004);

  // A rendered sequence of the fitted emotion writes the same trajectory next to its frames.
  const CliRun render = run("render scene.toml --frames 30 --out out");
  ASSERT_EQ(render.code, 0) << render.err;
  EXPECT_TRUE(fs::exists(dir_ / "out/smile/frame.0030.exr"));
  EXPECT_EQ(slurp(dir_ / "out/smile/trajectory.csv"), slurp(dir_ / "traj.csv"));
}

TEST_F(FitCli, GroupFitReportsHowMuchWorse) {
  write("rec.csv", openface_csv(test::synthesise_landmarks(test::random_params(42), {})));
  const CliRun r = run("fit rec.csv --emotion e --per group --segment 0.4,1.4 --out e.toml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("per bone: RMSE"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("group fit RMSE x"), std::string::npos) << r.out;
}

TEST_F(FitCli, BadFilesGiveOneLineWithLineAndColumnAndWriteNothing) {
  const std::string good = openface_csv(test::synthesise_landmarks(test::random_params(43), {}));
  // Row 3 (line 4): its 200th field replaced by a word.
  std::istringstream in(good);
  std::string line, text;
  int n = 0;
  std::size_t col = 0;
  while (std::getline(in, line)) {
    if (++n == 4) {
      std::size_t pos = 0;
      for (int i = 0; i < 199; ++i) pos = line.find(',', pos) + 1;
      const std::size_t end = line.find(',', pos);
      line = line.substr(0, pos) + " oops" + line.substr(end);
      col = pos + 2;  // after the blank
    }
    text += line + "\n";
  }
  write("bad.csv", text);
  CliRun r = run("fit bad.csv --emotion e --out e.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, fmt::format("facefarm: error: bad.csv:4:{}: X_56: expected a number, got \"oops\"\n", col));
  EXPECT_FALSE(fs::exists(dir_ / "e.toml"));

  write("bones.csv", "time,bone,x,y,z\n0,lip.corner.l,0,0,0\n0,nose,0,0,0\n");
  r = run("fit bones.csv --emotion e --out e.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "facefarm: error: bones.csv:3:3: bone: expected one of the 21 bone names (e.g. lip.corner.l), got \"nose\"\n");

  write("short.csv", "time_s,jaw.z\n0,0\n0.1\n");
  r = run("fit short.csv --emotion e --out e.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "facefarm: error: short.csv:3:4: row: expected 2 comma-separated fields as in the header, got 1\n");

  write("flat.csv", "time_s,jaw.z\n0,0\n0.1,0\n0.2,0\n0.3,0\n0.4,0\n0.5,0\n0.6,0\n");
  r = run("fit flat.csv --emotion e --out e.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("flat.csv: no movement found"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);

  r = run("fit flat.csv --emotion e --per face --out e.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "facefarm: error: --per: expected bone or group, got \"face\"\n");
  EXPECT_FALSE(fs::exists(dir_ / "e.toml"));
}

}  // namespace
}  // namespace facefarm::fit
