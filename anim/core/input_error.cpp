#include "anim/core/input_error.h"

namespace facefarm {

std::string format_input_error(const SourceLocation& where, const std::string& field,
                               const std::string& what) {
  std::string out;
  if (!where.file.empty()) {
    out += where.file;
    if (where.line > 0) {
      out += ":" + std::to_string(where.line);
      if (where.column > 0) out += ":" + std::to_string(where.column);
    }
    out += ": ";
  }
  if (!field.empty()) out += field + ": ";
  out += what;
  // One line, whatever a library's message contains (tinygltf ends its own with "\n\n").
  for (char& c : out)
    if (c == '\n' || c == '\r') c = ' ';
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

InputError::InputError(SourceLocation where, std::string field, std::string what)
    : std::runtime_error(format_input_error(where, field, what)),
      where_(std::move(where)),
      field_(std::move(field)),
      what_(std::move(what)) {}

}  // namespace facefarm
