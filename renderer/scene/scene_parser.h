#pragma once
// Loads a scene file (TOML) and its --set overrides into one validated SceneSpec.
// Every problem is an InputError naming file, line:column, field and expectation.
#include <filesystem>
#include <string>
#include <vector>

#include "renderer/scene/scene_spec.h"

namespace facefarm {

// overrides: "key.path=value" as given to --set; the value is read as a TOML value
// (number, boolean, string in quotes, array) and, failing that, as a bare string.
SceneSpec load_scene(const std::filesystem::path& file,
                     const std::vector<std::string>& overrides = {});

// The same from text (tests; `display_name` is used in messages).
SceneSpec parse_scene(const std::string& text, const std::string& display_name,
                      const std::filesystem::path& base_dir,
                      const std::vector<std::string>& overrides = {});

}  // namespace facefarm
