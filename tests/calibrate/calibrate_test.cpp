// `facefarm calibrate`: known displacements of a synthetic head are recovered exactly
// (OBJ shapes and glTF morph targets, vertex and surface-point sites, weights, mirror
// symmetrisation); bad shapes, mappings and topologies are located input errors with
// exit code 2 and nothing written; the shipped AU table is what calibrate measures from
// the ICT-FaceKit scans.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "anim/calibrate/calibrate.h"
#include "anim/head/head_builder.h"
#include "anim/import/mesh_io.h"
#include "anim/model/bones.h"
#include "anim/model/emotions.h"
#include "anim/model/facs.h"
#include "anim/rig/face_pipeline.h"
#include "anim/rig/rig.h"
#include "anim/rig/skinning.h"
#include "tests/rig/rig_test_util.h"
#include "tests/support/scratch_dir.h"

namespace {

namespace fs = std::filesystem;
namespace fa = facefarm::anim;
using facefarm::InputError;
using facefarm::Vec3;

// A flat 11 x 11 grid of 1 cm quads at z = 10 cm (file: cm, +Y up, +Z out of the face),
// vertex j * 11 + i at (i - 5, j - 5); the landmarks sit on grid vertices (cm).
constexpr int kN = 11;
int grid_vertex(int x, int y) { return (y + 5) * kN + (x + 5); }
const std::map<std::string, std::pair<int, int>> kSites = {
    {"brow.inner.l", {1, 4}},  {"brow.inner.r", {-1, 4}}, {"brow.outer.l", {4, 4}},  {"brow.outer.r", {-4, 4}},
    {"upperlid.l", {3, 2}},    {"upperlid.r", {-3, 2}},   {"lowerlid.l", {3, 1}},    {"lowerlid.r", {-3, 1}},
    {"cheek1.l", {3, 0}},      {"cheek1.r", {-3, 0}},     {"cheek2.l", {3, -2}},     {"cheek2.r", {-3, -2}},
    {"lip.corner.l", {2, -3}}, {"lip.corner.r", {-2, -3}}, {"lip.upper.l", {1, -2}}, {"lip.upper", {0, -2}},
    {"lip.upper.r", {-1, -2}}, {"lip.bottom.l", {1, -4}}, {"lip.bottom", {0, -4}},   {"lip.bottom.r", {-1, -4}}};
// The jaw is given as a position: the centre of the quad (2..3, -5..-4), on its diagonal
// (no other site is a corner of that quad).
const Vec3 kJawPosition{2.5, -4.5, 10.0};
// The face unit: the lid midpoints are 6 cm apart (no eyeballs: centres behind the lids).
constexpr double kIpdM = 0.06;

std::vector<Vec3> grid_positions() {
  std::vector<Vec3> p;
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) p.push_back({i - 5.0, j - 5.0, 10.0});
  return p;
}

std::string obj_text(const std::vector<Vec3>& p, int drop_faces = 0) {
  std::string s;
  for (const auto& v : p) s += fmt::format("v {} {} {}\n", v.x, v.y, v.z);
  int faces = 0;
  for (int j = 0; j + 1 < kN; ++j)
    for (int i = 0; i + 1 < kN; ++i) {
      if (faces++ >= (kN - 1) * (kN - 1) - drop_faces) break;
      const int a = j * kN + i + 1;
      s += fmt::format("f {} {} {} {}\n", a, a + 1, a + 1 + kN, a + kN);
    }
  return s;
}

// A shape: the grid with `moves` (vertex -> file-unit delta) applied.
std::vector<Vec3> moved(const std::map<int, Vec3>& moves) {
  auto p = grid_positions();
  for (const auto& [v, d] : moves) p[v] += d;
  return p;
}

// The face frame of this file: X = x, Y = -z (out of the face is -Y), Z = y; cm -> face units.
Vec3 face_units(const Vec3& file_cm) { return Vec3{file_cm.x, -file_cm.z, file_cm.y} * (0.01 / kIpdM); }

