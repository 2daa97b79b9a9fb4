#pragma once
// Helpers shared by the anim/ tests.
#include <functional>
#include <string>
#include <string_view>

#include "anim/model/bones.h"
#include "anim/model/emotions.h"
#include "anim/core/input_error.h"

namespace facefarm::anim::test {

inline int bone(std::string_view name) { return *bone_index(name); }

// The one-line message of the InputError that f throws, or "no error".
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// The built-in emotion table over the built-in AU table, built once per test binary.
inline const EmotionTable& builtin_emotions() {
  static const EmotionTable t = EmotionTable::builtin(ActionUnitTable::builtin());
  return t;
}

}  // namespace facefarm::anim::test
