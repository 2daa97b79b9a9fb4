// Fuzzes the scene parser with --set overrides: the input is a scene file, optionally
// followed by a line "--set" and one override per line. Bad input must be an
// InputError (one line), never a crash, a hang or another exception.
#include <cstdint>
#include <string>
#include <vector>

#include "renderer/scene/scene_parser.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find("\n--set\n");
  const std::string scene = input.substr(0, split);
  std::vector<std::string> sets;
  if (split != std::string::npos) {
    std::size_t at = split + 7;
    while (at <= input.size()) {
      const std::size_t nl = input.find('\n', at);
      sets.push_back(input.substr(at, nl == std::string::npos ? std::string::npos : nl - at));
      if (nl == std::string::npos) break;
      at = nl + 1;
    }
  }
  try {
    facefarm::parse_scene(scene, "fuzz.toml", ".", sets);
  } catch (const facefarm::InputError& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) __builtin_trap();  // one line, always
  }
  return 0;
}
