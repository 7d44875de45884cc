#include "io/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "io/error.hpp"

namespace gesturecl::io {

namespace fs = std::filesystem;

namespace {

// "gesturecl train cache -o run": a process's command line, or "" when it cannot be read.
std::string command_of(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()), out;
  for (char c : raw) out += c == '\0' ? ' ' : c;
  while (!out.empty() && out.back() == ' ') out.pop_back();
  if (out.size() > 120) out = out.substr(0, 117) + "...";
  return out;
}

// The processes other than this one holding a flock on the file of `fd`, from /proc/locks
// ("1: FLOCK  ADVISORY  WRITE 1234 08:01:56789 0 EOF"), as "process 1234 (gesturecl train ...)".
std::string holders(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return "";
  std::ifstream locks("/proc/locks");
  std::string line, found;
  while (std::getline(locks, line)) {
    std::istringstream f(line);
    std::string id, kind, advisory, mode, dev_ino;
    long pid = 0;
    if (!(f >> id >> kind)) continue;
    if (kind == "->") continue;  // a waiter (none: every lock here is taken without waiting)
    if (!(f >> advisory >> mode >> pid >> dev_ino) || kind != "FLOCK" || pid == long(::getpid())) continue;
    const auto colon = dev_ino.rfind(':');
    if (colon == std::string::npos || dev_ino.substr(colon + 1) != std::to_string(st.st_ino)) continue;
    const std::string cmd = command_of(pid);
    found += (found.empty() ? "" : ", ") + std::string("process ") + std::to_string(pid) +
             (cmd.empty() ? "" : " (" + cmd + ")") + (mode == "READ" ? " reading it" : "");
  }
  return found;
}

// What an exclusive holder wrote into the lock file: "1234 gesturecl train".
std::string written_holder(const std::string& path) {
  std::ifstream in(path);
  long pid = 0;
  std::string who;
  if (!(in >> pid) || pid <= 0) return "";
  std::getline(in, who);
  return "process " + std::to_string(pid) + (who.empty() ? "" : " (" + who.substr(1) + ")");
}

}  // namespace

std::string FolderLock::lock_path(const std::string& folder) {
  fs::path d = fs::path(folder).lexically_normal();
  if (d.filename().empty()) d = d.parent_path();  // "run/" -> "run"
  if (d.empty() || d.filename() == "." || d.filename() == "..") d = fs::absolute(d).lexically_normal();
  if (d.filename().empty()) d = d.parent_path();
  const fs::path parent = d.has_parent_path() ? d.parent_path() : fs::path(".");
  return (parent / ("." + d.filename().string() + ".lock")).string();
}

FolderLock::FolderLock(const std::string& folder, Mode mode, const std::string& who) {
  const std::string path = lock_path(folder);
  std::error_code ec;
  if (mode == Mode::Exclusive) fs::create_directories(fs::path(path).parent_path(), ec);
  const bool exclusive = mode == Mode::Exclusive;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  // A reader of a folder whose parent it cannot write (a dataset on a read-only disk) reads
  // without a lock: no writer of ours can be writing there either.
  if (fd_ < 0 && !exclusive) return;
  if (fd_ < 0) throw InputError(path + ": cannot open the lock file of " + folder + " (" + std::strerror(errno) + ")");
  if (::flock(fd_, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0) {
    const int err = errno;
    std::string holder = err == EWOULDBLOCK ? holders(fd_) : "";
    if (holder.empty() && err == EWOULDBLOCK) holder = written_holder(path);
    if (holder.empty()) holder = "another process";
    ::close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK) throw InputError(path + ": cannot lock " + folder + " (" + std::strerror(err) + ")");
    throw InputError(folder + ": in use by " + holder + " (" + path + "); " +
                     (exclusive ? "one process writes a folder at a time: wait for it to end, or use another folder"
                                : "it is being written: wait for that to end") +
                     " (nothing was changed)");
  }
  if (exclusive) {  // who holds it, for a process that cannot read /proc/locks
    const std::string text = std::to_string(::getpid()) + " " + who + "\n";
    if (::ftruncate(fd_, 0) == 0) {
      const ssize_t n = ::pwrite(fd_, text.data(), text.size(), 0);
      (void)n;
    }
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor drops the flock
}

}  // namespace gesturecl::io
