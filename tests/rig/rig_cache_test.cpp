// The on-disk rig cache (anim/rig/rig_cache): a hit gives bit-identical frames to a
// computed rig, damaged or foreign files are misses and are rewritten, the key follows
// the content, and concurrent writers leave one whole, valid file.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include <unistd.h>

#include "anim/head/head_builder.h"
#include "anim/rig/face_pipeline.h"
#include "anim/rig/rig_cache.h"
#include "anim/rig/skinning.h"
#include "rig_test_util.h"

namespace facefarm::anim {
namespace {

namespace fs = std::filesystem;

fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("facefarm_rig_cache_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// Every position and normal of every mesh, bit for bit.
void expect_same_geometry(const FrameGeometry& a, const FrameGeometry& b) {
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (std::size_t m = 0; m < a.meshes.size(); ++m) {
    ASSERT_EQ(a.meshes[m].positions.size(), b.meshes[m].positions.size());
    EXPECT_EQ(0, std::memcmp(a.meshes[m].positions.data(), b.meshes[m].positions.data(),
                             a.meshes[m].positions.size() * sizeof(float))) << a.meshes[m].name;
    EXPECT_EQ(0, std::memcmp(a.meshes[m].normals.data(), b.meshes[m].normals.data(),
                             a.meshes[m].normals.size() * sizeof(float))) << a.meshes[m].name;
    EXPECT_EQ(a.meshes[m].triangles, b.meshes[m].triangles);
    EXPECT_EQ(a.meshes[m].parts, b.meshes[m].parts);
    EXPECT_EQ(a.meshes[m].uvs, b.meshes[m].uvs);
  }
}

FrameGeometry posed(const FaceRig& r, const FaceModel& model) {
  FrameGeometry g;
  std::vector<Vec3> cage;
  for (std::size_t m = 0; m < model.meshes.size(); ++m) {
    skin_mesh(model, *r.rig, static_cast<int>(m), test::hand_pose(), {}, cage);
    FrameMesh out = r.subdividers[m].topology();
    r.subdividers[m].evaluate(cage, out);
    g.meshes.push_back(std::move(out));
  }
  return g;
}

struct RigCacheBuiltinHead : ::testing::Test {
  static const FaceModel& model() {
    static const FaceModel m = build_default_head({});
    return m;
  }
};

TEST_F(RigCacheBuiltinHead, HitEqualsMissBitForBit) {
  const fs::path dir = scratch_dir("hit");
  const FaceRig computed = build_face_rig(model(), default_bone_radii(), 2, {});
  const FaceRig miss = build_face_rig(model(), default_bone_radii(), 2, dir);
  EXPECT_FALSE(miss.from_cache);
  const FaceRig hit = build_face_rig(model(), default_bone_radii(), 2, dir);
  EXPECT_TRUE(hit.from_cache);
  for (std::size_t m = 0; m < model().meshes.size(); ++m) EXPECT_EQ(computed.rig->weights(m), hit.rig->weights(m));
  EXPECT_EQ(computed.rig->seam_sides(), hit.rig->seam_sides());
  expect_same_geometry(posed(computed, model()), posed(hit, model()));
  expect_same_geometry(posed(computed, model()), posed(miss, model()));
  fs::remove_all(dir);
}

TEST_F(RigCacheBuiltinHead, KeyFollowsMeshRadiiAndLevel) {
  const std::string k = rig_cache_key(model(), default_bone_radii(), 2);
  EXPECT_EQ(32u, k.size());
  EXPECT_EQ(k, rig_cache_key(model(), default_bone_radii(), 2));
  EXPECT_NE(k, rig_cache_key(model(), default_bone_radii(), 1));
  BoneRadii r = default_bone_radii();
  r.radius[0] *= 1.01;
  EXPECT_NE(k, rig_cache_key(model(), r, 2));
  FaceModel moved = model();
  moved.meshes[0].positions[17].x = std::nextafter(moved.meshes[0].positions[17].x, 1.0);  // one ulp
  EXPECT_NE(k, rig_cache_key(moved, default_bone_radii(), 2));
}

// Flipped bytes anywhere, a truncated file, an empty file, another key's file under
// this name: each is a miss, the result is still exact, and the entry is rewritten.
TEST_F(RigCacheBuiltinHead, DamagedOrForeignFilesAreRecomputed) {
  const fs::path dir = scratch_dir("corrupt");
  const FaceRig computed = build_face_rig(model(), default_bone_radii(), 1, {});
  const FrameGeometry want = posed(computed, model());
  build_face_rig(model(), default_bone_radii(), 1, dir);
  const fs::path file = dir / (rig_cache_key(model(), default_bone_radii(), 1) + ".rig");
  ASSERT_TRUE(fs::exists(file));
  std::string good;
  {
    std::ifstream in(file, std::ios::binary);
    good.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  auto write = [&](const std::string& bytes) { std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes; };
  std::vector<std::string> damaged;
  for (std::size_t at : {std::size_t(3), std::size_t(20), good.size() / 2, good.size() - 1}) {
    std::string d = good;
    d[at] ^= 0x10;
    damaged.push_back(d);
  }
  damaged.push_back(good.substr(0, good.size() / 3));
  damaged.push_back("");
  // A valid file of the level-2 key under the level-1 name.
  {
    const fs::path other = scratch_dir("other");
    build_face_rig(model(), default_bone_radii(), 2, other);
    std::ifstream in(other / (rig_cache_key(model(), default_bone_radii(), 2) + ".rig"), std::ios::binary);
    damaged.emplace_back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    fs::remove_all(other);
  }
  for (std::size_t i = 0; i < damaged.size(); ++i) {
    write(damaged[i]);
    EXPECT_FALSE(load_rig_tables(dir, rig_cache_key(model(), default_bone_radii(), 1), model())) << "case " << i;
    const FaceRig r = build_face_rig(model(), default_bone_radii(), 1, dir);
    EXPECT_FALSE(r.from_cache) << "case " << i;
    expect_same_geometry(want, posed(r, model()));
    EXPECT_TRUE(build_face_rig(model(), default_bone_radii(), 1, dir).from_cache) << "case " << i << " not rewritten";
  }
  fs::remove_all(dir);
}

// Several builders of one key at once (farm tasks starting together): every one gets
// the exact result, and what is left is one valid file and no temporaries.
TEST_F(RigCacheBuiltinHead, ConcurrentWritersLeaveOneValidFile) {
  const fs::path dir = scratch_dir("concurrent");
  const FrameGeometry want = posed(build_face_rig(model(), default_bone_radii(), 1, {}), model());
  std::vector<FrameGeometry> got(4);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < got.size(); ++i)
    threads.emplace_back([&, i] { got[i] = posed(build_face_rig(model(), default_bone_radii(), 1, dir), model()); });
  for (auto& t : threads) t.join();
  for (const auto& g : got) expect_same_geometry(want, g);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(".rig", e.path().extension()) << e.path();
  }
  EXPECT_EQ(1, files);
  EXPECT_TRUE(load_rig_tables(dir, rig_cache_key(model(), default_bone_radii(), 1), model()));
  fs::remove_all(dir);
}

TEST(RigCache, DirectoryFromEnvironmentAndOff) {
  const char* old = std::getenv("FACEFARM_CACHE");
  const std::string saved = old ? old : "";
  setenv("FACEFARM_CACHE", "/tmp/somewhere", 1);
  EXPECT_EQ(fs::path("/tmp/somewhere"), rig_cache_directory());
  setenv("FACEFARM_CACHE", "off", 1);
  EXPECT_TRUE(rig_cache_directory().empty());
  if (old) setenv("FACEFARM_CACHE", saved.c_str(), 1); else unsetenv("FACEFARM_CACHE");
}

// Through the pipeline, as a render builds it: the cached ICT head gives the frame an
// uncached one gives (face.cache = false), bit for bit.
TEST(RigCache, IctPipelineHitEqualsUncached) {
  FACEFARM_REQUIRE_ICT();
  const fs::path dir = scratch_dir("ict");
  const char* old = std::getenv("FACEFARM_CACHE");
  const std::string saved = old ? old : "";
  setenv("FACEFARM_CACHE", dir.c_str(), 1);
  FaceSpec uncached = test::ict_face_spec(1);
  uncached.cache = false;
  FacePipeline a(uncached, {});
  FacePipeline miss(test::ict_face_spec(1), {});
  EXPECT_FALSE(fs::is_empty(dir));
  FacePipeline hit(test::ict_face_spec(1), {});
  const FrameGeometry want = a.geometry_for_pose(test::hand_pose());
  expect_same_geometry(want, miss.geometry_for_pose(test::hand_pose()));
  expect_same_geometry(want, hit.geometry_for_pose(test::hand_pose()));
  if (old) setenv("FACEFARM_CACHE", saved.c_str(), 1); else unsetenv("FACEFARM_CACHE");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace facefarm::anim