class Calibrate : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = facefarm::test::fresh_scratch_dir("calibrate");
    fs::create_directories(dir_ / "shapes");
    write("head.obj", obj_text(grid_positions()));
    std::string scene = "[face]\nsource = \"obj\"\nmesh = \"head.obj\"\nunits_to_metres = 0.01\nup_axis = \"y\"\n"
                        "forward_axis = \"+z\"\n[face.landmarks]\n";
    for (const auto& [bone, xy] : kSites) scene += fmt::format("\"{}\" = {}\n", bone, grid_vertex(xy.first, xy.second));
    scene += fmt::format("jaw = [{}, {}, {}]\n", kJawPosition.x, kJawPosition.y, kJawPosition.z);
    write("head.toml", scene);
    // Smile: both corners out, up and back; the right one is the mirror image of the left.
    write("shapes/smile_L.obj", obj_text(moved({{grid_vertex(2, -3), {0.8, 0.6, -0.5}}})));
    write("shapes/smile_R.obj", obj_text(moved({{grid_vertex(-2, -3), {-0.8, 0.6, -0.5}}})));
    // Chin: the four corners of the jaw's quad move together (so any surface point does).
    std::map<int, Vec3> chin;
    for (int v : {grid_vertex(2, -5), grid_vertex(3, -5), grid_vertex(2, -4), grid_vertex(3, -4)}) chin[v] = {0, 0.4, 0.3};
    write("shapes/chin.obj", obj_text(moved(chin)));
    write("map.toml",
          "[AU12]\nname = \"Lip Corner Puller\"\nsided = true\nshapes = { smile_L = 1.0, smile_R = 1.0 }\n"
          "[AU17]\nname = \"Chin Raiser\"\nsided = false\nshapes = { chin = 0.5 }\n");
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  fs::path path(const std::string& name) const { return dir_ / name; }

  fa::CalibrationOptions options() {
    std::ifstream in(path("head.toml"));
    std::stringstream ss;
    ss << in.rdbuf();
    fa::CalibrationOptions o;
    o.face = facefarm::parse_scene(ss.str(), path("head.toml").string(), dir_, {}).face;
    o.shapes = path("shapes");
    o.mapping = path("map.toml");
    return o;
  }

  // Runs the facefarm binary; returns the exit code, stderr in err_.
  int run(const std::string& args) {
    const std::string cmd = fmt::format("cd '{}' && '{}' {} >'{}' 2>'{}'", dir_.string(), FACEFARM_BINARY, args,
                                        (dir_ / "stdout").string(), (dir_ / "stderr").string());
    const int status = std::system(cmd.c_str());
    std::ifstream e(dir_ / "stderr");
    std::stringstream ss;
    ss << e.rdbuf();
    err_ = ss.str();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  // A bad input: exit 2, one line on stderr containing `located`, no table written.
  void expect_input_error(const std::string& args, const std::string& located) {
    EXPECT_EQ(run(args + " --out out.toml"), 2) << err_;
    EXPECT_NE(err_.find(located), std::string::npos) << err_;
    EXPECT_EQ(std::count(err_.begin(), err_.end(), '\n'), 1) << err_;
    EXPECT_FALSE(fs::exists(path("out.toml")));
    for (const auto& e : fs::directory_iterator(dir_))
      EXPECT_EQ(e.path().filename().string().find("out.toml"), std::string::npos) << e.path();
  }

  fs::path dir_;
  std::string err_;
};

const fa::AuMeasurement& unit(const fa::Calibration& c, int number) {
  for (const auto& u : c.units)
    if (u.number == number) return u;
  throw std::runtime_error("no AU" + std::to_string(number));
}
// A reference into a temporary calibration would dangle (ASan found one).
const fa::AuMeasurement& unit(const fa::Calibration&& c, int number) = delete;
int bone(const char* name) { return *fa::bone_index(name); }

void expect_vec(const Vec3& got, const Vec3& want, const std::string& what) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1e-12) << what << " component " << c;
}

