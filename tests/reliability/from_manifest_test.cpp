// `facefarm render --from-manifest SHOT_DIR/manifest.json --frames F` renders frame F
// again from what the manifest holds, bit-identically (every channel of every pixel, as
// stored), into SHOT_DIR/from_manifest/ (or --out), never over the published frame. A
// head file, tables file, landmark sidecar or manifest that differs from what was
// recorded is refused with one exact line, exit 2 and nothing written.
#include <gtest/gtest.h>

#include <cstring>
#include <regex>

#include "anim/core/hash.h"
#include "anim/model/timeline.h"
#include "anim/import/mesh_io.h"
#include "renderer/farm/from_manifest.h"
#include "renderer/farm/manifest.h"
#include "renderer/scene/scene_parser.h"
#include "tests/reliability/process_util.h"

namespace facefarm::reliability {
namespace {

const std::string kScene = std::string(FACEFARM_TEST_DATA) + "/tiny.toml";

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// Count of channel values that differ bit for bit (-1: a file is missing or unreadable).
long differing_values(const fs::path& a, const fs::path& b) {
  const auto pa = exr_pixels(a), pb = exr_pixels(b);
  if (pa.empty() || pa.size() != pb.size()) return -1;
  long n = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) n += std::memcmp(&pa[i], &pb[i], sizeof(float)) != 0;
  return n;
}

class FromManifest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = scratch_dir("from_manifest"); }
  void TearDown() override { fs::remove_all(dir_); }

  // Renders the tiny scene into out/tiny with extra options.
  void render_shot(std::vector<std::string> extra) {
    std::vector<std::string> a = {"render", kScene, "--out", (dir_ / "out").string(), "--no-trajectories"};
    a.insert(a.end(), extra.begin(), extra.end());
    const ProcessResult r = run_facefarm(dir_, a);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  ProcessResult from_manifest(std::vector<std::string> extra) {
    std::vector<std::string> a = {"render", "--from-manifest", manifest().string()};
    a.insert(a.end(), extra.begin(), extra.end());
    return run_facefarm(dir_, a);
  }
  fs::path shot() const { return dir_ / "out" / "tiny"; }
  fs::path manifest() const { return shot() / "manifest.json"; }
  fs::path rerendered(int f) const { return shot() / "from_manifest" / frame_name(f); }

  // Edits manifest.json's text (first occurrence of `from` -> `to`).
  void edit_manifest(const std::string& from, const std::string& to) {
    std::string text = slurp(manifest());
    const std::size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    write_text(manifest(), text.replace(at, from.size(), to));
  }
  // A refused re-render: exit 2, exactly `line` on stderr, no output folder.
  void expect_refused(const std::vector<std::string>& extra, const std::string& line) {
    const ProcessResult r = from_manifest(extra);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err, line + "\n");
    EXPECT_FALSE(fs::exists(shot() / "from_manifest")) << "something was written";
  }
  fs::path dir_;
};

