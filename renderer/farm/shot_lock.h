#pragma once
// An exclusive lock on one shot folder, shared by every facefarm process that writes it
// (several workers on one machine, or several machines on one shared folder): the
// manifest read-merge-write and every claim change happen under it, so they never
// interleave. flock(2) on a hidden file in the folder; Linux NFS clients map it to
// byte-range locks that the server arbitrates between hosts.
#include <filesystem>

namespace facefarm {

class ShotLock {
 public:
  // Blocks until the lock is held; creates the folder and the lock file if needed.
  // Throws std::runtime_error when the lock file cannot be opened or locked.
  explicit ShotLock(const std::filesystem::path& shot_dir);
  ~ShotLock();
  ShotLock(const ShotLock&) = delete;
  ShotLock& operator=(const ShotLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace facefarm