TEST_F(Calibrate, RecoversKnownDisplacementsAtVertexAndSurfaceSites) {
  const fa::Calibration c = fa::calibrate(options());
  EXPECT_NEAR(c.reference_length_m, kIpdM, 1e-12);
  const auto& au12 = unit(c, 12);
  EXPECT_TRUE(au12.measured);
  expect_vec(au12.displacement[bone("lip.corner.l")], face_units({0.8, 0.6, -0.5}), "AU12 lip.corner.l");
  expect_vec(au12.displacement[bone("lip.corner.r")], face_units({-0.8, 0.6, -0.5}), "AU12 lip.corner.r");
  EXPECT_NEAR(au12.asymmetry, 0.0, 1e-12);  // the two shapes are mirror images
  for (int b = 0; b < facefarm::anim::kBoneCount; ++b)
    if (b != bone("lip.corner.l") && b != bone("lip.corner.r"))
      expect_vec(au12.displacement[b], {}, std::string("AU12 still bone ") + std::string(fa::kBoneNames[b]));
  // The jaw's site is a surface point inside a quad: all its corners move by (0, .4, .3),
  // at weight 0.5.
  expect_vec(unit(c, 17).displacement[bone("jaw")], face_units({0, 0.2, 0.15}), "AU17 jaw");
  expect_vec(unit(c, 17).displacement[bone("lip.bottom")], {}, "AU17 lip.bottom");
  // AUs the mapping does not measure are the base table's.
  const auto& au23 = unit(c, 23);
  EXPECT_FALSE(au23.measured);
  EXPECT_EQ(au23.displacement, fa::ActionUnitTable::builtin().find(23)->displacement);
}

TEST_F(Calibrate, SymmetrisesByDefaultAndKeepsAsymmetryOnRequest) {
  // Only the left corner moves: symmetrised, each corner gets half, mirrored.
  write("map.toml", "[AU12]\nname = \"Lip Corner Puller\"\nshapes = { smile_L = 1.0 }\n");
  auto o = options();
  const auto symmetrised = fa::calibrate(o);
  const auto& sym = unit(symmetrised, 12);
  expect_vec(sym.displacement[bone("lip.corner.l")], face_units({0.4, 0.3, -0.25}), "symmetrised left");
  expect_vec(sym.displacement[bone("lip.corner.r")], face_units({-0.4, 0.3, -0.25}), "symmetrised right");
  EXPECT_NEAR(sym.asymmetry, 1.0 / std::sqrt(2.0), 1e-12);  // |d - M d| / 2|d| for one-sided d
  o.symmetrize = false;
  const auto asym = fa::calibrate(o);
  expect_vec(unit(asym, 12).displacement[bone("lip.corner.l")], face_units({0.8, 0.6, -0.5}), "raw left");
  expect_vec(unit(asym, 12).displacement[bone("lip.corner.r")], {}, "raw right");
}

TEST_F(Calibrate, WrittenTableLoadsWithTheMeasuredValues) {
  ASSERT_EQ(run("calibrate head.toml --shapes shapes --map map.toml --out table.toml"), 0) << err_;
  const auto t = fa::ActionUnitTable::load(path("table.toml"));
  const Vec3 want = face_units({0.8, 0.6, -0.5});
  const Vec3 got = t.find(12)->displacement[bone("lip.corner.l")];
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 0.5e-4);  // printed to 1e-4 face units
  EXPECT_TRUE(t.find(12)->sided);
  EXPECT_FALSE(t.find(17)->sided);
  EXPECT_TRUE(t.find(26));  // kept from the built-in table
  // The report names every measured AU and its source.
  std::ifstream out(path("stdout"));
  std::stringstream ss;
  ss << out.rdbuf();
  EXPECT_NE(ss.str().find("smile_L + smile_R"), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find("0.5 x chin"), std::string::npos) << ss.str();
}

