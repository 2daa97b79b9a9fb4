#pragma once
// Typed, validated reads from one TOML table, with every error naming the file,
// line:column, the dotted field and what was expected. Each read marks its key as
// known; finish() rejects the keys nobody read (unknown keys are errors).
#include <filesystem>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "anim/core/input_error.h"
#include "anim/core/vec3.h"
#include "renderer/scene/scene_spec.h"

namespace facefarm {

class TomlReader {
 public:
  // table: the TOML table; prefix: its dotted path ("camera", "lights[1]");
  // file: the scene file's name for messages; base_dir: where relative paths start.
  TomlReader(const toml::table& table, std::string prefix, std::string file,
             std::filesystem::path base_dir);

  bool has(std::string_view key) const;
  // Numbers accept integers and floats; [lo, hi] inclusive bounds.
  double number(std::string_view key, double fallback, double lo, double hi,
                std::string_view unit = "");
  std::int64_t integer(std::string_view key, std::int64_t fallback, std::int64_t lo,
                       std::int64_t hi);
  bool boolean(std::string_view key, bool fallback);
  std::string string(std::string_view key, std::string fallback);
  // A string that must be one of `choices`.
  std::string choice(std::string_view key, std::string fallback,
                     const std::vector<std::string>& choices);
  Vec3 vec3(std::string_view key, Vec3 fallback);
  // Non-negative linear RGB triple; a single number means grey.
  Rgb colour(std::string_view key, Rgb fallback);
  // A path relative to the scene file's folder; must_exist checks it is a file.
  std::filesystem::path path(std::string_view key, std::filesystem::path fallback,
                             bool must_exist);
  std::vector<std::string> string_list(std::string_view key,
                                       std::vector<std::string> fallback);
  std::optional<TomlReader> table(std::string_view key);
  std::vector<TomlReader> table_array(std::string_view key);
  // Every key of the table (for tables whose keys are names, e.g. [materials]).
  std::vector<std::string> keys() const;
  const toml::node* node(std::string_view key);  // marks the key as read

  // Throws InputError for the first key that was never read.
  void finish() const;
  [[noreturn]] void fail(std::string_view key, const std::string& expected) const;
  [[noreturn]] void fail_at(const toml::node* at, std::string_view key,
                            const std::string& expected) const;
  SourceLocation location(std::string_view key) const;
  std::string field(std::string_view key) const;
  const std::string& prefix() const { return prefix_; }

 private:
  const toml::node* get(std::string_view key);
  SourceLocation location_of(const toml::node* n) const;

  const toml::table* table_;
  std::string prefix_;
  std::string file_;
  std::filesystem::path base_dir_;
  std::set<std::string> read_;
};

// A short description of a TOML value for messages: `"abc"` (string), `3.5`, `[...]`.
std::string describe_toml_value(const toml::node& n);

}  // namespace facefarm