TEST_F(FromManifest, RerenderedFrameIsBitIdenticalAndThePublishedOneUntouched) {
  render_shot({"--spp", "4", "--res", "40x32", "--frames", "0-4"});
  const std::string published = slurp(shot() / frame_name(3));
  const auto published_time = fs::last_write_time(shot() / frame_name(3));
  const ProcessResult r = from_manifest({"--frames", "3", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(differing_values(rerendered(3), shot() / frame_name(3)), 0);
  // Only the frame asked for, beside its own manifest; the shot's frame is as it was.
  EXPECT_FALSE(fs::exists(rerendered(2)));
  EXPECT_TRUE(fs::exists(shot() / "from_manifest" / "manifest.json"));
  EXPECT_EQ(slurp(shot() / frame_name(3)), published);
  EXPECT_EQ(fs::last_write_time(shot() / frame_name(3)), published_time);

  // --out anywhere; without --frames, every frame the manifest records as done.
  const fs::path elsewhere = dir_ / "elsewhere";
  ASSERT_EQ(from_manifest({"--out", elsewhere.string()}).exit_code, 0);
  for (int f = 0; f <= 4; ++f) EXPECT_EQ(differing_values(elsewhere / frame_name(f), shot() / frame_name(f)), 0) << f;
  // The re-render's manifest is a manifest of the same scene: it re-renders the same frame.
  const Manifest again = read_manifest(elsewhere / "manifest.json");
  EXPECT_EQ(again.scene_hash, read_manifest(manifest()).scene_hash);

  // The shot folder itself as --out: the published frame is kept unless --overwrite.
  ASSERT_EQ(from_manifest({"--frames", "3", "--out", shot().string()}).exit_code, 0);
  EXPECT_EQ(fs::last_write_time(shot() / frame_name(3)), published_time);
  ASSERT_EQ(from_manifest({"--frames", "3", "--out", shot().string(), "--overwrite"}).exit_code, 0);
  EXPECT_NE(fs::last_write_time(shot() / frame_name(3)), published_time);
  EXPECT_EQ(differing_values(shot() / frame_name(3), elsewhere / frame_name(3)), 0);
}

// The --set values of the original command line are in the embedded scene: they apply.
TEST_F(FromManifest, SetOverridesOfTheOriginalRunAreApplied) {
  const std::vector<std::string> overrides = {"--set", "render.seed=99", "--set", "camera.focal_length=60",
                                              "--set", "animation.timeline[0].to=\"surprise\"", "--spp", "3"};
  std::vector<std::string> a = {"--frames", "4"};
  a.insert(a.end(), overrides.begin(), overrides.end());
  render_shot(a);
  ASSERT_EQ(from_manifest({"--frames", "4"}).exit_code, 0);
  EXPECT_EQ(differing_values(rerendered(4), shot() / frame_name(4)), 0);
  // Without the overrides the frame is another one: the test above can fail.
  const fs::path plain = dir_ / "plain";
  ASSERT_EQ(run_facefarm(dir_, {"render", kScene, "--out", plain.string(), "--no-trajectories", "--frames", "4"})
                .exit_code,
            0);
  EXPECT_GT(differing_values(plain / "tiny" / frame_name(4), shot() / frame_name(4)), 0);
}

TEST_F(FromManifest, ATamperedManifestIsRefusedWithOneLine) {
  render_shot({"--frames", "0-1"});
  const std::string m = manifest().string(), original = slurp(manifest());
  const Manifest recorded = read_manifest(manifest());
  // The embedded scene edited: its hash no longer matches scene_hash.
  edit_manifest("spp = 2", "spp = 3");
  const std::string edited_hash = hex64(fnv1a64(read_manifest(manifest()).resolved_scene));
  expect_refused({"--frames", "1"}, "facefarm: error: " + m + ": resolved_scene: hashes to " + edited_hash +
                                        ", the manifest's scene_hash is " + recorded.scene_hash +
                                        ": the manifest was edited; refusing to render a different frame");
  // A header field that contradicts the embedded scene.
  write_text(manifest(), original);
  edit_manifest("\"seed\": 1", "\"seed\": 2");
  expect_refused({"--frames", "1"}, "facefarm: error: " + m +
                                        ": seed: is 2, its resolved_scene says 1: the manifest was edited; refusing "
                                        "to render a different frame");
  write_text(manifest(), original);
  edit_manifest("\"tables_hash\": \"", "\"tables_hash\": \"0");
  const std::string tables = recorded.tables_hash;
  expect_refused({"--frames", "1"},
                 "facefarm: error: " + m + ": tables_hash: is 0" + tables +
                     ", the AU/emotion tables (anim/data/action_units.toml (built in), anim/data/emotions.toml (built "
                     "in)) with the timeline now hash to " + tables +
                     ": they changed since the shot was rendered; refusing to render a different frame");
  // Another version: an error, or with --any-version one warning line and the frame.
  write_text(manifest(), original);
  edit_manifest("\"facefarm_version\": \"" FACEFARM_VERSION "\"", "\"facefarm_version\": \"0.0.1\"");
  expect_refused({"--frames", "1"}, "facefarm: error: " + m + ": facefarm_version: written by facefarm 0.0.1, this is "
                                        "facefarm " FACEFARM_VERSION ": pixels are reproducible only by the same "
                                        "version; run facefarm 0.0.1, or pass --any-version to render anyway");
  const ProcessResult r = from_manifest({"--frames", "1", "--any-version"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')),
            "facefarm: warning: " + m + " was written by facefarm 0.0.1, this is facefarm " FACEFARM_VERSION
            ": the frames may differ from the shot's");
  EXPECT_EQ(differing_values(rerendered(1), shot() / frame_name(1)), 0);
}

// A resumed shot may hold frames of an earlier scene (other --spp): those are refused.
TEST_F(FromManifest, AFrameRenderedFromAnotherSceneIsRefused) {
  render_shot({"--frames", "0-1"});
  const std::string first = read_manifest(manifest()).scene_hash;
  render_shot({"--frames", "0-2", "--spp", "3"});  // resumes: frame 2 from the new scene
  const std::string last = read_manifest(manifest()).scene_hash;
  ASSERT_NE(first, last);
  expect_refused({"--frames", "0"}, "facefarm: error: " + manifest().string() + ": frames.0.scene_hash: frame 0 was "
                                        "rendered from scene " + first + ", the embedded resolved_scene is " + last +
                                        " (the shot was resumed with other settings): it cannot be rendered again "
                                        "from this manifest");
  expect_refused({"--frames", "7"}, "facefarm: error: --frames: frame 7 is not one of the shot's frames (0 to 2, in "
                                    "shot_frames of " + manifest().string() + ")");
  ASSERT_EQ(from_manifest({"--frames", "2"}).exit_code, 0);
  EXPECT_EQ(differing_values(rerendered(2), shot() / frame_name(2)), 0);
}

TEST_F(FromManifest, AMalformedManifestIsALocatedError) {
  render_shot({"--frames", "0"});
  const std::string m = manifest().string(), original = slurp(manifest());
  // Cut inside the third line: the JSON syntax error is located by line and column.
  const std::size_t third = original.find('\n', original.find('\n') + 1) + 1;
  write_text(manifest(), original.substr(0, third + 10));
  const ProcessResult r = from_manifest({"--frames", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(std::regex_match(r.err, std::regex("facefarm: error: " + m + ":3:[0-9]+: manifest: expected JSON: "
                                                 "syntax error while parsing [^\n]*\n")))
      << r.err;
  EXPECT_FALSE(fs::exists(shot() / "from_manifest"));
  write_text(manifest(), original);
  edit_manifest("\"spp\": 2,", "\"spp\": \"many\",");
  expect_refused({"--frames", "0"}, "facefarm: error: " + m + ": spp: expected an integer, got \"many\"");
  write_text(manifest(), original);
  edit_manifest("\"tables_hash\"", "\"tables_hush\"");
  expect_refused({"--frames", "0"}, "facefarm: error: " + m + ": tables_hash: missing; expected a string");
  fs::remove(manifest());
  expect_refused({"--frames", "0"},
                 "facefarm: error: " + m + ": --from-manifest: cannot read the manifest (no such file)");
  // Options that would change the scene cannot be combined with the manifest's.
  const ProcessResult set = from_manifest({"--set", "render.spp=4"});
  EXPECT_EQ(set.exit_code, 2);
  EXPECT_EQ(set.err, "facefarm: error: --set excludes --from-manifest (see facefarm --help)\n");
}

// An imported head, its landmark sidecar and a user AU table, each changed after the
// shot was rendered: the line names the file and both hashes. Restored: it renders again.
TEST_F(FromManifest, ChangedHeadLandmarksOrTablesAreRefusedNamingTheFileAndBothHashes) {
  const fs::path ict = fs::path(FACEFARM_SHARED_DIR) / "assets" / "ict-facekit" / "generic_neutral_mesh.obj";
  if (!fs::exists(ict)) GTEST_SKIP() << "ICT-FaceKit head not found at " << ict;
  const fs::path src = fs::path(FACEFARM_SOURCE_DIR) / "scenes";
  fs::copy_file(ict, dir_ / "head.obj");
  fs::copy_file(src / "ict" / "landmarks.toml", dir_ / "landmarks.toml");
  fs::copy_file(fs::path(FACEFARM_SOURCE_DIR) / "anim" / "data" / "action_units.toml", dir_ / "aus.toml");
  std::string scene = slurp(src / "ict.toml");
  scene = std::regex_replace(scene, std::regex("mesh = \"[^\"]*\""), "mesh = \"head.obj\"");
  scene = std::regex_replace(scene, std::regex("landmarks_file = \"[^\"]*\""), "landmarks_file = \"landmarks.toml\"");
  scene = std::regex_replace(scene, std::regex("subdivision_level = 2"), "subdivision_level = 0");
  scene = std::regex_replace(scene, std::regex("\\[animation\\]"), "[animation]\naction_units_table = \"aus.toml\"");
  scene = std::regex_replace(scene, std::regex("expression_shapes = \"[^\"]*\""),
                             "expression_shapes = \"" + (ict.parent_path() / "expressions").string() + "\"");
  write_text(dir_ / "ict.toml", scene);
  const ProcessResult r = run_facefarm(dir_, {"render", (dir_ / "ict.toml").string(), "--out", (dir_ / "out").string(),
                                              "--set", "output.shot=\"tiny\"", "--res", "24x24", "--spp", "1",
                                              "--frames", "6", "--no-trajectories"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Manifest recorded = read_manifest(manifest());
  ASSERT_EQ(recorded.head_file_hash, hash_file(dir_ / "head.obj"));
  ASSERT_EQ(recorded.input_hashes.at("face.landmarks_file"), hash_file(dir_ / "landmarks.toml"));

  const auto changed = [&](const fs::path& file, const std::string& append, const std::string& key,
                           const std::string& recorded_hash) {
    const std::string before = slurp(file);
    write_text(file, before + append);  // same content to the parsers, other bytes
    const std::string now = hash_file(file);
    expect_refused({"--frames", "6"},
                   "facefarm: error: " + file.string() + ": " + key + ": " +
                       (key == "face.mesh" ? "the head file" : "the file") + " hashes to " + now + ", the manifest's " +
                       (key == "face.mesh" ? "head_file_hash" : "input_hashes." + key) + " is " + recorded_hash +
                       " (in " + manifest().string() + "): it changed since the shot was rendered; refusing to "
                       "render a different frame");
    write_text(file, before);
  };
  changed(dir_ / "head.obj", "# edited\n", "face.mesh", recorded.head_file_hash);
  changed(dir_ / "landmarks.toml", "# edited\n", "face.landmarks_file", recorded.input_hashes.at("face.landmarks_file"));

  // A table value changed: the tables hash says so (comments alone do not change it).
  const std::string aus = slurp(dir_ / "aus.toml");
  const std::size_t number = aus.find("0.0906]");  // AU1's brow.inner.l, z
  ASSERT_NE(number, std::string::npos);
  write_text(dir_ / "aus.toml", aus.substr(0, number) + "0.0907]" + aus.substr(number + 7));
  const SceneSpec now = load_scene(dir_ / "ict.toml");
  const std::string now_hash = anim::Timeline(now.animation).tables_hash();
  ASSERT_NE(now_hash, recorded.tables_hash);
  expect_refused({"--frames", "6"},
                 "facefarm: error: " + manifest().string() + ": tables_hash: is " + recorded.tables_hash +
                     ", the AU/emotion tables (" + (dir_ / "aus.toml").string() + ", anim/data/emotions.toml (built "
                     "in)) with the timeline now hash to " + now_hash +
                     ": they changed since the shot was rendered; refusing to render a different frame");
  write_text(dir_ / "aus.toml", aus);

  ASSERT_EQ(from_manifest({"--frames", "6"}).exit_code, 0);
  EXPECT_EQ(differing_values(rerendered(6), shot() / frame_name(6)), 0);
}

// A scan shape deleted after the shot was rendered: the line names the missing file, not
// "the manifest was edited" (review11 finding 6). Two shapes of one AU, copied.
TEST_F(FromManifest, ADeletedScanShapeIsRefusedNamingTheMissingFile) {
  const fs::path ict = fs::path(FACEFARM_SHARED_DIR) / "assets" / "ict-facekit" / "generic_neutral_mesh.obj";
  if (!fs::exists(ict)) GTEST_SKIP() << "ICT-FaceKit head not found at " << ict;
  fs::create_directories(dir_ / "shapes");
  for (const char* name : {"mouthSmile_L", "mouthSmile_R"})
    fs::copy_file(ict.parent_path() / "expressions" / (std::string(name) + ".obj"),
                  dir_ / "shapes" / (std::string(name) + ".obj"));
  write_text(dir_ / "map.toml", "[AU12]\nname = \"Lip Corner Puller\"\nsided = true\n"
                                "shapes = { mouthSmile_L = 1.0, mouthSmile_R = 1.0 }\n");
  const fs::path src = fs::path(FACEFARM_SOURCE_DIR) / "scenes";
  std::string scene = slurp(src / "ict.toml");
  scene = std::regex_replace(scene, std::regex("mesh = \"[^\"]*\""), "mesh = \"" + ict.string() + "\"");
  scene = std::regex_replace(scene, std::regex("landmarks_file = \"[^\"]*\""),
                             "landmarks_file = \"" + (src / "ict" / "landmarks.toml").string() + "\"");
  scene = std::regex_replace(scene, std::regex("subdivision_level = 2"), "subdivision_level = 0");
  scene = std::regex_replace(scene, std::regex("scan_correctives = false"), "scan_correctives = true");
  scene = std::regex_replace(scene, std::regex("expression_shapes = \"[^\"]*\""),
                             "expression_shapes = \"shapes\"\nexpression_mapping = \"map.toml\"");
  write_text(dir_ / "ict.toml", scene);
  const ProcessResult r = run_facefarm(dir_, {"render", (dir_ / "ict.toml").string(), "--out", (dir_ / "out").string(),
                                              "--set", "output.shot=\"tiny\"", "--res", "24x24", "--spp", "1",
                                              "--frames", "6", "--no-trajectories"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string key = "face.expression_shapes/mouthSmile_R.obj";
  const std::string recorded = read_manifest(manifest()).input_hashes.at(key);
  ASSERT_EQ(recorded, hash_file(dir_ / "shapes" / "mouthSmile_R.obj"));
  fs::remove(dir_ / "shapes" / "mouthSmile_R.obj");
  expect_refused({"--frames", "6"}, "facefarm: error: " + (dir_ / "shapes" / "mouthSmile_R.obj").string() + ": " +
                                        key + ": the file is missing; the manifest's input_hashes." + key + " is " +
                                        recorded + " (in " + manifest().string() +
                                        "): it was deleted since the shot was rendered; refusing to render a "
                                        "different frame");
}

}  // namespace
}  // namespace facefarm::reliability

namespace facefarm::reliability {
namespace {

// A .gltf head's geometry is in its external buffers: the manifest hashes each one
// (percent-escaped uri decoded, data: URIs and a .glb's own chunk skipped), so an edited
// .bin is a changed input even though the .gltf's bytes are the same.
TEST(ManifestInputs, AGltfHeadsExternalBuffersAreHashed) {
  const fs::path dir = scratch_dir("manifest_inputs");
  write_text(dir / "my head.bin", std::string(12, '\1'));
  write_text(dir / "second.bin", std::string(8, '\2'));
  write_text(dir / "head.gltf", R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":"my%20head.bin"},)"
                                R"({"byteLength":4,"uri":"data:application/octet-stream;base64,AAAAAA=="},)"
                                R"({"byteLength":8,"uri":"second.bin"}]})");
  const std::string json = R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":4},{"byteLength":8,"uri":"second.bin"}]})";
  std::string glb = "glTF";
  const auto u32 = [&](std::uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(static_cast<std::uint32_t>(20 + json.size() + 12));
  u32(static_cast<std::uint32_t>(json.size()));
  glb += "JSON" + json;
  u32(4);
  glb += "BIN" + std::string(1, '\0') + std::string(4, '\3');
  write_text(dir / "head.glb", glb);

  EXPECT_EQ(anim::gltf_external_buffers(dir / "head.gltf"),
            (std::vector<fs::path>{dir / "my head.bin", dir / "second.bin"}));
  EXPECT_EQ(anim::gltf_external_buffers(dir / "head.glb"), (std::vector<fs::path>{dir / "second.bin"}));
  EXPECT_TRUE(anim::gltf_external_buffers(dir / "second.bin").empty()) << "not glTF: nothing to add";

  SceneSpec scene;
  scene.face.source = "gltf";
  scene.face.mesh_path = dir / "head.gltf";
  const auto hashes = input_file_hashes(scene);
  ASSERT_EQ(hashes.size(), 2u);
  EXPECT_EQ(hashes.at("face.mesh.buffers[0]"), hash_file(dir / "my head.bin"));
  EXPECT_EQ(hashes.at("face.mesh.buffers[1]"), hash_file(dir / "second.bin"));
  const std::string before = hashes.at("face.mesh.buffers[0]");
  write_text(dir / "my head.bin", std::string(12, '\4'));
  EXPECT_NE(input_file_hashes(scene).at("face.mesh.buffers[0]"), before) << "an edited buffer must change its hash";
  scene.face.source = "obj";  // an OBJ head has no buffers
  EXPECT_TRUE(input_file_hashes(scene).empty());
  // Scan correctives: the mapping and every shape it names are inputs of each frame.
  fs::create_directories(dir / "shapes");
  write_text(dir / "map.toml", "[AU12]\nname = \"Lip Corner Puller\"\nshapes = { smile_L = 1.0, smile_R = 0.5 }\n");
  write_text(dir / "shapes/smile_L.obj", "v 0 0 0\n");
  write_text(dir / "shapes/smile_R.obj", "v 1 0 0\n");
  scene.face.scan_correctives = true;
  scene.face.expression_shapes = dir / "shapes";
  scene.face.expression_mapping = dir / "map.toml";
  const auto with_shapes = input_file_hashes(scene);
  ASSERT_EQ(with_shapes.size(), 3u);
  EXPECT_EQ(with_shapes.at("face.expression_mapping"), hash_file(dir / "map.toml"));
  EXPECT_EQ(with_shapes.at("face.expression_shapes/smile_R.obj"), hash_file(dir / "shapes/smile_R.obj"));
  write_text(dir / "shapes/smile_L.obj", "v 0 0 1\n");
  EXPECT_NE(input_file_hashes(scene).at("face.expression_shapes/smile_L.obj"), with_shapes.at("face.expression_shapes/smile_L.obj"))
      << "an edited shape must change its hash";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace facefarm::reliability
