// Malformed glTF accessors, buffer views and buffers (found by tests/fuzz/fuzz_gltf):
// each must be one located InputError naming the accessor, never an out-of-range
// exception, an out-of-bounds read, a wrapped size or an undefined float->int cast.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "anim/core/input_error.h"
#include "anim/import/mesh_io.h"

namespace fa = facefarm::anim;

namespace {

// One triangle: 3 float VEC3 positions (36 bytes) then 3 unsigned-short indices (6 bytes).
const std::string kBuffer =
    R"("buffers":[{"byteLength":42,"uri":"data:application/octet-stream;base64,)"
    R"(AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIA"}],)";
const std::string kViews =
    R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],)";
const std::string kAccessors =
    R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","max":[1,1,0],"min":[0,0,0]},)"
    R"({"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}]})";
const std::string kHead =
    R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
    R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],)";

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

std::filesystem::path write_gltf(const std::string& name, const std::string& json) {
  const auto dir = std::filesystem::temp_directory_path() / ("facefarm_gltf_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p, std::ios::binary) << json;
  return p;
}

struct Case {
  const char* name;
  std::string json;
  std::string message;  // InputError::what() after "<file>: "
};

std::vector<Case> cases() {
  const std::string good = kHead + kBuffer + kViews + kAccessors;
  const std::string pos = R"({"bufferView":0,"componentType":5126,"count":3,)";
  return {
      // The fuzzer's crash: no "buffers" at all (was std::out_of_range from vector::at).
      {"no_buffer", kHead + kViews + kAccessors,
       "meshes[0].primitives[0].POSITION: accessor 0: buffer view 0 names buffer 0; the file has 0 buffer(s)"},
      {"view_buffer_out_of_range", replaced(good, R"({"buffer":0,"byteOffset":0)", R"({"buffer":7,"byteOffset":0)"),
       "meshes[0].primitives[0].POSITION: accessor 0: buffer view 0 names buffer 7; the file has 1 buffer(s)"},
      // 2^62 VEC3 floats: (count - 1) * 12 + 12 wraps to 0 bytes (was an allocation of 2^62 ints).
      {"count_wraps_the_size", replaced(good, pos, R"({"bufferView":0,"componentType":5126,"count":4611686018427387904,)"),
       "meshes[0].primitives[0].POSITION: accessor 0: 4611686018427387904 element(s) of 12 byte(s) do not fit "
       "in buffer view 0 (36 bytes from offset 0)"},
      // byteOffset 2^64 - 16: offset + length wraps (was a read 16 bytes before the buffer).
      {"view_offset_wraps", replaced(good, R"("byteOffset":0,"byteLength":36)", R"("byteOffset":18446744073709551600,"byteLength":36)"),
       "meshes[0].primitives[0].POSITION: accessor 0: buffer view 0 (36 bytes from offset 18446744073709551600) "
       "lies outside buffer 0 (42 bytes)"},
      {"accessor_offset_past_view", replaced(good, pos, R"({"bufferView":0,"byteOffset":40,"componentType":5126,"count":3,)"),
       "meshes[0].primitives[0].POSITION: accessor 0: 3 element(s) of 12 byte(s) do not fit in buffer view 0 "
       "(36 bytes from offset 40)"},
      // A SCALAR accessor as texture coordinates (was a read of v past the last element).
      {"scalar_uvs", replaced(good, R"("attributes":{"POSITION":0})", R"("attributes":{"POSITION":0,"TEXCOORD_0":1})"),
       "meshes[0].primitives[0].TEXCOORD_0: expected VEC2 texture coordinates (float, or normalised unsigned byte/short)"},
      // Float VEC3 positions as indices (a float index of 1e30 was an undefined cast).
      {"float_indices", replaced(good, R"("indices":1)", R"("indices":0)"),
       "meshes[0].primitives[0].indices: expected SCALAR indices of unsigned byte, short or int"},
      {"morph_target_of_bytes",
       replaced(replaced(good, R"("indices":1)", R"("indices":1,"targets":[{"POSITION":2}])"), R"("type":"SCALAR"}])",
                R"("type":"SCALAR"},{"bufferView":0,"componentType":5121,"count":3,"type":"VEC3"}])"),
       "meshes[0].primitives[0].targets[0].POSITION: expected one float VEC3 delta per vertex"},
  };
}

}  // namespace

TEST(GltfAccessors, TheWellFormedTriangleReads) {
  const auto m = fa::read_gltf(write_gltf("good.gltf", kHead + kBuffer + kViews + kAccessors));
  EXPECT_EQ(m.positions.size(), 3u);
  EXPECT_EQ(m.face_sizes.size(), 1u);
}

// Buffer views at odd byte offsets (out of the glTF spec, but seen in the wild and by
// fuzz_gltf): the values are read exactly, without a misaligned float or short load
// (which UBSan, in scripts/test-sanitizers and the fuzzer, reports as undefined behaviour).
TEST(GltfAccessors, UnalignedBufferViewsReadTheirValues) {
  const std::string buffer =  // 1 pad byte, 3 float VEC3 (0,0,0) (0.25,0,0) (0,0.5,0), indices 0 1 2
      R"("buffers":[{"byteLength":43,"uri":"data:application/octet-stream;base64,)"
      R"(AAAAAAAAAAAAAAAAAAAAgD4AAAAAAAAAAAAAAAAAAAA/AAAAAAAAAQACAA=="}],)";
  const std::string views =
      R"("bufferViews":[{"buffer":0,"byteOffset":1,"byteLength":36},{"buffer":0,"byteOffset":37,"byteLength":6}],)";
  const auto m = fa::read_gltf(write_gltf("unaligned.gltf", kHead + buffer + views + kAccessors));
  ASSERT_EQ(m.positions.size(), 3u);
  EXPECT_EQ(m.positions[1].x, 0.25);
  EXPECT_EQ(m.positions[2].y, 0.5);
  EXPECT_EQ(m.face_indices, (std::vector<int>{0, 1, 2}));
}

TEST(GltfAccessors, MalformedAccessorsAreLocatedInputErrors) {
  for (const auto& c : cases()) {
    const auto file = write_gltf(std::string(c.name) + ".gltf", c.json);
    try {
      fa::read_gltf(file);
      ADD_FAILURE() << c.name << ": read without an error";
    } catch (const facefarm::InputError& e) {
      EXPECT_EQ(std::string(e.what()), file.string() + ": " + c.message) << c.name;
    } catch (const std::exception& e) {
      ADD_FAILURE() << c.name << ": not an InputError: " << e.what();
    }
  }
}