TEST_F(Calibrate, GltfMorphTargetsGiveTheSameTable) {
  // The grid as one glTF triangle mesh with the two smile shapes as morph targets.
  const auto p = grid_positions();
  std::vector<float> pos, dl(p.size() * 3, 0.f), dr(p.size() * 3, 0.f);
  for (const auto& v : p) pos.insert(pos.end(), {float(v.x), float(v.y), float(v.z)});
  const int l = grid_vertex(2, -3), r = grid_vertex(-2, -3);
  dl[3 * l] = 0.8f, dl[3 * l + 1] = 0.6f, dl[3 * l + 2] = -0.5f;
  dr[3 * r] = -0.8f, dr[3 * r + 1] = 0.6f, dr[3 * r + 2] = -0.5f;
  std::vector<std::uint32_t> idx;
  for (int j = 0; j + 1 < kN; ++j)
    for (int i = 0; i + 1 < kN; ++i) {
      const std::uint32_t a = j * kN + i;
      idx.insert(idx.end(), {a, a + 1, a + 1 + kN, a, a + 1 + kN, a + kN});
    }
  std::string bytes;
  const auto append = [&](const void* d, std::size_t n) { bytes.append(static_cast<const char*>(d), n); };
  append(pos.data(), pos.size() * 4);
  append(dl.data(), dl.size() * 4);
  append(dr.data(), dr.size() * 4);
  append(idx.data(), idx.size() * 4);
  std::ofstream(path("head.bin"), std::ios::binary) << bytes;
  const std::size_t vb = pos.size() * 4, ib = idx.size() * 4, n = p.size();
  write("head.gltf", fmt::format(R"({{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
    "nodes":[{{"mesh":0}}],
    "meshes":[{{"extras":{{"targetNames":["smile_L","smile_R"]}},"primitives":[{{"attributes":{{"POSITION":0}},"indices":3,
      "targets":[{{"POSITION":1}},{{"POSITION":2}}]}}]}}],
    "buffers":[{{"byteLength":{},"uri":"head.bin"}}],
    "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{}}},{{"buffer":0,"byteOffset":{},"byteLength":{}}},
                   {{"buffer":0,"byteOffset":{},"byteLength":{}}},{{"buffer":0,"byteOffset":{},"byteLength":{}}}],
    "accessors":[{{"bufferView":0,"componentType":5126,"count":{},"type":"VEC3","min":[-5,-5,10],"max":[5,5,10]}},
                 {{"bufferView":1,"componentType":5126,"count":{},"type":"VEC3"}},
                 {{"bufferView":2,"componentType":5126,"count":{},"type":"VEC3"}},
                 {{"bufferView":3,"componentType":5125,"count":{},"type":"SCALAR"}}]}})",
                                 bytes.size(), vb, vb, vb, 2 * vb, vb, 3 * vb, ib, n, n, n, idx.size()));
  write("map.toml", "[AU12]\nname = \"Lip Corner Puller\"\nshapes = { smile_L = 1.0, smile_R = 1.0 }\n");
  auto o = options();
  o.face.source = "gltf";
  o.face.mesh_path = path("head.gltf");
  o.shapes.clear();  // the head's own morph targets
  const auto c = fa::calibrate(o);
  // glTF stores floats: the deltas are exactly 0.8f, ...
  const Vec3 left{double(0.8f), double(0.6f), double(-0.5f)};
  expect_vec(unit(c, 12).displacement[bone("lip.corner.l")], face_units(left), "glTF AU12 left");
  expect_vec(unit(c, 12).displacement[bone("lip.corner.r")], face_units({-left.x, left.y, left.z}), "glTF AU12 right");
  // A target the mapping names but the file lacks is located in the mapping.
  write("map.toml", "[AU12]\nname = \"Lip Corner Puller\"\nshapes = { smile_L = 1.0, grin = 1.0 }\n");
  try {
    fa::calibrate(o);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 3);
    EXPECT_NE(e.what_expected().find("smile_L, smile_R"), std::string::npos) << e.what();
  }
}

