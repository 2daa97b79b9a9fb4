#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "anim/core/input_error.h"
#include "anim/import/mesh_io.h"
#include "anim/rig/rig.h"
#include "rig_test_util.h"

namespace fa = facefarm::anim;
using facefarm::InputError;
using facefarm::Vec3;

namespace {

std::filesystem::path temp_file(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / ("facefarm_rig_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}

// Two quads sharing an edge, two materials, UVs, normals, a negative index.
const char* kTwoQuads =
    "# test\n"
    "mtllib x.mtl\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "vn 0 0 1\n"
    "usemtl Skin\n"
    "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
    "usemtl Lips\n"
    "f 2/1/1 5/2/1 6/3/1 -4/4/1\n";

}  // namespace

TEST(MeshIo, ObjReadsPolygonsMaterialsUvsAndRelativeIndices) {
  const auto m = fa::read_obj(temp_file("two_quads.obj", kTwoQuads));
  ASSERT_EQ(m.positions.size(), 6u);
  ASSERT_EQ(m.face_sizes, (std::vector<int>{4, 4}));
  EXPECT_EQ(m.face_indices, (std::vector<int>{0, 1, 2, 3, 1, 4, 5, 2}));  // -4 of 6 = vertex 3 (1-based)
  EXPECT_EQ(m.face_uv_indices, (std::vector<int>{0, 1, 2, 3, 0, 1, 2, 3}));
  EXPECT_EQ(m.group_names, (std::vector<std::string>{"Skin", "Lips"}));
  EXPECT_EQ(m.group_lines, (std::vector<int>{14, 16}));
  EXPECT_EQ(m.face_groups, (std::vector<int>{0, 1}));
  EXPECT_EQ(m.uvs.size(), 8u);
  EXPECT_EQ(m.normals.size(), 1u);
}

TEST(MeshIo, ObjFaceIndexOutOfRangeNamesFileAndLine) {
  const auto p = temp_file("bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 7\n");
  try {
    fa::read_obj(p);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, p.string());
    EXPECT_EQ(e.where().line, 5);
    EXPECT_NE(std::string(e.what_expected()).find("out of range"), std::string::npos) << e.what_expected();
  }
}

TEST(MeshIo, ObjBadNumberAndDegenerateFaceAreErrors) {
  EXPECT_THROW(fa::read_obj(temp_file("bad_num.obj", "v 0 0 zero\n")), InputError);
  EXPECT_THROW(fa::read_obj(temp_file("degenerate.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 2\n")), InputError);
  EXPECT_THROW(fa::read_obj(temp_file("missing.obj", "")), InputError);
  EXPECT_THROW(fa::read_obj("/nonexistent/head.obj"), InputError);
}

TEST(MeshIo, AxisConversionMapsYUpPlusZForwardToFaceFrame) {
  fa::FaceSpec s;
  s.up_axis = "y";
  s.forward_axis = "+z";
  s.units_to_metres = 0.01;
  const auto a = fa::axis_conversion(s);
  // File +X (viewer's right = subject's left) -> +X; +Y up -> +Z; +Z out of face -> -Y.
  const Vec3 x = a.apply({100, 0, 0}), y = a.apply({0, 100, 0}), z = a.apply({0, 0, 100});
  EXPECT_NEAR(x.x, 1, 1e-12);
  EXPECT_NEAR(y.z, 1, 1e-12);
  EXPECT_NEAR(z.y, -1, 1e-12);
  s.forward_axis = "-y";  // parallel to up
  EXPECT_THROW(fa::axis_conversion(s), InputError);
}

TEST(MeshIo, GltfTrianglesAreWeldedAcrossUvSeams) {
  // Two triangles of a unit square whose shared edge is split (4 + 2 duplicated
  // vertices, as glTF exporters do at UV seams); base64 buffer in a data URI.
  const float pos[6][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}};
  const float uv[6][2] = {{0, 0}, {1, 0}, {1, 1}, {0.5f, 0.5f}, {0, 1}, {0.5f, 0}};
  std::string bytes(reinterpret_cast<const char*>(pos), sizeof pos);
  bytes.append(reinterpret_cast<const char*>(uv), sizeof uv);
  static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string enc;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned n = (unsigned char)bytes[i] << 16 | (i + 1 < bytes.size() ? (unsigned char)bytes[i + 1] << 8 : 0) |
                       (i + 2 < bytes.size() ? (unsigned char)bytes[i + 2] : 0);
    enc += b64[n >> 18 & 63];
    enc += b64[n >> 12 & 63];
    enc += i + 1 < bytes.size() ? b64[n >> 6 & 63] : '=';
    enc += i + 2 < bytes.size() ? b64[n & 63] : '=';
  }
  const std::string json = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
    "nodes":[{"mesh":0,"translation":[0,0,2]}],
    "materials":[{"name":"Skin"}],
    "meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"material":0}]}],
    "buffers":[{"byteLength":120,"uri":"data:application/octet-stream;base64,)" + enc + R"("}],
    "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":72},{"buffer":0,"byteOffset":72,"byteLength":48}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":6,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
                 {"bufferView":1,"componentType":5126,"count":6,"type":"VEC2"}]})";
  const auto m = fa::read_gltf(temp_file("square.gltf", json));
  EXPECT_EQ(m.positions.size(), 4u);  // 6 file vertices, 2 duplicates welded
  EXPECT_EQ(m.face_sizes.size(), 2u);
  EXPECT_EQ(m.file_vertex_to_welded.size(), 6u);
  EXPECT_EQ(m.file_vertex_to_welded[3], m.file_vertex_to_welded[2]);
  EXPECT_EQ(m.file_vertex_to_welded[5], m.file_vertex_to_welded[0]);
  EXPECT_DOUBLE_EQ(m.positions[0].z, 2.0);  // node translation applied
  EXPECT_EQ(m.group_names, (std::vector<std::string>{"Skin"}));
  EXPECT_FLOAT_EQ(m.uvs[2 * 3 + 1], 0.5f);  // glTF v flipped: 1 - 0.5
}

