// Built OpenCL programs kept on disk, so that a process does not compile what an earlier one
// built (Context::program). An entry is the device's binary of one program
// (clGetProgramInfo(CL_PROGRAM_BINARIES)), loaded with clCreateProgramWithBinary, under a key
// made of everything the binary depends on: the platform and its version, the device, the
// driver version, the full build options, and the program's source text (hashed). Anything that
// differs is another key, so an edited kernel file, a new driver or another tuning builds anew;
// an entry that does not load or build (a damaged file, a driver that refuses its own binary)
// is built from source and written again. Written atomically (a temporary file renamed over the
// entry), so that a reader never sees half a file; a folder that cannot be written means no
// cache, never an error.
//
// Stored only where it pays: a driver may compile every kernel of a program to give its binary
// (PoCL does: 65-2,500 ms a program against 94-632 for its build from source, and it keeps its
// own cache of builds, POCL_CACHE_DIR). The first time getting and writing a binary takes
// longer than the build it would save, Context writes a note for that device beside the
// entries (no_store_note), and no process stores that device's programs again; delete the note
// to measure again.
//
// Where: $GESTURECL_PROGRAM_CACHE (a folder; "off" turns the cache off), else the user cache
// folder's programs/ (cache_root(): $GESTURECL_CACHE_DIR, $XDG_CACHE_HOME/gesturecl or
// ~/.cache/gesturecl); no cache where none of those is set.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gesturecl {

// The user cache folder of gesturecl (its tuning files and built programs live below it):
// $GESTURECL_CACHE_DIR, else $XDG_CACHE_HOME/gesturecl, else $HOME/.cache/gesturecl; empty when
// none of them is set.
std::filesystem::path cache_root();

// 64-bit FNV-1a of text: file names and source digests (not a cryptographic hash; the entry
// holds its whole key, compared on load).
std::uint64_t fnv1a64(const std::string& text, std::uint64_t seed = 14695981039346656037ull);

class ProgramCache {
 public:
  // The cache of the environment: the folder as above; empty() where it is off.
  static ProgramCache from_env();
  explicit ProgramCache(std::filesystem::path folder) : folder_(std::move(folder)) {}

  bool empty() const { return folder_.empty(); }
  const std::filesystem::path& folder() const { return folder_; }
  // Where the cache is, for devices and --verbose: the folder, or why there is none.
  std::string describe() const;

  // The key of a program: one line each for what the binary depends on.
  static std::string key(const std::string& platform, const std::string& platform_version,
                         const std::string& device, const std::string& driver_version,
                         const std::string& options, const std::string& source);
  // The entry's file for a key.
  std::filesystem::path path_of(const std::string& key) const;

  // The binary stored under key; nothing when there is none, or the file is not an entry for
  // exactly this key (damaged, cut short, another key's).
  std::optional<std::vector<unsigned char>> load(const std::string& key) const;
  // Stores binary under key, atomically; false (and nothing changed) where the folder cannot be
  // made or written.
  bool store(const std::string& key, const std::vector<unsigned char>& binary) const;

  // The note that a device's binaries cost more than its builds, keyed like an entry by the
  // device's part of the key (device_key: platform, its version, the device, the driver):
  // whether it exists, and writing it (atomically, with the figures that decided it).
  static std::string device_key(const std::string& platform, const std::string& platform_version,
                                const std::string& device, const std::string& driver_version);
  std::filesystem::path no_store_note(const std::string& device_key) const;
  bool stores_refused(const std::string& device_key) const;
  void refuse_stores(const std::string& device_key, const std::string& why) const;

 private:
  std::filesystem::path folder_;
};

}  // namespace gesturecl