TEST_F(Calibrate, TopologyMismatchIsALocatedInputError) {
  auto p = grid_positions();
  p.pop_back();
  write("shapes/smile_R.obj", obj_text(p, 1));
  expect_input_error("calibrate head.toml --shapes shapes --map map.toml", "smile_R.obj: topology: 120 vertices");
  write("shapes/smile_R.obj", obj_text(grid_positions(), 1));  // same vertices, one face fewer
  expect_input_error("calibrate head.toml --shapes shapes --map map.toml", "smile_R.obj: topology: face 99");
}

TEST_F(Calibrate, MissingShapeIsLocatedInTheMapping) {
  fs::remove(path("shapes/smile_R.obj"));
  expect_input_error("calibrate head.toml --shapes shapes --map map.toml",
                     "map.toml:4:37: shapes.smile_R: no shape \"smile_R\"");
}

TEST_F(Calibrate, BadMappingIsLocated) {
  write("map.toml", "[AU12]\nname = \"Lip Corner Puller\"\nshape = { smile_L = 1.0 }\n");
  expect_input_error("calibrate head.toml --shapes shapes --map map.toml", "map.toml:3:9: AU12.shape: unknown key");
  write("map.toml", "[AU12]\nname = \"Lip Corner Puller\"\nshapes = { smile_L = \"one\" }\n");
  expect_input_error("calibrate head.toml --shapes shapes --map map.toml", "map.toml:3:22: AU12.shapes.smile_L");
  write("map.toml", "[Smile]\nname = \"Lip Corner Puller\"\n");
  expect_input_error("calibrate head.toml --shapes shapes --map map.toml", "map.toml:1:1: Smile: expected an action unit");
  write("map.toml", "[AU12]\nname = \"Lip Corner Puller\"\n");
  expect_input_error("calibrate head.toml --shapes shapes --map map.toml", "map.toml:1:1: AU12: expected either shapes");
  write("shapes/smile_L.obj", "v 1 2\n");
  write("map.toml", "[AU12]\nname = \"Lip Corner Puller\"\nshapes = { smile_L = 1.0 }\n");
  expect_input_error("calibrate head.toml --shapes shapes --map map.toml", "smile_L.obj:1");
}

TEST_F(Calibrate, BuiltInHeadIsRefused) {
  write("builtin.toml", "[face]\nsource = \"builtin\"\n");
  expect_input_error("calibrate builtin.toml --shapes shapes --map map.toml", "face.source");
}

// The scans alone (what the scan correctives read) refuse the built-in head as calibrate
// does: a located face.source error, not an unlocated failure to read an empty mesh path.
TEST_F(Calibrate, ScannedActionUnitsRefuseTheBuiltInHead) {
  auto o = options();
  o.face.source = "builtin";
  try {
    fa::scanned_action_units(o);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "face.source") << e.what();
  } catch (const std::exception& e) {
    FAIL() << "expected an InputError on face.source, got: " << e.what();
  }
}

// ---------------------------------------------------------------------------------------
// The shipped table against the scans

fs::path ict_shapes() { return fs::path(FACEFARM_SHARED_DIR) / "assets/ict-facekit/expressions"; }

TEST(CalibrateIct, ShippedTableIsWhatCalibrateMeasuresFromTheScans) {
  FACEFARM_REQUIRE_ICT();
  if (!fs::exists(ict_shapes() / "mouthSmile_L.obj")) GTEST_SKIP() << "ICT expression shapes not found at " << ict_shapes();
  fa::CalibrationOptions o;
  o.face = facefarm::test::ict_face_spec();
  o.shapes = ict_shapes();
  const fa::Calibration c = fa::calibrate(o);
  const fa::ActionUnitTable written = fa::ActionUnitTable::parse(fa::format_action_unit_table(c, o), "calibrated");
  const fa::ActionUnitTable& shipped = fa::ActionUnitTable::builtin();
  ASSERT_EQ(written.units().size(), shipped.units().size());
  for (const auto& [n, au] : written.units()) {
    const fa::ActionUnit* s = shipped.find(n);
    ASSERT_TRUE(s) << "AU" << n;
    EXPECT_EQ(s->name, au.name) << "AU" << n;
    EXPECT_EQ(s->sided, au.sided) << "AU" << n;
    for (int b = 0; b < fa::kBoneCount; ++b)
      EXPECT_EQ(s->displacement[b], au.displacement[b]) << "AU" << n << " " << fa::kBoneNames[b]
                                                        << ": regenerate anim/data/action_units.toml (see its header)";
  }
}

}  // namespace

