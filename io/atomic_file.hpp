// Files and folders that a reader never sees half written, and that a failed or interrupted
// write leaves as they were:
//
// - write_file_atomic: the bytes go to PATH.tmp, renamed over PATH only once complete; on
//   failure (a full disk, no permission) PATH.tmp is removed and PATH, if it existed, is
//   untouched. Throws InputError naming the file and why.
// - TempFile: the guard every such PATH.tmp lives under (io/safetensors.cpp and the synthetic
//   corpus' WAV writer use it too). It removes the file when the write fails or throws, and,
//   with install_interrupt_cleanup(), when the process is interrupted (SIGINT, SIGTERM,
//   SIGHUP): the handler unlinks every registered temporary file, then dies of the signal.
//   Only SIGKILL (or a power cut) can leave a PATH.tmp behind; readers never look at one, and
//   the next write of PATH replaces it.
// - StagingDir: a folder written as a unit (a prepared cache, a synthetic corpus). Everything
//   goes into DIR.partial-PID beside it; commit() renames it to DIR (the previous DIR, if any,
//   is moved aside first and removed after), so DIR is always either the previous complete
//   folder or the new one. A staging folder not committed is removed; one left by a killed
//   run is removed by the next run for the same DIR. An existing DIR is replaced only when
//   `is_ours` says it is one of ours (or it is empty): a folder of the user's is never moved.
//   The writer holds DIR's FolderLock (io/folder_lock.hpp) exclusively throughout, so a second
//   process writing the same DIR is refused before it touches anything (it would otherwise
//   remove the first one's staging folder as a killed run's leftover).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "io/folder_lock.hpp"

namespace gesturecl::io {

void write_file_atomic(const std::string& path, const std::string& bytes);

// The whole of a regular file of at most `limit` bytes (configs, indexes, pages: text a person
// or a program wrote), read with its size checked first: a folder, a device (/dev/zero) or a
// file past the limit is refused with DataError naming it and `what` it should have been.
std::string read_small_file(const std::string& path, const std::string& what, std::uintmax_t limit = 64u << 20);

class TempFile {
 public:
  explicit TempFile(std::string path);  // registers path for removal on interruption
  ~TempFile();                          // removes the file unless committed
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }
  // Renames the file over `target`; throws DataError (and removes the file) on failure.
  void commit(const std::string& target);

 private:
  std::string path_;
  int slot_ = -1;
  bool committed_ = false;
};

// Installs the SIGINT / SIGTERM / SIGHUP handler that removes registered temporary files.
void install_interrupt_cleanup();

class StagingDir {
 public:
  StagingDir(std::string dir, const std::function<bool(const std::string&)>& is_ours, const std::string& what);
  ~StagingDir();
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;
  const std::string& path() const { return staging_; }  // write here
  void commit();

 private:
  std::optional<FolderLock> lock_;  // exclusive, from before the first look at DIR to the end
  std::string dir_, staging_;
  bool committed_ = false;
};

}  // namespace gesturecl::io
