#include "renderer/farm/shot_lock.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace facefarm {

ShotLock::ShotLock(const std::filesystem::path& shot_dir) {
  std::filesystem::create_directories(shot_dir);
  const std::filesystem::path file = shot_dir / ".facefarm.lock";
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot open lock " + file.string() + ": " + std::strerror(errno));
  int rc;
  do rc = ::flock(fd_, LOCK_EX);
  while (rc != 0 && errno == EINTR);
  if (rc != 0) {
    const int err = errno;
    ::close(fd_);
    throw std::runtime_error("cannot lock " + file.string() + ": " + std::strerror(err));
  }
}

ShotLock::~ShotLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

}  // namespace facefarm