namespace {

// Every emotion apex of the built-in table moves its key bones the way FACS describes the
// prototype, and in the direction the raw scans (unsymmetrised, the FACS-only AUs 23 and
// 25 left out) move them at the same intensities: cosine >= 0.9 per key bone.
TEST(CalibrateIct, EveryEmotionApexMovesItsKeyBonesInTheScansDirections) {
  FACEFARM_REQUIRE_ICT();
  if (!fs::exists(ict_shapes() / "mouthSmile_L.obj")) GTEST_SKIP() << "ICT expression shapes not found at " << ict_shapes();
  fa::CalibrationOptions o;
  o.face = facefarm::test::ict_face_spec();
  o.shapes = ict_shapes();
  o.symmetrize = false;
  const fa::Calibration raw = fa::calibrate(o);
  const fa::EmotionTable emotions = fa::EmotionTable::builtin(fa::ActionUnitTable::builtin());
  // (emotion, bone, coordinate, sign): FACS appearance changes (+x lateral on .l, +z up, +y back).
  struct Expect {
    const char* emotion;
    const char* bone;
    int coordinate, sign;
  };
  const std::vector<Expect> facs = {
      {"joy", "lip.corner.l", 0, +1},      {"joy", "lip.corner.l", 2, +1},     {"joy", "lip.corner.l", 1, +1},
      {"joy", "cheek1.l", 2, +1},          {"sadness", "brow.inner.l", 2, +1}, {"sadness", "lip.corner.l", 2, -1},
      {"surprise", "brow.inner.l", 2, +1}, {"surprise", "brow.outer.l", 2, +1}, {"surprise", "upperlid.l", 2, +1},
      {"surprise", "jaw", 2, -1},          {"fear", "brow.inner.l", 2, +1},    {"fear", "upperlid.l", 2, +1},
      {"fear", "lip.corner.l", 0, +1},     {"fear", "jaw", 2, -1},             {"anger", "brow.inner.l", 2, -1},
      {"anger", "brow.inner.l", 0, -1},    {"anger", "lip.upper", 2, +1},      {"disgust", "lip.upper", 2, +1},
      {"disgust", "cheek2.l", 2, +1},      {"disgust", "brow.inner.l", 2, -1}, {"disgust", "lip.bottom", 2, -1}};
  // (disgust's lower lip comes down by AU16B with the FACS-derived AU25C.)
  for (const auto& e : facs) {
    const fa::Emotion* em = emotions.find(e.emotion);
    ASSERT_TRUE(em) << e.emotion;
    const int b = bone(e.bone);
    Vec3 apex, scan;
    for (int k = 0; k < 3; ++k) apex[k] = em->coord[b][k].u;
    // The scans' displacement; AUs without a scan (AU23, AU25) count with the FACS-derived
    // values calibrate copies from the base table, which the apex uses too (anger's 23E
    // pushes the upper lip forward).
    for (const auto& r : em->action_units)
      for (const auto& u : raw.units)
        if (u.number == r.number) scan += u.displacement[b] * r.fraction();  // unmeasured: copied from the base
    EXPECT_GT(e.sign * apex[e.coordinate], 0.004) << e.emotion << " " << e.bone << " coordinate " << e.coordinate
                                                  << " (0.25 mm in the FACS direction)";
    EXPECT_GT(facefarm::dot(apex, scan) / (facefarm::length(apex) * facefarm::length(scan)), 0.9)
        << e.emotion << " " << e.bone;
  }
}

}  // namespace

