#pragma once
// The paper's 21 facial bones (Fig. 2) and 8 bone groups (Fig. 5).
// ".l" is the subject's left, which is +X in the face frame.
#include <array>
#include <optional>
#include <string_view>
#include <vector>

namespace facefarm::anim {

inline constexpr int kBoneCount = 21;
inline constexpr int kGroupCount = 8;

// Index order is fixed: tables, CSV columns and weights all use it.
inline constexpr std::array<std::string_view, kBoneCount> kBoneNames = {
    "brow.inner.l", "brow.inner.r", "brow.outer.l", "brow.outer.r", "upperlid.l",
    "upperlid.r",   "lowerlid.l",   "lowerlid.r",   "cheek1.l",     "cheek1.r",
    "cheek2.l",     "cheek2.r",     "lip.corner.l", "lip.corner.r", "lip.upper.l",
    "lip.upper",    "lip.upper.r",  "lip.bottom.l", "lip.bottom",   "lip.bottom.r",
    "jaw"};

// Groups 1..8 of Fig. 5 (stored 0-based), as bone names.
inline const std::array<std::vector<std::string_view>, kGroupCount> kBoneGroups = {{
    {"brow.inner.l", "brow.outer.l", "upperlid.l"},
    {"lowerlid.l", "cheek1.l"},
    {"lip.corner.l", "cheek2.l"},
    {"lip.upper.l", "lip.upper", "lip.upper.r"},
    {"brow.inner.r", "brow.outer.r", "upperlid.r"},
    {"lowerlid.r", "cheek1.r"},
    {"lip.corner.r", "cheek2.r"},
    {"lip.bottom.l", "lip.bottom", "lip.bottom.r", "jaw"},
}};

// Index of a bone by its paper name, or nullopt.
std::optional<int> bone_index(std::string_view name);
// The same bone on the other side of the face (itself for midline bones).
int mirror_bone(int bone);
// +1 for subject's-left bones, -1 for right, 0 for midline.
int bone_side(int bone);
// Bone indices of group g (0-based).
std::vector<int> group_bones(int group);

}  // namespace facefarm::anim
