// One writer per folder: an advisory lock (flock) on a lock file beside the folder, `.NAME.lock`
// in its parent. Beside it, not in it: a folder written as a unit (io/atomic_file.hpp's
// StagingDir) is replaced by a rename, and its lock must outlive that.
//
// A writer (train's run folder, prepare's cache, synth's corpus) holds the lock exclusively
// for its whole run; a reader of a folder written as a unit (train reading a cache, prepare a
// corpus) holds it shared while it reads. A lock that cannot be had is refused at once, with
// one line naming the folder and the process holding it (from /proc/locks, else the pid the
// holder wrote into the lock file). The kernel drops a lock when its process ends, however it
// ends (SIGKILL included), so a killed run's lock never blocks the next one; the file itself
// stays (removing it would race with the next process taking it).
#pragma once

#include <string>

namespace gesturecl::io {

class FolderLock {
 public:
  enum class Mode { Exclusive, Shared };
  // Locks `folder` for `who` (the command: "gesturecl train"); an exclusive lock creates the
  // parent folder when it is missing. Throws InputError naming the folder and the holder when
  // another process holds a lock that excludes this one. A shared lock whose lock file cannot
  // be created (a read-only parent) is no lock, and no error.
  FolderLock(const std::string& folder, Mode mode, const std::string& who);
  ~FolderLock();
  FolderLock(FolderLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  FolderLock& operator=(FolderLock&&) = delete;

  // "runs/a" -> "runs/.a.lock" (a trailing slash ignored; "." is the working folder's name).
  static std::string lock_path(const std::string& folder);

 private:
  int fd_ = -1;
};

}  // namespace gesturecl::io