namespace {

// The rig against the scans on the ICT head: each measured AU of the shipped table is
// skinned (the bones at the table's offsets) and compared with the scanned shape, at the
// 21 landmarks (cosine and size ratio of the skin's motion there) and over the face's
// 9,409 vertices (RMS of skinned - scanned, relative to the scanned RMS). Printed as a
// table (docs/calibrate.md); the assertion is the least a rig must do: every AU's
// skinned motion is closer to the scan than the rest pose is (relative RMS < 1).
TEST(CalibrateIct, SkinnedActionUnitsAgainstTheScans) {
  FACEFARM_REQUIRE_ICT();
  if (!fs::exists(ict_shapes() / "mouthSmile_L.obj")) GTEST_SKIP() << "ICT expression shapes not found at " << ict_shapes();
  const fa::FaceSpec spec = facefarm::test::ict_face_spec();
  const fa::FaceModel head = fa::import_face(spec);
  const fa::Rig rig(head, fa::default_bone_radii());
  const fa::ImportedMesh raw = fa::read_obj(spec.mesh_path);
  const fa::AxisConversion axes = fa::axis_conversion(spec);
  const fa::LandmarkSource lm = fa::read_landmarks(spec);
  // File vertex -> skin cage vertex, by the cage's face-frame positions (same arithmetic).
  const auto& skin = head.meshes[0];
  const Vec3 origin = axes.apply(raw.positions[lm.vertex[0]]) - head.landmarks[0];
  std::map<std::tuple<double, double, double>, int> at;
  for (std::size_t v = 0; v < skin.positions.size(); ++v)
    at[{skin.positions[v].x, skin.positions[v].y, skin.positions[v].z}] = static_cast<int>(v);
  constexpr int kFace = 9409;  // ICT: the face is the first 9,409 vertices of the file
  std::vector<int> cage(kFace, -1);
  for (int v = 0; v < kFace; ++v) {
    const Vec3 p = axes.apply(raw.positions[v]) - origin;
    if (auto it = at.find({p.x, p.y, p.z}); it != at.end()) cage[v] = it->second;
  }
  ASSERT_GT(std::count_if(cage.begin(), cage.end(), [](int c) { return c >= 0; }), kFace * 9 / 10);
  const fa::ShapeMapping& mapping = fa::ict_shape_mapping();
  std::string table = "AU   skinning   sites cos  sites ratio  face rel. RMS\n";
  std::vector<Vec3> out;
  // Modes: plain linear skinning; landmark-following; the whole per-frame pipeline
  // (landmark-following + lids on the globe + AU-driven folds), what a render uses; the
  // pipeline with the scan correctives (face.scan_correctives; off in scenes/ict.toml).
  fa::FaceSpec without = spec, with = spec;
  without.scan_correctives = false;
  with.scan_correctives = true;
  with.expression_shapes = ict_shapes();
  fa::FacePipeline pipeline(without, {}), corrected(with, {});
  const char* mode_name[4] = {"plain", "follow", "pipeline", "corrected"};
  for (int mode : {0, 1, 2, 3})
  for (const auto& e : mapping.entries) {
    if (e.from_base) continue;
    // The scanned displacement of every face vertex, metres, face frame.
    std::vector<Vec3> scan(kFace);
    for (const auto& s : e.shapes) {
      const fa::ImportedMesh shape = fa::read_obj(ict_shapes() / (s.name + ".obj"));
      for (int v = 0; v < kFace; ++v) scan[v] += axes.apply(shape.positions[v] - raw.positions[v]) * s.weight;
    }
    fa::BonePose pose;
    pose.offset = fa::ActionUnitTable::builtin().find(e.number)->displacement;
    fa::SkinningOptions opt;
    opt.landmarks_follow_bones = mode == 1;
    if (mode < 2) fa::skin_mesh(head, rig, 0, pose, opt, out);
    else out = (mode == 2 ? pipeline : corrected).cage_for_pose(pose)[0].positions;
    double err2 = 0, ref2 = 0, dot_sites = 0, skinned2 = 0, scanned2 = 0;
    for (int v = 0; v < kFace; ++v) {
      if (cage[v] < 0) continue;
      const Vec3 d = out[cage[v]] - skin.positions[cage[v]];
      err2 += dot(d - scan[v], d - scan[v]);
      ref2 += dot(scan[v], scan[v]);
    }
    for (int b = 0; b < fa::kBoneCount; ++b) {
      const int v = lm.vertex[b];
      if (v >= kFace || cage[v] < 0) continue;
      const Vec3 d = out[cage[v]] - skin.positions[cage[v]];
      dot_sites += dot(d, scan[v]), skinned2 += dot(d, d), scanned2 += dot(scan[v], scan[v]);
    }
    const double rel = std::sqrt(err2 / ref2);
    table += fmt::format("AU{:<3} {:>9} {:9.3f} {:12.2f} {:14.2f}\n", e.number, mode_name[mode], dot_sites / std::sqrt(skinned2 * scanned2),
                         std::sqrt(skinned2 / scanned2), rel);
    EXPECT_LT(rel, 1.0) << "AU" << e.number;
  }
  std::cout << table;
}

}  // namespace

