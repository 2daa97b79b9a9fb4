#pragma once
// Small helpers shared by the AU and emotion table parsers (facs.cpp, emotions.cpp):
// TOML parse errors and bad values become InputError with file:line:col.
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "anim/core/input_error.h"

namespace facefarm::anim::table_toml {

inline SourceLocation location(const std::string& file, const toml::node& n) {
  return {file, static_cast<int>(n.source().begin.line), static_cast<int>(n.source().begin.column)};
}

// Parses a whole table file; a syntax error names its line and column.
inline toml::table parse(std::string_view text, const std::string& file) {
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw InputError({file, static_cast<int>(e.source().begin.line),
                      static_cast<int>(e.source().begin.column)},
                     "", std::string("TOML syntax error: ") + std::string(e.description()));
  }
}

// A number (integer or float) or an error naming `field`.
inline double number(const toml::node& n, const std::string& file, const std::string& field) {
  if (auto v = n.value<double>()) return *v;
  throw InputError(location(file, n), field, "expected a number");
}

}  // namespace facefarm::anim::table_toml
