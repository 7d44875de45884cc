#include "backend/program_cache.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <system_error>

namespace gesturecl {

namespace fs = std::filesystem;

namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? v : "";
}

std::string hex64(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}

// The entry's first line; the format's version is in it.
constexpr const char* kMagic = "gesturecl program cache 1\n";

}  // namespace

fs::path cache_root() {
  if (const std::string d = env("GESTURECL_CACHE_DIR"); !d.empty()) return fs::path(d);
  if (const std::string d = env("XDG_CACHE_HOME"); !d.empty()) return fs::path(d) / "gesturecl";
  if (const std::string d = env("HOME"); !d.empty()) return fs::path(d) / ".cache" / "gesturecl";
  return {};
}

std::uint64_t fnv1a64(const std::string& text, std::uint64_t seed) {
  std::uint64_t h = seed;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

ProgramCache ProgramCache::from_env() {
  const std::string chosen = env("GESTURECL_PROGRAM_CACHE");
  if (chosen == "off") return ProgramCache(fs::path());
  if (!chosen.empty()) return ProgramCache(fs::path(chosen));
  const fs::path root = cache_root();
  return ProgramCache(root.empty() ? fs::path() : root / "programs");
}

std::string ProgramCache::describe() const {
  if (!empty()) return folder_.string();
  if (env("GESTURECL_PROGRAM_CACHE") == "off") return "off (GESTURECL_PROGRAM_CACHE=off)";
  return "off (none of GESTURECL_CACHE_DIR, XDG_CACHE_HOME and HOME is set)";
}

std::string ProgramCache::device_key(const std::string& platform, const std::string& platform_version,
                                     const std::string& device, const std::string& driver_version) {
  return "platform: " + platform + "\nplatform version: " + platform_version + "\ndevice: " + device +
         "\ndriver: " + driver_version + "\n";
}

std::string ProgramCache::key(const std::string& platform, const std::string& platform_version,
                              const std::string& device, const std::string& driver_version,
                              const std::string& options, const std::string& source) {
  // Two differently seeded 64-bit digests of the source (and its length): a changed kernel
  // file gives another key. The other parts are held whole.
  std::ostringstream k;
  k << device_key(platform, platform_version, device, driver_version) << "options: " << options
    << "\nsource: " << source.size() << " bytes, " << hex64(fnv1a64(source))
    << hex64(fnv1a64(source, 0x9e3779b97f4a7c15ull)) << "\n";
  return k.str();
}

fs::path ProgramCache::no_store_note(const std::string& device_key) const {
  return folder_ / (hex64(fnv1a64(device_key)) + ".no-store.txt");
}

bool ProgramCache::stores_refused(const std::string& device_key) const {
  if (empty()) return true;
  std::error_code ec;
  return fs::exists(no_store_note(device_key), ec);
}

void ProgramCache::refuse_stores(const std::string& device_key, const std::string& why) const {
  if (empty()) return;
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec) return;
  const fs::path note = no_store_note(device_key);
  const fs::path temp = note.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temp, std::ios::trunc);
    out << "gesturecl stores no built programs for this device: " << why << "\n" << device_key
        << "Delete this file to measure again.\n";
    if (!out) {
      out.close();
      fs::remove(temp, ec);
      return;
    }
  }
  fs::rename(temp, note, ec);
  if (ec) fs::remove(temp, ec);
}

fs::path ProgramCache::path_of(const std::string& key) const { return folder_ / (hex64(fnv1a64(key)) + ".bin"); }

std::optional<std::vector<unsigned char>> ProgramCache::load(const std::string& key) const {
  if (empty()) return std::nullopt;
  std::ifstream in(path_of(key), std::ios::binary);
  if (!in) return std::nullopt;
  // magic, the key's length and the key, the binary's length and the binary.
  std::string magic(std::char_traits<char>::length(kMagic), '\0');
  if (!in.read(magic.data(), std::streamsize(magic.size())) || magic != kMagic) return std::nullopt;
  std::uint64_t key_size = 0, binary_size = 0;
  if (!(in >> key_size) || in.get() != '\n' || key_size != key.size()) return std::nullopt;
  std::string stored(key_size, '\0');
  if (!in.read(stored.data(), std::streamsize(key_size)) || stored != key) return std::nullopt;
  if (!(in >> binary_size) || in.get() != '\n' || binary_size == 0 || binary_size > (std::uint64_t(1) << 31)) {
    return std::nullopt;
  }
  std::vector<unsigned char> binary(binary_size);
  if (!in.read(reinterpret_cast<char*>(binary.data()), std::streamsize(binary_size))) return std::nullopt;
  if (in.peek() != std::char_traits<char>::eof()) return std::nullopt;  // longer than it says
  return binary;
}

bool ProgramCache::store(const std::string& key, const std::vector<unsigned char>& binary) const {
  if (empty() || binary.empty()) return false;
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec) return false;
  const fs::path target = path_of(key);
  std::random_device rd;
  const fs::path temp = target.string() + ".tmp." + std::to_string(::getpid()) + "." + hex64(rd());
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    out << kMagic << key.size() << '\n' << key << binary.size() << '\n';
    out.write(reinterpret_cast<const char*>(binary.data()), std::streamsize(binary.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(temp, ec);
      return false;
    }
  }
  fs::rename(temp, target, ec);
  if (ec) {
    fs::remove(temp, ec);
    return false;
  }
  return true;
}

}  // namespace gesturecl