namespace {

// Issue 8, defect 1: the paper's q-hat is marker motion, so at every emotion apex (alpha 1
// and 0.6) the skin at each landmark must move by its bone's offset within 5 % (bones
// moving at least 0.01 face units, ~0.6 mm), on both heads. Plain linear skinning misses
// it (overlapping falloffs share the motion); landmarks_follow_bones solves the offsets.
void expect_landmarks_follow(const fa::FaceModel& head, bool follow, bool expect_within) {
  const fa::Rig rig(head, fa::default_bone_radii());
  fa::SkinningOptions opt;
  opt.landmarks_follow_bones = follow;
  const fa::EmotionTable& emotions = fa::EmotionTable::builtin(fa::ActionUnitTable::builtin());
  double worst = 0;
  std::string where;
  std::vector<Vec3> out;
  for (const char* emotion : {"joy", "sadness", "surprise", "fear", "anger", "disgust"})
    for (double alpha : {1.0, 0.6}) {
      fa::BonePose pose;
      for (int b = 0; b < fa::kBoneCount; ++b)
        for (int k = 0; k < 3; ++k) pose.offset[b][k] = alpha * emotions.find(emotion)->coord[b][k].u;
      fa::skin_mesh(head, rig, 0, pose, opt, out);
      for (int b = 0; b < fa::kBoneCount; ++b) {
        if (b == bone("jaw") || facefarm::length(pose.offset[b]) < 0.01) continue;
        const int v = rig.landmark_vertices()[b];
        const Vec3 want = pose.offset[b] * head.reference_length_m;
        const double err = facefarm::length(out[v] - head.meshes[0].positions[v] - want) / facefarm::length(want);
        if (err > worst) worst = err, where = fmt::format("{} alpha {} {}", emotion, alpha, fa::kBoneNames[b]);
      }
    }
  std::cout << (follow ? "landmarks_follow_bones" : "plain skinning") << ": worst landmark error " << 100 * worst
            << " % of the bone offset (" << where << ")\n";
  if (expect_within) EXPECT_LE(worst, 0.05) << where;
  else EXPECT_GT(worst, 0.05) << "plain skinning was expected to miss (the defect this option fixes)";
}

TEST(LandmarksFollowBones, BuiltinHead) {
  const fa::FaceModel head = fa::build_default_head({});
  expect_landmarks_follow(head, false, false);
  expect_landmarks_follow(head, true, true);
}

TEST(LandmarksFollowBones, IctHead) {
  FACEFARM_REQUIRE_ICT();
  const fa::FaceModel head = fa::import_face(facefarm::test::ict_face_spec());
  expect_landmarks_follow(head, false, false);
  expect_landmarks_follow(head, true, true);
}

}  // namespace
