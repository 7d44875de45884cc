#include "io/atomic_file.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "io/error.hpp"

namespace gesturecl::io {

namespace fs = std::filesystem;

namespace {

// The registry the signal handler reads: fixed slots of plain chars, claimed and released with
// atomics, so the handler needs no lock and no allocation (unlink is async-signal-safe).
constexpr int kSlots = 16;
constexpr size_t kPathBytes = 4096;
char g_paths[kSlots][kPathBytes];
std::atomic<int> g_state[kSlots];  // 0 free, 1 being written, 2 registered

int claim(const std::string& path) {
  if (path.size() >= kPathBytes) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_state[i].compare_exchange_strong(expected, 1)) {
      std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
      g_state[i].store(2);
      return i;
    }
  }
  return -1;  // more than kSlots at once: still removed on failure, not on interruption
}

void release(int slot) {
  if (slot >= 0) g_state[slot].store(0);
}

extern "C" void remove_temporaries_and_die(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (g_state[i].load() == 2) ::unlink(g_paths[i]);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// GESTURECL_FAULT's kill specs (the whole list: backend/fault.hpp): kill:N:before dies of
// SIGKILL at the N-th commit of the process, its temporary file complete but not renamed;
// kill:N:after just after the rename. "count" prints how many commits ran, at exit.
struct KillSpec {
  long n = 0;
  bool after = false;
  bool count = false;
  std::atomic<long> commits{0};
  KillSpec() {
    const char* v = std::getenv("GESTURECL_FAULT");
    std::string text = v ? v : "", item;
    for (size_t at = 0; at <= text.size();) {
      const size_t end = std::min(text.find(',', at), text.size());
      item = text.substr(at, end - at);
      at = end + 1;
      if (item == "count") count = true;
      if (item.rfind("kill:", 0) != 0) continue;
      const size_t colon = item.find(':', 5);
      char* stop = nullptr;
      const std::string number = item.substr(5, colon == std::string::npos ? std::string::npos : colon - 5);
      n = std::strtol(number.c_str(), &stop, 10);
      const std::string when = colon == std::string::npos ? "" : item.substr(colon + 1);
      if (number.empty() || *stop != '\0' || n < 1 || (when != "before" && when != "after")) {
        std::fprintf(stderr, "gesturecl: error: GESTURECL_FAULT='%s': expected kill:N:before or kill:N:after\n",
                     item.c_str());
        std::exit(2);
      }
      after = when == "after";
    }
  }
  ~KillSpec() {
    if (count) std::fprintf(stderr, "[gesturecl] GESTURECL_FAULT commits=%ld\n", commits.load());
  }
};
KillSpec g_kill;

}  // namespace

TempFile::TempFile(std::string path) : path_(std::move(path)), slot_(claim(path_)) {}

TempFile::~TempFile() {
  if (!committed_) std::remove(path_.c_str());
  release(slot_);
}

void TempFile::commit(const std::string& target) {
  const long k = ++g_kill.commits;
  if (k == g_kill.n && !g_kill.after) ::raise(SIGKILL);
  std::error_code ec;
  fs::rename(path_, target, ec);
  if (ec) throw InputError(target + ": cannot rename " + path_ + " over it: " + ec.message());
  committed_ = true;
  if (k == g_kill.n && g_kill.after) ::raise(SIGKILL);
}

void install_interrupt_cleanup() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction action {};
    action.sa_handler = remove_temporaries_and_die;
    sigemptyset(&action.sa_mask);
    ::sigaction(sig, &action, nullptr);
  }
}

