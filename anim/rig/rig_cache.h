#pragma once
// On-disk cache of a shot's expensive, deterministic setup: the rig's skin weights and
// every cage's subdivision tables (topology and stencils). The key is a hash of the
// face's content (every cage, landmark and the reference length), the bone radii, the
// subdivision level and the source code that computes them (anim/rig, anim/core,
// anim/model/bones: any change there, e.g. a new weight falloff, is a new key), so a
// stale entry is never found. Files are written to a unique temporary and renamed
// (concurrent farm tasks each write a whole file or nothing; readers see a whole file),
// and verified on read (magic, format, key, size, checksum, index bounds): a corrupt,
// truncated or foreign file is a miss and is recomputed, never a wrong result.
//
// Directory: $FACEFARM_CACHE, else $HOME/.cache/facefarm. FACEFARM_CACHE=off (or the
// scene key face.cache = false) turns the cache off.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "anim/rig/face_model.h"
#include "anim/rig/rig.h"
#include "anim/rig/subdivision.h"

namespace facefarm::anim {

// The cache directory from the environment; empty when FACEFARM_CACHE=off (or no
// FACEFARM_CACHE and no HOME).
std::filesystem::path rig_cache_directory();

// 32 hex digits: the content key of (model, radii, level, code version).
std::string rig_cache_key(const FaceModel& model, const BoneRadii& radii, int level);

// What is cached for one shot's face.
struct RigTables {
  Rig::Saved rig;
  std::vector<SubdivisionTables> subdivision;  // one per cage, model order
};

// The file of `key` in `directory`, if present, whole and consistent with `model`
// (mesh count, vertex counts, index bounds); nullopt otherwise.
std::optional<RigTables> load_rig_tables(const std::filesystem::path& directory, const std::string& key,
                                         const FaceModel& model);
// Writes the file of `key` atomically; false (and nothing left behind) on failure.
bool store_rig_tables(const std::filesystem::path& directory, const std::string& key, const RigTables& tables);

// The rig and subdividers of a face: from the cache in `directory` when a valid entry
// exists, else computed and stored there. Empty directory: computed, nothing stored.
struct FaceRig {
  std::unique_ptr<Rig> rig;
  std::vector<Subdivider> subdividers;
  bool from_cache = false;
};
FaceRig build_face_rig(const FaceModel& model, const BoneRadii& radii, int level,
                       const std::filesystem::path& directory);

}  // namespace facefarm::anim