TEST(MeshIo, MissingLandmarkNamesTheBone) {
  fa::FaceSpec s;
  s.source = "obj";
  s.landmark_vertices["jaw"] = 0;
  try {
    fa::read_landmarks(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "landmarks.brow.inner.l");
    EXPECT_NE(e.what_expected().find("brow.inner.l"), std::string::npos);
  }
}

TEST(MeshIo, IctHeadImportsWithPartsLandmarksAndEyes) {
  FACEFARM_REQUIRE_ICT();
  fa::FaceSpec spec = facefarm::test::ict_face_spec();
  spec.part_map["M_EyeLashes"] = "other";  // the scene leaves them out; test that path too
  const fa::FaceModel m = fa::import_face(spec);
  std::map<std::string, const fa::CageMesh*> by_name;
  for (const auto& c : m.meshes) by_name[c.name] = &c;
  ASSERT_EQ(m.meshes[0].name, "skin");
  // Face (9409 v, 9230 f) + head/neck, mouth and eye sockets (1839+2046+384+384 v,
  // 1914+2082+404+404 f): one connected piece in the file.
  EXPECT_EQ(m.meshes[0].positions.size(), 9409u + 1839 + 2046 + 384 + 384);
  EXPECT_EQ(m.meshes[0].face_count(), 9230u + 1914 + 2082 + 404 + 404);
  // The mouth socket (README polygons 11144-13225) is mouth interior by face range.
  const auto& sp = m.meshes[0].face_parts;
  EXPECT_EQ(std::count(sp.begin(), sp.end(), fa::SurfacePart::MouthInterior), 13226 - 11144);
  ASSERT_TRUE(by_name.count("eyes") && by_name.count("teeth.upper") && by_name.count("teeth.lower") &&
              by_name.count("mouth") && by_name.count("other"));
  EXPECT_EQ(by_name["eyes"]->positions.size(), 2u * 1570);
  EXPECT_EQ(by_name["eyes"]->motion, fa::CageMesh::Motion::Rigid);
  EXPECT_EQ(by_name["teeth.lower"]->motion, fa::CageMesh::Motion::Jaw);
  // Teeth: 16 upper (17039..19246) and 16 lower (19247..21450) in the README.
  EXPECT_EQ(by_name["teeth.upper"]->positions.size(), 19247u - 17039);
  EXPECT_EQ(by_name["teeth.lower"]->positions.size(), 21451u - 19247);
  EXPECT_EQ(by_name["mouth"]->positions.size(), 2977u);
  EXPECT_EQ(by_name["other"]->positions.size(), 2u * 684);  // eyelashes; overlays are "none"
  EXPECT_FALSE(by_name["other"]->subdivide);
  // The wrapping iris ball is split by angle into pupil, iris and sclera.
  const auto& ep = by_name["eyes"]->face_parts;
  for (auto part : {fa::SurfacePart::Pupil, fa::SurfacePart::Iris, fa::SurfacePart::Sclera, fa::SurfacePart::Cornea})
    EXPECT_GT(std::count(ep.begin(), ep.end(), part), 10) << fa::surface_part_name(part);
  // Eyeball centres by sphere fit: symmetric, about 6.4 cm apart (adult IPD 5.5-7.5 cm).
  EXPECT_NEAR(m.eye_centre_l.x, -m.eye_centre_r.x, 1e-4);
  EXPECT_GT(m.reference_length_m, 0.058);
  EXPECT_LT(m.reference_length_m, 0.070);
  // Landmarks in the face frame: lips below the eyes, in front (-Y), the jaw lowest.
  const auto L = [&](const char* n) { return m.landmarks[*fa::bone_index(n)]; };
  EXPECT_GT(L("brow.outer.l").x, 0.03);
  EXPECT_LT(L("brow.outer.r").x, -0.03);
  EXPECT_GT(L("brow.inner.l").z, L("upperlid.l").z);
  EXPECT_GT(L("upperlid.l").z, L("lowerlid.l").z);
  EXPECT_GT(L("lip.upper").z, L("lip.bottom").z);
  EXPECT_LT(L("jaw").z, L("lip.bottom").z);
  EXPECT_LT(L("lip.upper").y, -0.02);  // in front of the eye centres
  // File vertex 966 (the chin, MP68 point 8) lies on the midline x = 0.
  EXPECT_NEAR(L("jaw").x, 0.0, 1e-9);
}

