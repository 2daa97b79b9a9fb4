#include "anim/model/bones.h"

#include <string>

namespace facefarm::anim {

std::optional<int> bone_index(std::string_view name) {
  for (int i = 0; i < kBoneCount; ++i)
    if (kBoneNames[i] == name) return i;
  return std::nullopt;
}

int bone_side(int bone) {
  const std::string_view n = kBoneNames[bone];
  if (n.ends_with(".l")) return 1;
  if (n.ends_with(".r")) return -1;
  return 0;
}

int mirror_bone(int bone) {
  const int side = bone_side(bone);
  if (side == 0) return bone;
  std::string n(kBoneNames[bone]);
  n.back() = side > 0 ? 'r' : 'l';
  return *bone_index(n);
}

std::vector<int> group_bones(int group) {
  std::vector<int> out;
  for (auto name : kBoneGroups.at(group)) out.push_back(*bone_index(name));
  return out;
}

}  // namespace facefarm::anim
