#pragma once
// Small text files (manifests, claims, scripts) written whole or not at all: the text
// goes to the pid-tagged hidden temporary beside the file, is flushed to disk, and is
// renamed into place, so a reader sees the old file or the new one, never a torn one.
#include <filesystem>
#include <string>

namespace facefarm {

// Creates the parent folder if needed. Throws std::runtime_error (the temporary is
// removed and `file` is left as it was) when it cannot be written.
void write_text_atomic(const std::filesystem::path& file, const std::string& text);

}  // namespace facefarm
