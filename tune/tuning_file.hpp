// The per-device tuning file: what `gesturecl tune` found fastest on one device, which every
// command then builds its kernels with (backend/tuning.hpp).
//
// A file is JSON:
//   {"gesturecl_tuning": 1,
//    "device": {"platform": "...", "device": "...", "driver_version": "...", "compute_units": 2},
//    "parameters": {"gemm.family": "cpu", "gemm.register_tile": "wide", ...},
//    "tuned": {... what tune measured: the candidates, their times, the date ...}}
// It is used only on the device its "device" names: the same platform, device name, driver
// version and compute units (a driver update or a different CPU count invalidates it).
//
// Where the commands look (find_tuning):
//   $GESTURECL_TUNING = off    no file: every parameter takes its default;
//   $GESTURECL_TUNING = FILE   that file, which must be for the selected device;
//   otherwise                  tuning_dir()/<device slug>.json when it exists.
// tuning_dir() is $GESTURECL_CACHE_DIR/tuning, else $XDG_CACHE_HOME/gesturecl/tuning, else
// $HOME/.cache/gesturecl/tuning (none of them set: no file, the defaults). A file that is not a
// tuning file, or names a parameter or
// value that does not exist, is an error naming the file and the place, never silently ignored.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "backend/device.hpp"
#include "backend/tuning.hpp"

namespace gesturecl::tune {

class TuningFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What a tuning file is keyed by.
struct DeviceKey {
  std::string platform, device, driver_version;
  std::uint32_t compute_units = 0;
  static DeviceKey of(const DeviceInfo& d);
  bool operator==(const DeviceKey& o) const {
    return platform == o.platform && device == o.device && driver_version == o.driver_version &&
           compute_units == o.compute_units;
  }
  bool operator!=(const DeviceKey& o) const { return !(*this == o); }
  // "Portable Computing Language / pthread-... (driver 3.1, 2 compute units)"
  std::string label() const;
  // A file name for it: the names in lower case, letters and digits, and a hash of the whole key.
  std::string slug() const;
};

// The folder the tuning files live in by default (see the top of this file). Throws
// TuningFileError when neither $GESTURECL_CACHE_DIR, $XDG_CACHE_HOME nor $HOME is set.
std::filesystem::path tuning_dir();
// tuning_dir() / (key.slug() + ".json").
std::filesystem::path default_tuning_path(const DeviceKey& key);

struct TuningFile {
  DeviceKey key;
  Tuning tuning;              // source: the file's path
  std::string tuned_json;     // the "tuned" object as JSON text ("{}" when absent)
};

// Reads a tuning file; throws TuningFileError naming the file and what is wrong (not JSON, with
// the line and column; a field missing or of the wrong type; an unknown parameter or value).
TuningFile read_tuning_file(const std::filesystem::path& path);

// Writes one atomically (io::write_file_atomic), creating its folder. tuned_json: an object.
void write_tuning_file(const std::filesystem::path& path, const TuningFile& file);

// The tuning a command uses on `device` (see the top of this file), with why: the file's path,
// or the reason none is used. Throws TuningFileError for a bad file, or a $GESTURECL_TUNING file
// made on another device than the selected one (naming both). selected = false: a second device
// a command uses beside the selected one (conformance's time peer), which takes a
// $GESTURECL_TUNING file only when it is its own, and otherwise its file in the tuning folder.
struct TuningChoice {
  Tuning tuning;
  std::string why;  // "/root/.cache/gesturecl/tuning/x.json", "none (no file ...)", "off (...)"
};
TuningChoice find_tuning(const DeviceInfo& device, bool selected = true);
// The device's file in the tuning folder alone (no $GESTURECL_TUNING), as find_tuning reads it.
TuningChoice find_tuning_file(const DeviceInfo& device, const DeviceKey& key);

}  // namespace gesturecl::tune