TEST(MeshIo, UnmappedMaterialIsAnErrorWithTheUsemtlLine) {
  FACEFARM_REQUIRE_ICT();
  fa::FaceSpec s = facefarm::test::ict_face_spec();
  s.part_map.erase("M_Teeth");
  try {
    fa::import_face(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 72666);  // `usemtl M_Teeth` in generic_neutral_mesh.obj
    EXPECT_NE(e.what_expected().find("M_Teeth"), std::string::npos);
  }
}

TEST(MeshIo, LandmarkOffTheSkinIsAnErrorNamingTheBone) {
  FACEFARM_REQUIRE_ICT();
  fa::FaceSpec s = facefarm::test::ict_face_spec();
  s.landmark_positions["jaw"] = {0, -7.5671, 30.0};  // 20 cm in front of the chin (cm)
  try {
    fa::import_face(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "landmarks.jaw");
    EXPECT_NE(e.what_expected().find("mm from the skin surface"), std::string::npos) << e.what_expected();
  }
  s = facefarm::test::ict_face_spec();
  s.landmark_vertices["jaw"] = 26719;  // one past the last vertex
  EXPECT_THROW(fa::import_face(s), InputError);
}

TEST(MeshIo, PartRangeOutOfRangeIsAnError) {
  FACEFARM_REQUIRE_ICT();
  fa::FaceSpec s = facefarm::test::ict_face_spec();
  s.part_ranges.push_back({0, 26384, "mouth", {}});  // faces are 0..26383
  EXPECT_THROW(fa::import_face(s), InputError);
}

// Defect 6 of issue 8: the eye sides were decided by the sign of X before the mesh was
// re-centred, so a head placed off the origin put both eyes on one side (and silently
// fell back to guessed centres, scaling every offset). The same head shifted 8 cm in X
// must import to the same face frame.
TEST(MeshIo, IctHeadShiftedInXKeepsItsEyesAndItsScale) {
  FACEFARM_REQUIRE_ICT();
  const fa::FaceSpec spec = facefarm::test::ict_face_spec();
  std::ifstream in(spec.mesh_path);
  std::ostringstream shifted;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("v ", 0) == 0) {
      std::istringstream v(line.substr(2));
      double x, y, z;
      v >> x >> y >> z;
      shifted << "v " << (x + 8.0) << ' ' << y << ' ' << z << '\n';  // file units: cm
    } else {
      shifted << line << '\n';
    }
  }
  fa::FaceSpec moved = spec;
  moved.mesh_path = temp_file("ict_shifted.obj", shifted.str());
  const fa::FaceModel a = fa::import_face(spec);
  const fa::FaceModel b = fa::import_face(moved);
  EXPECT_NEAR(b.reference_length_m, a.reference_length_m, 1e-6);
  EXPECT_NEAR(length(b.eye_centre_l - a.eye_centre_l), 0.0, 1e-6);
  EXPECT_NEAR(length(b.eye_centre_r - a.eye_centre_r), 0.0, 1e-6);
  for (int i = 0; i < fa::kBoneCount; ++i) EXPECT_NEAR(length(b.landmarks[i] - a.landmarks[i]), 0.0, 1e-6) << i;
}

// A head whose eye parts are present but cannot be fitted on both sides is an input
// error naming the eye parts, not a silent guess.
TEST(MeshIo, EyePartsOnOneSideOnlyAreAnError) {
  FACEFARM_REQUIRE_ICT();
  fa::FaceSpec s = facefarm::test::ict_face_spec();
  s.part_map["M_IrisRight"] = "none";
  s.part_map["M_ScleraRight"] = "none";
  try {
    fa::import_face(s);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "face.parts");
    EXPECT_NE(e.what_expected().find("right eye"), std::string::npos) << e.what_expected();
  }
}
