// facefarm landmarks: the detector's JSON lines are read (and bad ones rejected), a
// built-in head is refused with one line, and on the ICT head (skipped when absent) a
// stand-in detector that reports every landmark at the image centre back-projects onto
// the head's midline through the P AOV. (The real detector's accuracy on ICT is
// measured in docs/fitting.md: it needs the npm cache and ~40 s.)
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "renderer/farm/landmark_finder.h"
#include "tests/support/scratch_dir.h"

namespace facefarm {
namespace {

namespace fs = std::filesystem;

class LandmarkFinder : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = facefarm::test::fresh_scratch_dir("lm");
  }
  void TearDown() override {
    unsetenv("FACEFARM_FACE_DETECTOR");
    fs::remove_all(dir_);
  }
  // A stand-in detector printing `line` (with FILE replaced by each argument).
  void fake_detector(const std::string& body) {
    const fs::path p = dir_ / "detect";
    std::ofstream(p) << "#!/bin/sh\n" << body;
    chmod(p.c_str(), 0755);
    setenv("FACEFARM_FACE_DETECTOR", p.c_str(), 1);
  }
  static std::string centre_face(int size) {
    std::string lm;
    for (int i = 0; i < 68; ++i) lm += fmt::format("{}[{},{}]", i ? "," : "", size / 2.0, size / 2.0);
    return fmt::format(R"(for f in "$@"; do echo '{{"file":"'$f'","width":{0},"height":{0},"face":{{"score":0.9,"box":[0,0,{0},{0}],"landmarks":[{1}],"expressions":{{}}}}}}'; done
)", size, lm);
  }
  fs::path dir_;
};

TEST_F(LandmarkFinder, ReadsTheDetectorsJsonLines) {
  // One line per image: the first with a face, the second without.
  fake_detector("set -- \"$1\"\n" + centre_face(64) + "echo '{\"file\":\"b\",\"width\":64,\"height\":64,\"face\":null}'\n");
  const auto faces = detect_faces({"a.png", "b.png"});
  ASSERT_EQ(faces.size(), 2u);
  EXPECT_EQ(faces[0].file, "a.png");
  EXPECT_TRUE(faces[0].found);
  EXPECT_DOUBLE_EQ(faces[0].score, 0.9);
  EXPECT_DOUBLE_EQ(faces[0].landmarks[67][1], 32);
  EXPECT_FALSE(faces[1].found);
  EXPECT_THROW(detect_faces({"a.png", "b.png", "c.png"}), std::runtime_error);  // 2 lines for 3 images
  fake_detector("echo 'not json'\n");
  EXPECT_THROW(detect_faces({"a.png"}), std::runtime_error);
  fake_detector("exit 3\n");
  EXPECT_THROW(detect_faces({"a.png"}), std::runtime_error);
}

TEST_F(LandmarkFinder, BuiltinHeadIsRefusedWithOneLine) {
  std::ofstream(dir_ / "s.toml") << "[face]\nsource = \"builtin\"\n";
  const std::string cmd = fmt::format("'{}' landmarks '{}' --out '{}' 2> '{}'", FACEFARM_BINARY, (dir_ / "s.toml").string(),
                                      (dir_ / "l.toml").string(), (dir_ / "err").string());
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::stringstream err;
  err << std::ifstream(dir_ / "err").rdbuf();
  EXPECT_NE(err.str().find("face.source: facefarm landmarks finds the landmarks of an imported head"), std::string::npos)
      << err.str();
  EXPECT_FALSE(fs::exists(dir_ / "l.toml"));
}

TEST_F(LandmarkFinder, CentreDetectionsBackProjectOntoTheMidline) {
  const fs::path ict = fs::path(FACEFARM_SHARED_DIR) / "assets/ict-facekit/generic_neutral_mesh.obj";
  if (!fs::exists(ict)) GTEST_SKIP() << "ICT-FaceKit head not found at " << ict;
  fake_detector(centre_face(64));
  LandmarkFinderOptions o;
  o.scene = std::string(FACEFARM_SOURCE_DIR) + "/scenes/ict.toml";
  o.out = (dir_ / "found.toml").string();
  o.resolution = 64;
  o.spp = 1;
  std::ostringstream log;
  run_landmark_finder(o, log);
  const toml::table t = toml::parse_file(o.out);
  const toml::table* lm = t["landmarks"].as_table();
  ASSERT_NE(lm, nullptr);
  EXPECT_EQ(lm->size(), 21u);
  // Every bone is the same surface point: the front view's central ray hits the nose
  // on the midline (x = 0 cm), the ±30° views hit either side; the median is central.
  std::ifstream in(o.out);
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    const auto p = line.find("file units: [");
    if (p == std::string::npos) continue;
    ++rows;
    EXPECT_LT(std::abs(std::stod(line.substr(p + 13))), 1.0) << line;
  }
  EXPECT_EQ(rows, 21);
  EXPECT_NE(log.str().find("distance to the scene's landmarks"), std::string::npos);
}

}  // namespace
}  // namespace facefarm
