#include "anim/core/atomic_file.h"

#include "anim/core/host_name.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace facefarm {

namespace {

// Existing and not a regular file (a device, a FIFO): written in place, never renamed over.
bool is_special_file(const std::filesystem::path& file) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  return std::filesystem::exists(status) && !std::filesystem::is_regular_file(status) &&
         !std::filesystem::is_directory(status);
}

// Flushes the finished temporary to disk and renames it into place (a power cut cannot
// leave a renamed empty file); on failure the temporary is removed.
void commit(const std::filesystem::path& tmp, const std::filesystem::path& file) {
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot write " + file.string() + ": " + ec.message());
  }
}

}  // namespace

std::filesystem::path temporary_path_for(const std::filesystem::path& final_path) {
  return final_path.parent_path() /
         ("." + final_path.filename().string() + ".tmp-" + this_host() + "-" + std::to_string(::getpid()));
}

std::optional<TemporaryWriter> temporary_writer(const std::string& file_name) {
  const auto tag = file_name.rfind(".tmp-");
  if (file_name.empty() || file_name.front() != '.' || tag == std::string::npos) return std::nullopt;
  const std::string owner = file_name.substr(tag + 5);
  // The pid follows the last '-' (host names may hold '-'); no '-' is the older form.
  const auto dash = owner.rfind('-');
  const std::string pid_text = dash == std::string::npos ? owner : owner.substr(dash + 1);
  if (pid_text.empty() || pid_text.size() > 9 || pid_text.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  return TemporaryWriter{dash == std::string::npos ? "" : owner.substr(0, dash), std::stol(pid_text)};
}

void write_file_atomically(const std::filesystem::path& file, const std::function<void(std::ostream&)>& emit) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool special = is_special_file(file);
  if (!special && file.has_parent_path()) fs::create_directories(file.parent_path(), ec);
  const fs::path target = special ? file : temporary_path_for(file);
  auto fail = [&](const std::string& why) {
    if (!special) fs::remove(target, ec);
    throw std::runtime_error("cannot write " + file.string() + ": " + why);
  };
  {
    errno = 0;
    std::ofstream out(target, std::ios::binary | std::ios::trunc);
    if (!out) fail(errno ? std::strerror(errno) : "cannot open it");
    emit(out);
    out.flush();
    if (!out) fail(errno ? std::strerror(errno) : "write error");
    out.close();
    if (!out) fail(errno ? std::strerror(errno) : "write error");
  }
  if (!special) commit(target, file);
}

void write_bytes_atomically(const std::filesystem::path& file, const void* data, std::size_t size) {
  namespace fs = std::filesystem;
  const bool special = is_special_file(file);
  const fs::path target = special ? file : temporary_path_for(file);
  const int fd = ::open(target.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  auto fail = [&](int err) {
    if (fd >= 0) ::close(fd);
    std::error_code ec;
    if (!special) fs::remove(target, ec);
    throw std::runtime_error("cannot write " + file.string() + ": " + std::strerror(err));
  };
  if (fd < 0) fail(errno);
  const char* p = static_cast<const char*>(data);
  for (std::size_t left = size; left > 0;) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(n < 0 ? errno : ENOSPC);
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (!special && ::fsync(fd) != 0 && errno != EINVAL) fail(errno);
  if (::close(fd) != 0) {
    const int err = errno;
    std::error_code ec;
    if (!special) fs::remove(target, ec);
    throw std::runtime_error("cannot write " + file.string() + ": " + std::strerror(err));
  }
  if (!special) commit(target, file);
}

}  // namespace facefarm