void write_file_atomic(const std::string& path, const std::string& bytes) {
  TempFile tmp(path + ".tmp");
  errno = 0;
  {
    std::ofstream out(tmp.path(), std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.flush();
    if (!out) {
      const std::string why = errno ? std::strerror(errno) : "write failed";
      throw InputError(path + ": cannot write (" + why + "); the previous file, if any, is kept");
    }
  }
  tmp.commit(path);
}

std::string read_small_file(const std::string& path, const std::string& what, std::uintmax_t limit) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw InputError(path + ": no such file (expected " + what + ")");
  if (!fs::is_regular_file(status)) throw InputError(path + ": not a regular file (expected " + what + ")");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot read its size (" + ec.message() + ")");
  if (size > limit) {
    throw InputError(path + ": " + std::to_string(size) + " bytes, more than the " + std::to_string(limit) +
                    " that " + what + " may have");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open for reading (expected " + what + ")");
  std::string text(static_cast<size_t>(size), '\0');
  in.read(text.data(), std::streamsize(size));
  if (in.gcount() != std::streamsize(size)) throw InputError(path + ": cannot read (it changed while being read?)");
  return text;
}

namespace {

// "cache" -> does "cache.partial-123" (kind "partial") belong to it?
bool is_left_by_a_run(const fs::path& candidate, const std::string& name, const char* kind) {
  const std::string c = candidate.filename().string(), prefix = name + "." + kind + "-";
  if (c.compare(0, prefix.size(), prefix) != 0 || c.size() == prefix.size()) return false;
  return c.find_first_not_of("0123456789", prefix.size()) == std::string::npos;
}

}  // namespace

StagingDir::StagingDir(std::string dir, const std::function<bool(const std::string&)>& is_ours, const std::string& what)
    : dir_(std::move(dir)) {
  fs::path d = fs::path(dir_).lexically_normal();
  if (d.filename().empty()) d = d.parent_path();  // "cache/" -> "cache"
  dir_ = d.string();
  if (dir_.empty() || d.filename() == "." || d.filename() == "..") {
    throw InputError("'" + dir_ + "': name a folder to write the " + what + " into");
  }
  lock_.emplace(dir_, FolderLock::Mode::Exclusive, "gesturecl writing a " + what);
  std::error_code ec;
  if (fs::exists(d, ec)) {
    if (!fs::is_directory(d, ec)) throw InputError(dir_ + ": exists and is not a folder");
    if (!fs::is_empty(d, ec) && !is_ours(dir_)) {
      throw InputError(dir_ + ": exists and is not a " + what + "; give a new or empty folder (nothing was changed)");
    }
  }
  const fs::path parent = d.has_parent_path() ? d.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw InputError(parent.string() + ": cannot create the folder (" + ec.message() + ")");
  // What a killed run left behind: its staging folder (removed), and the previous folder when
  // the run died between moving it aside and renaming the new one in (put back).
  const std::string name = d.filename().string();
  std::vector<fs::path> partial, old;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    if (!e.is_directory()) continue;
    if (is_left_by_a_run(e.path(), name, "partial")) partial.push_back(e.path());
    if (is_left_by_a_run(e.path(), name, "old")) old.push_back(e.path());
  }
  for (const fs::path& p : partial) fs::remove_all(p, ec);
  for (const fs::path& p : old) {
    if (!fs::exists(d)) fs::rename(p, d, ec);
    else fs::remove_all(p, ec);
  }
  staging_ = dir_ + ".partial-" + std::to_string(::getpid());
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec) throw InputError(staging_ + ": cannot create the folder (" + ec.message() + ")");
}

StagingDir::~StagingDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagingDir::commit() {
  std::error_code ec;
  const std::string old = dir_ + ".old-" + std::to_string(::getpid());
  const bool had = fs::exists(dir_, ec);
  if (had) {
    fs::remove_all(old, ec);
    fs::rename(dir_, old, ec);
    if (ec) throw InputError(dir_ + ": cannot move the previous folder aside (" + ec.message() + "); it is kept");
  }
  fs::rename(staging_, dir_, ec);
  if (ec) {
    const std::string why = ec.message();
    if (had) fs::rename(old, dir_, ec);  // put the previous one back
    throw InputError(dir_ + ": cannot rename " + staging_ + " to it (" + why + "); the previous folder, if any, is kept");
  }
  committed_ = true;
  fs::remove_all(old, ec);
}

}  // namespace gesturecl::io
