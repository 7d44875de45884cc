#include "tune/tuning_file.hpp"

#include "backend/program_cache.hpp"

#include <cctype>
#include <cstdio>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "io/atomic_file.hpp"

namespace gesturecl::tune {

namespace fs = std::filesystem;
using nlohmann::json;

DeviceKey DeviceKey::of(const DeviceInfo& d) {
  return {d.platform_name, d.device_name, d.driver_version, d.compute_units};
}

std::string DeviceKey::label() const {
  return platform + " / " + device + " (driver " + driver_version + ", " + std::to_string(compute_units) +
         " compute units)";
}

std::string DeviceKey::slug() const {
  const auto simple = [](const std::string& s, std::size_t limit) {
    std::string out;
    for (const char c : s) {
      if (std::isalnum(static_cast<unsigned char>(c))) {
        out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      } else if (!out.empty() && out.back() != '-') {
        out += '-';
      }
      if (out.size() >= limit) break;
    }
    while (!out.empty() && out.back() == '-') out.pop_back();
    return out;
  };
  // FNV-1a over the whole key: two devices whose shortened names agree get different files.
  std::uint64_t h = 1469598103934665603ull;
  const std::string whole = platform + '\n' + device + '\n' + driver_version + '\n' + std::to_string(compute_units);
  for (const char c : whole) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  char hash[20];
  std::snprintf(hash, sizeof hash, "%08llx", static_cast<unsigned long long>(h & 0xffffffffull));
  return simple(platform, 24) + "_" + simple(device, 40) + "_cu" + std::to_string(compute_units) + "_" + hash;
}

fs::path tuning_dir() {
  const fs::path root = cache_root();  // backend/program_cache.hpp: the programs' cache lives beside
  if (root.empty()) {
    throw TuningFileError("no folder for tuning files: none of GESTURECL_CACHE_DIR, XDG_CACHE_HOME and HOME is set");
  }
  return root / "tuning";
}

fs::path default_tuning_path(const DeviceKey& key) { return tuning_dir() / (key.slug() + ".json"); }

namespace {

[[noreturn]] void fail(const fs::path& path, const std::string& what) {
  throw TuningFileError(path.string() + ": " + what);
}

const json& member(const fs::path& path, const json& object, const char* where, const char* name,
                   json::value_t type) {
  const auto it = object.find(name);
  if (it == object.end()) fail(path, std::string(where) + " has no \"" + name + "\"");
  const bool ok = it->type() == type || (type == json::value_t::number_unsigned && it->is_number_integer() &&
                                         it->get<long long>() >= 0);
  const std::string prefix = std::string(where) == "the file" ? "" : std::string(where) + ".";
  if (!ok) fail(path, prefix + "\"" + name + "\" is a " + it->type_name() + ", expected a " +
                          (type == json::value_t::number_unsigned ? std::string("whole number") : json(type).type_name()));
  return *it;
}

}  // namespace

TuningFile read_tuning_file(const fs::path& path) {
  const std::string text = io::read_small_file(path.string(), "a gesturecl tuning file", 16u << 20);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    // nlohmann's message gives the line and column ("parse error at line 3, column 7: ...").
    fail(path, std::string("not JSON: ") + e.what());
  }
  if (!doc.is_object()) fail(path, std::string("not a gesturecl tuning file: the top level is a ") + doc.type_name());
  const auto version = doc.find("gesturecl_tuning");
  if (version == doc.end()) fail(path, "not a gesturecl tuning file (no \"gesturecl_tuning\" field)");
  if (!version->is_number_integer() || version->get<long long>() != 1) {
    fail(path, "\"gesturecl_tuning\" is " + version->dump() + "; this gesturecl reads version 1");
  }
  TuningFile f;
  const json& device = member(path, doc, "the file", "device", json::value_t::object);
  f.key.platform = member(path, device, "\"device\"", "platform", json::value_t::string).get<std::string>();
  f.key.device = member(path, device, "\"device\"", "device", json::value_t::string).get<std::string>();
  f.key.driver_version = member(path, device, "\"device\"", "driver_version", json::value_t::string).get<std::string>();
  f.key.compute_units =
      member(path, device, "\"device\"", "compute_units", json::value_t::number_unsigned).get<std::uint32_t>();
  const json& parameters = member(path, doc, "the file", "parameters", json::value_t::object);
  for (const auto& [name, value] : parameters.items()) {
    if (!value.is_string()) fail(path, "\"parameters\".\"" + name + "\" is a " + value.type_name() + ", expected a string");
    try {
      f.tuning.set(name, value.get<std::string>());
    } catch (const std::invalid_argument& e) {
      fail(path, std::string("\"parameters\": ") + e.what());
    }
  }
  f.tuning.source = path.string();
  const auto tuned = doc.find("tuned");
  f.tuned_json = tuned != doc.end() ? tuned->dump() : "{}";
  return f;
}

void write_tuning_file(const fs::path& path, const TuningFile& file) {
  json doc;
  doc["gesturecl_tuning"] = 1;
  doc["device"] = {{"platform", file.key.platform},
                   {"device", file.key.device},
                   {"driver_version", file.key.driver_version},
                   {"compute_units", file.key.compute_units}};
  doc["parameters"] = json::object();
  for (const auto& [name, value] : file.tuning.values()) doc["parameters"][name] = value;
  doc["tuned"] = json::parse(file.tuned_json.empty() ? "{}" : file.tuned_json);
  if (path.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    if (ec) throw TuningFileError(path.string() + ": cannot create its folder: " + ec.message());
  }
  io::write_file_atomic(path.string(), doc.dump(2) + "\n");
}

TuningChoice find_tuning(const DeviceInfo& device, bool selected) {
  const DeviceKey key = DeviceKey::of(device);
  TuningChoice choice;
  if (const char* v = std::getenv("GESTURECL_TUNING"); v != nullptr && *v != '\0') {
    const std::string value = v;
    if (value == "off") {
      choice.why = "off (GESTURECL_TUNING=off: every parameter at its default)";
      return choice;
    }
    TuningFile f = read_tuning_file(value);
    if (f.key != key && !selected) return find_tuning_file(device, key);
    if (f.key != key) {
      throw TuningFileError(value + " (GESTURECL_TUNING) was tuned on " + f.key.label() + ", not on the selected " +
                            key.label() + ": run gesturecl tune on this device");
    }
    choice.tuning = std::move(f.tuning);
    choice.why = value + " (GESTURECL_TUNING)";
    return choice;
  }
  return find_tuning_file(device, key);
}

TuningChoice find_tuning_file(const DeviceInfo&, const DeviceKey& key) {
  TuningChoice choice;
  fs::path path;
  try {
    path = default_tuning_path(key);
  } catch (const TuningFileError& e) {  // no HOME (a service's environment): no file, not a failure
    choice.why = std::string("none (") + e.what() + "): defaults";
    return choice;
  }
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    choice.why = "none (no file at " + path.string() + "; gesturecl tune writes one): defaults";
    return choice;
  }
  TuningFile f = read_tuning_file(path);
  if (f.key != key) {
    choice.why = "none (" + path.string() + " is for " + f.key.label() + "): defaults";
    return choice;
  }
  choice.tuning = std::move(f.tuning);
  choice.why = path.string();
  return choice;
}

}  // namespace gesturecl::tune
