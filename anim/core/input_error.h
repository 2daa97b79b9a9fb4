#pragma once
// The error type for bad user input (scene files, data tables, meshes, landmarks).
// It lives in anim/ because both libraries raise it; the CLI turns it into one line
// on stderr and exit code 2. Runtime failures use std::runtime_error (exit code 1).
#include <stdexcept>
#include <string>

namespace facefarm {

struct SourceLocation {
  std::string file;  // path as the user gave it, or "<--set key>" for CLI overrides
  int line = 0;      // 1-based; 0 = unknown
  int column = 0;    // 1-based; 0 = unknown
};

class InputError : public std::runtime_error {
 public:
  // field: dotted key path ("camera.fov", "timeline[2].alpha"); what: what was expected.
  InputError(SourceLocation where, std::string field, std::string what);

  const SourceLocation& where() const { return where_; }
  const std::string& field() const { return field_; }
  const std::string& what_expected() const { return what_; }

 private:
  SourceLocation where_;
  std::string field_;
  std::string what_;
};

// "file:line:col: field: what" (parts that are unknown are left out).
std::string format_input_error(const SourceLocation& where, const std::string& field,
                               const std::string& what);

}  // namespace facefarm
