// Fuzzes the scene parser with --set overrides: the input is a scene file, optionally
// followed by a line "--set" and one override per line. A scene that parses is also
// turned into its timeline (tables, emotion/AU/bone names, overrides, t_d + t_s < 1 are
// checked there) and posed. Bad input must be an InputError (one line), never a crash,
// a hang or another exception.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "anim/model/timeline.h"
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
    const auto spec = facefarm::parse_scene(scene, "fuzz.toml", ".", sets);
    const facefarm::anim::Timeline timeline(spec.animation);
    const double end = timeline.duration_seconds();
    for (const double t : {0.0, 0.37 * end, end})  // a valid scene poses every bone finitely
      for (const auto& o : timeline.pose_at(t).offset)
        if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.z)) __builtin_trap();
  } catch (const facefarm::InputError& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) __builtin_trap();  // one line, always
  }
  return 0;
}
