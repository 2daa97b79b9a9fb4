#pragma once
// Helpers shared by the anim/ tests.
#include <functional>
#include <string>
#include <string_view>

#include "anim/bones.h"
#include "anim/input_error.h"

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

}  // namespace facefarm::anim::test
