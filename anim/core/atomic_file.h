#pragma once
// Every output file (frames, previews, CSVs, OBJ exports) is written to a hidden,
// host- and pid-tagged temporary beside it and renamed when complete: a crash or kill
// never leaves a file that looks finished, and two processes never share a temporary,
// even on a folder shared by the hosts of a farm.
#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>
#include <string>

namespace facefarm {

// ".<name>.tmp-<host>-<pid>" in the same folder; never ends in the final extension.
std::filesystem::path temporary_path_for(const std::filesystem::path& final_path);

// Who wrote a temporary, from its file name: host "" for the older ".<name>.tmp-<pid>"
// (taken as this host's); nullopt when the name is not a temporary's.
struct TemporaryWriter {
  std::string host;
  long pid = 0;
};
std::optional<TemporaryWriter> temporary_writer(const std::string& file_name);

// Writes `file` through `emit`. A target that exists and is not a regular file (a
// device such as /dev/stdout or /dev/full, a FIFO) is written directly: renaming over
// it would replace the device. Write errors (ENOSPC, EFBIG, EIO) throw
// std::runtime_error naming `file`; the temporary is removed and `file` is untouched.
void write_file_atomically(const std::filesystem::path& file, const std::function<void(std::ostream&)>& emit);

// The same for bytes already in memory (encoded images): every write(2) is checked, so
// a short write (EFBIG under `ulimit -f`, ENOSPC) never renames a truncated file into
// place, and the data is fsync'ed before the rename.
void write_bytes_atomically(const std::filesystem::path& file, const void* data, std::size_t size);

}  // namespace facefarm
