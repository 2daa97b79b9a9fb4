// Fuzzes the AU and emotion table readers: the first byte picks the table kind (even:
// action units, odd: emotions against the built-in AUs); bad input must be an InputError.
#include <cstdint>
#include <string>

#include "anim/core/input_error.h"
#include "anim/model/emotions.h"
#include "anim/model/facs.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] % 2 == 0) facefarm::anim::ActionUnitTable::parse(text, "fuzz_aus.toml");
    else facefarm::anim::EmotionTable::parse(text, "fuzz_emotions.toml", facefarm::anim::ActionUnitTable::builtin());
  } catch (const facefarm::InputError&) {
  }
  return 0;
}
