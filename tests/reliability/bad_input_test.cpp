// The catalogue of bad inputs, end to end through the facefarm binary: each case is a set
// of input files and a command line, and the exact one line it must print. Every case
// exits 2 and writes nothing (no output folder appears). Together with
// tests/scene/scene_parser_test.cpp (42 cases) and tests/cli/cli_test.cpp (14) this is
// the catalogue README "Guarantees" refers to.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "tests/reliability/process_util.h"

namespace facefarm::reliability {
namespace {

using namespace std::string_literals;  // "..."s keeps embedded NUL bytes

struct BadInput {
  const char* name;
  std::vector<std::pair<std::string, std::string>> files;  // written into the scratch folder
  std::vector<std::string> args;                           // "{dir}" = the scratch folder
  std::string expected;                                    // stderr, "{dir}" replaced
};

std::string expand(std::string s, const std::string& dir) {
  for (std::size_t p; (p = s.find("{dir}")) != std::string::npos;) s.replace(p, 5, dir);
  return s;
}

const std::string kObjScene = "[face]\nsource = \"obj\"\nmesh = \"m.obj\"\n";
const std::string kGltfScene = "[face]\nsource = \"gltf\"\nmesh = \"m.gltf\"\n";
const std::string kEmotionsScene = "[animation]\nemotions_table = \"e.toml\"\n";
const std::string kTablePrefix = "[neutral]\naction_units = []\nt_d = 0.05\nt_s = 0.1\n[joy]\nt_d = 0.1\nt_s = 0.1\n";
const std::vector<std::string> kRender = {"render", "{dir}/s.toml", "--out", "{dir}/out"};
std::vector<std::string> render_with(std::vector<std::string> extra) {
  std::vector<std::string> a = kRender;
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
const std::string kRangeHelp = "--frames: expected a frame range like 1-100, 1-100x2 or 1,5,10-20; ";
const std::string kEmotions = "emotions.toml defines anger, disgust, fear, joy, neutral, sadness, surprise";

const std::vector<BadInput>& catalogue() {
  static const std::vector<BadInput> cases = {
      // Output confinement: a scene file writes only below the working folder.
      {"dir_absolute", {{"s.toml", "[output]\ndirectory = \"/tmp/elsewhere\"\n"}}, {"render", "{dir}/s.toml"},
       "{dir}/s.toml:2:13: output.directory: expected a folder relative to the working folder (a scene file writes "
       "only below it; use --out for another place), got \"/tmp/elsewhere\""},
      {"dir_parent", {{"s.toml", "[output]\ndirectory = \"../up\"\n"}}, {"render", "{dir}/s.toml"},
       "{dir}/s.toml:2:13: output.directory: expected a folder without \"..\" (a scene file writes only below the "
       "working folder; use --out for another place), got \"../up\""},
      {"dir_inner_parent", {{"s.toml", "[output]\ndirectory = \"out/../../b\"\n"}}, {"render", "{dir}/s.toml"},
       "{dir}/s.toml:2:13: output.directory: expected a folder without \"..\" (a scene file writes only below the "
       "working folder; use --out for another place), got \"out/../../b\""},
      {"dir_control", {{"s.toml", "[output]\ndirectory = \"out\\tx\"\n"}}, {"render", "{dir}/s.toml"},
       "{dir}/s.toml:2:13: output.directory: expected a path without control characters, got byte 0x09"},
      {"shot_slash", {{"s.toml", "[output]\nshot = \"a/b\"\n"}}, kRender,
       "{dir}/s.toml:2:8: output.shot: expected a non-empty name without spaces or slashes, not starting with '.'"},
      {"shot_backslash", {{"s.toml", "[output]\nshot = 'a\\b'\n"}}, kRender,
       "{dir}/s.toml:2:8: output.shot: expected a non-empty name without spaces or slashes, not starting with '.'"},
      {"shot_hidden", {{"s.toml", "[output]\nshot = \".hidden\"\n"}}, kRender,
       "{dir}/s.toml:2:8: output.shot: expected a non-empty name without spaces or slashes, not starting with '.'"},
      {"name_nul", {{"s.toml", "[output]\nname = \"x\\u0000y\"\n"}}, kRender,
       "{dir}/s.toml:2:8: output.name: expected a name without control characters, got byte 0x00"},
      {"name_newline", {{"s.toml", "[output]\nname = \"x\\ny\"\n"}}, kRender,
       "{dir}/s.toml:2:8: output.name: expected a name without control characters, got byte 0x0a"},
      {"set_shot_parent", {{"s.toml", ""}}, render_with({"--set", "output.shot=../x"}),
       "--set: output.shot: expected a non-empty name without spaces or slashes, not starting with '.'"},
      // Timing reached through overrides.
      {"set_td_ts", {{"s.toml", "[[animation.overrides]]\nbone = \"jaw\"\nt_d = 0.5\n"}},
       render_with({"--set", "animation.overrides[0].t_s=0.6"}),
       "--set: animation.overrides[0].t_s: t_d + t_s must be < 1 (movement time t_c = 1 - t_d - t_s > 0), got t_d = "
       "0.5 and t_s = 0.6"},
      {"segment_td_ts",
       {{"s.toml", "[[animation.timeline]]\nto = \"joy\"\n[[animation.timeline.overrides]]\ngroup = 3\nt_d = 0.7\nt_s = 0.3\n"}},
       kRender,
       "{dir}/s.toml:6:7: animation.timeline[0].overrides[0].t_s: t_d + t_s must be < 1 (movement time t_c = 1 - "
       "t_d - t_s > 0), got t_d = 0.7 and t_s = 0.3"},
      {"set_alpha", {{"s.toml", "[[animation.timeline]]\nto = \"joy\"\n"}},
       render_with({"--set", "animation.timeline[0].alpha=11"}),
       "--set: animation.timeline[0].alpha: expected a number in [0, 10], got 11"},
      // Unknown names: emotions, AUs, bones, groups, sides, coordinates.
      {"emotion_unknown", {{"s.toml", "[[animation.timeline]]\nto = \"happiness\"\n"}}, kRender,
       "{dir}/s.toml:1:1: timeline[0].to: unknown emotion \"happiness\"; " + kEmotions},
      {"blend_unknown", {{"s.toml", "[[animation.timeline]]\nto = { joy = 0.5, glee = 0.5 }\n"}}, kRender,
       "{dir}/s.toml:1:1: timeline[0].to: unknown emotion \"glee\"; " + kEmotions},
      {"au_unknown", {{"s.toml", "[[animation.timeline]]\naction_units = [\"99C\"]\n"}}, kRender,
       "{dir}/s.toml:1:1: timeline[0].action_units: unknown action unit 99 in \"99C\"; action_units.toml defines AUs "
       "1 2 4 5 6 7 9 10 11 12 14 15 16 17 18 20 22 23 24 25 26 27 28 29 33 45"},
      {"au_letter", {{"s.toml", "[[animation.timeline]]\naction_units = [\"12Z\"]\n"}}, kRender,
       "{dir}/s.toml:1:1: timeline[0].action_units: bad action unit \"12Z\": intensity must be a letter A-E; "
       "expected [L|R]number[A-E], e.g. \"12\", \"12C\", \"L12B\""},
      {"au_unsided", {{"s.toml", "[[animation.timeline]]\naction_units = [\"L26B\"]\n"}}, kRender,
       "{dir}/s.toml:1:1: timeline[0].action_units: AU26 (Jaw Drop) acts on the midline and cannot be scored on one "
       "side (\"L26B\"); drop the L/R prefix"},
      {"override_emotion", {{"s.toml", "[[animation.overrides]]\nemotion = \"rage\"\nt_d = 0.1\n"}}, kRender,
       "{dir}/s.toml:1:1: overrides.emotion: unknown emotion \"rage\"; " + kEmotions},
      {"override_coordinate", {{"s.toml", "[[animation.overrides]]\ncoordinate = \"w\"\nt_d = 0.1\n"}}, kRender,
       "{dir}/s.toml:2:14: animation.overrides[0].coordinate: expected one of \"x\", \"y\", \"z\" or \"all\", got \"w\""},
      {"segment_override_bone",
       {{"s.toml", "[[animation.timeline]]\nto = \"joy\"\n[[animation.timeline.overrides]]\nbone = \"nose\"\nt_d = 0.1\n"}},
       kRender,
       "{dir}/s.toml:4:8: animation.timeline[0].overrides[0].bone: expected one of the 21 bone names (e.g. "
       "\"lip.corner.l\"), got \"nose\""},
      // User tables: syntax errors located in that file, unknown names inside them.
      {"emotions_table_syntax", {{"s.toml", kEmotionsScene}, {"e.toml", "[joy\nt_d = 1\n"}}, kRender,
       "{dir}/e.toml:1:5: TOML syntax error: Error while parsing table header: expected ']', saw '\\n'"},
      {"au_table_syntax", {{"s.toml", "[animation]\naction_units_table = \"a.toml\"\n"}, {"a.toml", "[AU1]\nname = \"x\n"}},
       kRender,
       "{dir}/a.toml:2:10: TOML syntax error: Error while parsing string: unescaped control characters other than "
       "TAB (U+0009) are explicitly prohibited"},
      {"au_table_bone",
       {{"s.toml", "[animation]\naction_units_table = \"a.toml\"\n"},
        {"a.toml", "[AU1]\nname = \"Inner\"\nsided = true\n\"brow.middle\" = [0, 0, 0.1]\n"}},
       kRender,
       "{dir}/a.toml:4:17: AU1.brow.middle: unknown key; expected name, sided or one of the 21 bone names (e.g. "
       "\"lip.corner.l\")"},
      {"emotions_table_side",
       {{"s.toml", kEmotionsScene}, {"e.toml", kTablePrefix + "action_units = [\"12E\"]\ntiming = [ { side = \"up\", t_d = 0.2 } ]\n"}},
       kRender, "{dir}/e.toml:9:21: joy.timing[0].side: expected \"left\", \"right\" or \"midline\", got \"up\""},
      {"emotions_table_bone",
       {{"s.toml", kEmotionsScene}, {"e.toml", kTablePrefix + "action_units = [\"12E\"]\ntiming = [ { bone = \"nose\", t_d = 0.2 } ]\n"}},
       kRender,
       "{dir}/e.toml:9:21: joy.timing[0].bone: expected one of the 21 bone names (e.g. \"lip.corner.l\"), got \"nose\""},
      {"emotions_table_group",
       {{"s.toml", kEmotionsScene}, {"e.toml", kTablePrefix + "action_units = [\"12E\"]\ntiming = [ { group = 12, t_d = 0.2 } ]\n"}},
       kRender, "{dir}/e.toml:9:22: joy.timing[0].group: expected a group number 1..8 (Fig. 5)"},
      {"emotions_table_au", {{"s.toml", kEmotionsScene}, {"e.toml", kTablePrefix + "action_units = [\"77E\"]\n"}}, kRender,
       "{dir}/e.toml:8:16: joy.action_units: unknown action unit 77 in \"77E\"; action_units.toml defines AUs 1 2 4 5 "
       "6 7 9 10 11 12 14 15 16 17 18 20 22 23 24 25 26 27 28 29 33 45"},
      {"emotions_table_missing", {{"s.toml", "[animation]\nemotions_table = \"nope.toml\"\n"}}, kRender,
       "{dir}/s.toml:2:18: animation.emotions_table: expected an existing file, \"{dir}/nope.toml\" not found"},
      // Meshes: empty, truncated, corrupt, out-of-range, non-finite, non-manifold, degenerate.
      {"obj_empty", {{"s.toml", kObjScene}, {"m.obj", ""}}, kRender, "{dir}/m.obj: f: the OBJ file has no faces"},
      {"obj_truncated", {{"s.toml", kObjScene}, {"m.obj", "v 0 0 0\nv 1 0 0\nv 1 1"}}, kRender,
       "{dir}/m.obj:3: v: expected 3 coordinates"},
      {"obj_binary", {{"s.toml", kObjScene}, {"m.obj", "\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0"s}}, kRender,
       "{dir}/m.obj:3: f: the OBJ file has no faces"},
      {"obj_index_range", {{"s.toml", kObjScene}, {"m.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 9\n"}}, kRender,
       "{dir}/m.obj:4: f: vertex index 9 out of range (the file has 3 vertices so far)"},
      {"obj_nan", {{"s.toml", kObjScene}, {"m.obj", "v 0 0 0\nv nan 0 0\nv 1 1 0\nf 1 2 3\n"}}, kRender,
       "{dir}/m.obj:2: v: expected a finite number, got \"nan\""},
      {"obj_inf", {{"s.toml", kObjScene}, {"m.obj", "v 0 0 0\nv 1 0 0\nv 1 inf 0\nf 1 2 3\n"}}, kRender,
       "{dir}/m.obj:3: v: expected a finite number, got \"inf\""},
      {"obj_non_manifold",
       {{"s.toml", kObjScene}, {"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n"}},
       kRender, "{dir}/m.obj:8: f: the edge between vertices 1 and 2 joins more than two faces (non-manifold)"},
      {"obj_zero_area", {{"s.toml", kObjScene}, {"m.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"}}, kRender,
       "{dir}/m.obj:4: f: a face of zero area (its corners are collinear or coincide)"},
      {"glb_corrupt", {{"s.toml", "[face]\nsource = \"gltf\"\nmesh = \"m.glb\"\n"}, {"m.glb", "glTF\x02\0\0\0garbage"s}},
       kRender, "{dir}/m.glb: mesh: not a readable glTF 2.0 file: Too short data size for glTF Binary."},
      {"gltf_empty", {{"s.toml", kGltfScene}, {"m.gltf", ""}}, kRender,
       "{dir}/m.gltf: mesh: not a readable glTF 2.0 file: Failed to read file: {dir}/m.gltf: File is empty : "
       "{dir}/m.gltf"},
      {"gltf_truncated", {{"s.toml", kGltfScene}, {"m.gltf", "{\"asset\":{\"version\":\"2.0\"},\"meshes\":[{\"primitives\":["}},
       kRender,
       "{dir}/m.gltf: mesh: not a readable glTF 2.0 file: [json.exception.parse_error.101] parse error at line 1, "
       "column 53: syntax error while parsing value - unexpected end of input; expected '[', '{', or a literal"},
      {"landmarks_file_bone",
       {{"s.toml", kObjScene + "landmarks_file = \"l.toml\"\n"}, {"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"},
        {"l.toml", "[landmarks]\nnose = 3\n"}},
       kRender, "{dir}/l.toml:2:8: landmarks.nose: unknown bone name; expected one of the 21 bones"},
      {"landmarks_file_syntax",
       {{"s.toml", kObjScene + "landmarks_file = \"l.toml\"\n"}, {"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"},
        {"l.toml", "[landmarks\n"}},
       kRender, "{dir}/l.toml:1:11: landmarks: Error while parsing table header: expected ']', saw '\\n'"},
      // Environment maps: zero-sized, corrupt.
      {"env_zero_size", {{"s.toml", "[environment]\ntype = \"map\"\nmap = \"e.exr\"\n"}, {"e.exr", ""}}, kRender,
       "{dir}/e.exr: environment.map: a readable lat-long .exr or .hdr image (empty or unreadable file)"},
      {"env_corrupt_exr", {{"s.toml", "[environment]\ntype = \"map\"\nmap = \"e.exr\"\n"}, {"e.exr", "v/1\x01\x02\0\0garbage"s}},
       kRender,
       "{dir}/e.exr: environment.map: a readable lat-long .exr or .hdr image (Cannot read image "
       "file \"{dir}/e.exr\". The file format version number's flag field contains unrecognized flags.)"},
      {"env_truncated_hdr",
       {{"s.toml", "[environment]\ntype = \"map\"\nmap = \"e.hdr\"\n"}, {"e.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X"}},
       kRender, "{dir}/e.hdr: environment.map: a readable lat-long .exr or .hdr image (expected a \"-Y <height> +X <width>\" "
       "size line, got \"-Y 4 +X\")"},
      // Frame ranges and chunks.
      {"frames_empty", {{"s.toml", ""}}, render_with({"--frames", ""}),
       "--frames: expected a frame range, got an empty string (see facefarm --help)"},
      {"frames_step_zero", {{"s.toml", ""}}, render_with({"--frames", "0-4x0"}),
       kRangeHelp + "\"0-4x0\" needs a step >= 1 after 'x'"},
      {"frames_empty_item", {{"s.toml", ""}}, render_with({"--frames", "1,,2"}),
       kRangeHelp + "\"\" does not start with a frame number"},
      {"output_frames", {{"s.toml", "[output]\nframes = \"abc\"\n"}}, kRender,
       "output.frames: expected a frame range like 1-100, 1-100x2 or 1,5,10-20; \"abc\" does not start with a frame "
       "number"},
      {"chunk_k_above_n", {{"s.toml", ""}}, render_with({"--chunk", "3/2"}),
       "--chunk: expected K/N with 1 <= K <= N (e.g. 3/10), got \"3/2\""},
      {"chunk_zero", {{"s.toml", ""}}, render_with({"--chunk", "0/4"}),
       "--chunk: expected K/N with 1 <= K <= N (e.g. 3/10), got \"0/4\""},
      {"chunk_empty", {{"s.toml", ""}}, render_with({"--frames", "0-1", "--chunk", "1/3"}),
       "--chunk: chunk 1/3 of 2 frame(s) is empty; expected N <= 2"},
      // Other keys and the files themselves.
      {"tile_size", {{"s.toml", "[render]\ntile_size = 2\n"}}, kRender,
       "{dir}/s.toml:2:13: render.tile_size: expected an integer in [4, 256], got 2"},
      {"units_zero", {{"s.toml", "[face]\nunits_to_metres = 0\n"}}, kRender,
       "{dir}/s.toml:2:19: face.units_to_metres: expected a number in [1e-06, 1000], got 0"},
      {"seed_negative", {{"s.toml", "[render]\nseed = -1\n"}}, kRender,
       "{dir}/s.toml:2:8: render.seed: expected an integer in [0, 9223372036854775807], got -1"},
      {"res_zero", {{"s.toml", ""}}, render_with({"--res", "0x10"}),
       "--set: render.resolution: expected width and height in [1, 16384] pixels"},
      {"set_bad_index", {{"s.toml", ""}}, render_with({"--set", "lights[x].intensity=1"}),
       "--set: lights[x].intensity=1: expected an integer array index"},
      {"sphere_width", {{"s.toml", "[[lights]]\ntype = \"sphere\"\nwidth = 1\n"}}, kRender,
       "{dir}/s.toml:3:9: lights[0].width: not used by a sphere light (only by rect)"},
      {"scene_binary", {{"s.toml", "\0\x01\x02"s}}, kRender,
       "{dir}/s.toml:1:1: TOML syntax error: Error while parsing root table: expected keys, tables, whitespace or "
       "comments, saw '\\u0000'"},
      {"scene_is_folder", {}, {"render", "{dir}", "--out", "{dir}/out"},
       "{dir}: cannot read the scene file (no such file)"},
  };
  return cases;
}

class BadInputCatalogue : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputCatalogue, ExitsTwoWithItsOneLineAndWritesNothing) {
  const BadInput& c = GetParam();
  const fs::path dir = scratch_dir("bad");
  for (const auto& [name, content] : c.files) std::ofstream(dir / name, std::ios::binary) << content;
  std::vector<std::string> args;
  for (const auto& a : c.args) args.push_back(expand(a, dir.string()));
  // Run from the scratch folder: a relative output.directory would land there.
  const ProcessResult r = run_facefarm(dir, args, {.cwd = dir});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err, "facefarm: error: " + expand(c.expected, dir.string()) + "\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
  EXPECT_FALSE(fs::exists(dir / "output"));  // the default output root
  EXPECT_FALSE(fs::exists("/tmp/elsewhere"));
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInputCatalogue, ::testing::ValuesIn(catalogue()),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(BadInputCatalogue, HasAtLeastFiftyEntries) {
  // With the 42 scene-parser and 14 CLI cases the catalogue exceeds the 60 asked for.
  EXPECT_GE(catalogue().size(), 50u);
}

}  // namespace
}  // namespace facefarm::reliability
