#include "data/dataset_cache.hpp"

#include "io/atomic_file.hpp"
#include "io/text.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "config/model_skeleton.hpp"
#include "io/safetensors.hpp"

namespace gesturecl::data {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

io::Tensor tensor(std::vector<long> shape, const std::vector<float>& v) {
  return {std::move(shape), std::vector<double>(v.begin(), v.end()), "F32"};
}
io::Tensor tensor(std::vector<long> shape, const std::vector<int>& v) {
  return {std::move(shape), std::vector<double>(v.begin(), v.end()), "F32"};
}

const io::Tensor& need(const io::TensorFile& f, const std::string& name, const std::vector<long>& shape,
                       const std::string& path) {
  auto it = f.tensors.find(name);
  if (it == f.tensors.end()) throw data::DataError(path + ": missing tensor '" + name + "'");
  if (it->second.shape != shape) throw data::DataError(path + ": tensor '" + name + "' has the wrong shape");
  return it->second;
}

}  // namespace

// A take's name with every byte that is not part of valid UTF-8 replaced by '_': the name of
// its cache file and its entry in dataset.json (JSON holds UTF-8 only), so that a take named in
// Latin-1 is kept rather than failing the whole index.
std::string utf8_name(const std::string& name) {
  std::string out;
  for (size_t i = 0; i < name.size();) {
    const auto c = static_cast<unsigned char>(name[i]);
    const size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
    bool ok = n > 0 && i + n <= name.size();
    for (size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(name[i + k]) >> 6) == 0x2;
    if (ok) {
      out.append(name, i, n);
      i += n;
    } else {
      out += '_';
      ++i;
    }
  }
  return out;
}

std::string normalisation_json(const data::Normalisation& z) {
  return json{{"speech_mean", z.speech_mean}, {"speech_std", z.speech_std}, {"motion_mean", z.motion_mean},
              {"motion_std", z.motion_std}}
      .dump();
}

// z[key] as floats, each checked to be a number: "normalisation.motion_mean[0] is null".
std::vector<float> number_array(const json& z, const char* key, const std::string& source) {
  if (!z.is_object() || !z.contains(key) || !z[key].is_array()) {
    throw data::DataError(source + ": the normalisation has no array '" + key + "'");
  }
  std::vector<float> out;
  for (const json& v : z[key]) {
    if (!v.is_number()) {
      throw data::DataError(source + ": the normalisation's " + key + "[" + std::to_string(out.size()) + "] is " +
                            io::shortened(v.dump()) + ", not a number");
    }
    out.push_back(v.get<float>());
  }
  return out;
}

data::Normalisation normalisation_from(const json& z, const std::string& source) {
  return {number_array(z, "speech_mean", source), number_array(z, "speech_std", source),
          number_array(z, "motion_mean", source), number_array(z, "motion_std", source)};
}

// j[key] as an int: a JSON integer in int's range (nlohmann's get<int> of 1e83 or of 2.5 would
// be undefined or truncated; fuzz_dataset found the first). Absent: `fallback`, or an error
// when there is none.
int whole_number(const json& j, const char* key, const std::string& where, std::optional<int> fallback = {}) {
  if (!j.is_object() || !j.contains(key)) {
    if (fallback) return *fallback;
    throw data::DataError(where + ": has no '" + key + "'");
  }
  const json& v = j[key];
  bool ok = false;
  if (v.is_number_unsigned()) {
    ok = v.get<unsigned long long>() <= unsigned(std::numeric_limits<int>::max());
  } else if (v.is_number_integer()) {
    const long long x = v.get<long long>();
    ok = x >= std::numeric_limits<int>::min() && x <= std::numeric_limits<int>::max();
  }
  if (!ok) throw data::DataError(where + ": '" + key + "' is " + io::shortened(v.dump()) + ", not a whole number in int's range");
  return int(v.get<long long>());
}

// j[key] of the JSON kind `want` (an object, an array, a string, a number), or an error in
// words naming the file's place and what is there instead: "dataset.json: takes[2]: 'name'
// is a JSON number, where a string belongs" (never nlohmann's "cannot use at() with number").
const json& field(const json& j, const char* key, json::value_t want, const std::string& where) {
  if (!j.is_object()) {
    throw data::DataError(where + ": a JSON " + std::string(j.type_name()) + ", where an object with '" + key +
                          "' belongs");
  }
  if (!j.contains(key)) throw data::DataError(where + ": has no '" + key + "'");
  const json& v = j[key];
  const bool number = want == json::value_t::number_float;
  const bool ok = number ? v.is_number() : v.type() == want;
  if (!ok) {
    const char* kind = want == json::value_t::object  ? "an object"
                       : want == json::value_t::array ? "an array"
                       : want == json::value_t::string ? "a string"
                                                        : "a number";
    throw data::DataError(where + ": '" + key + "' is a JSON " + std::string(v.type_name()) + ", where " + kind +
                          " belongs");
  }
  return v;
}
std::string string_field(const json& j, const char* key, const std::string& where) {
  return field(j, key, json::value_t::string, where).get<std::string>();
}

// A take's speech rows: 26 MFCC and F0 (data/dataset.hpp).
constexpr size_t kSpeechColumns = 27;

void check_normalisation(const data::Normalisation& n, const std::string& source) {
  const auto check = [&](const std::vector<float>& v, size_t want, const char* what, bool deviation) {
    if (v.size() != want) {
      throw data::DataError(source + ": the normalisation has " + std::to_string(v.size()) + " " + what + "s, not " +
                            std::to_string(want));
    }
    for (size_t k = 0; k < v.size(); ++k) {
      if (!std::isfinite(v[k]) || (deviation && !(v[k] > 0))) {
        std::ostringstream value;
        value << v[k];
        throw data::DataError(source + ": the normalisation's " + what + " " + std::to_string(k) + " is " + value.str() +
                              (deviation ? " (must be finite and positive)" : " (must be finite)"));
      }
    }
  };
  check(n.speech_mean, kSpeechColumns, "speech mean", false);
  check(n.speech_std, kSpeechColumns, "speech deviation", true);
  check(n.motion_mean, 3 * size_t(config::kModelJoints), "motion mean", false);
  check(n.motion_std, 3 * size_t(config::kModelJoints), "motion deviation", true);
}

data::Normalisation parse_normalisation(const std::string& text, const std::string& source) {
  if (text.empty() || text == "{}") throw data::DataError(source + ": holds no normalisation");
  try {
    const json z = json::parse(text);
    const data::Normalisation n = normalisation_from(z, source);
    check_normalisation(n, source);
    return n;
  } catch (const json::exception& e) {
    throw data::DataError(source + ": unreadable normalisation: " + io::untagged(e.what()));
  }
}

void write_take(const std::string& path, const data::PreparedTake& t, const data::Take& source) {
  io::TensorFile f;
  const long n = t.frames;
  f.tensors["speech"] = tensor({n, 27}, t.speech);
  f.tensors["motion"] = tensor({n, 63}, t.motion);
  f.tensors["phase6"] = tensor({n}, t.phase6);
  f.tensors["phase4"] = tensor({n}, t.phase4);
  f.metadata = {{"take", t.name},        {"audio", source.audio}, {"motion", source.motion},
                {"annotation", source.annotation}, {"fps", "100"}, {"frames", std::to_string(n)},
                {"audio_seconds", std::to_string(t.audio_seconds)}, {"motion_seconds", std::to_string(t.motion_seconds)}};
  io::write_safetensors(path, f);
}

data::PreparedTake read_take(const std::string& path) {
  const io::TensorFile f = io::read_safetensors(path);
  data::PreparedTake t;
  auto it = f.metadata.find("take");
  if (it == f.metadata.end()) throw data::DataError(path + ": not a prepared take (no 'take' metadata)");
  t.name = it->second;
  auto fr = f.tensors.find("speech");
  if (fr == f.tensors.end() || fr->second.shape.size() != 2) throw data::DataError(path + ": missing tensor 'speech'");
  t.frames = static_cast<int>(fr->second.shape[0]);
  const long n = t.frames;
  const auto& s = need(f, "speech", {n, 27}, path).values;
  const auto& m = need(f, "motion", {n, 63}, path).values;
  const auto& p6 = need(f, "phase6", {n}, path).values;
  const auto& p4 = need(f, "phase4", {n}, path).values;
  t.speech.assign(s.begin(), s.end());
  t.motion.assign(m.begin(), m.end());
  for (double v : p6) t.phase6.push_back(static_cast<int>(v));
  for (double v : p4) t.phase4.push_back(static_cast<int>(v));
  return t;
}

void write_cache(const std::string& dir, const DatasetCache& c) {
  json takes = json::array(), segments = json::array();
  for (const auto& t : c.takes) takes.push_back({{"name", t.name}, {"frames", t.frames}, {"annotated_frames", t.annotated_frames()}});
  for (const auto& s : c.validation) segments.push_back({{"take", c.takes[size_t(s.take)].name}, {"start", s.start}, {"end", s.end}});
  const json index = {{"format", "gesturecl-dataset"},
                      {"format_version", kDatasetFormatVersion},
                      {"fps", 100},
                      {"motion_unit", "cm"},
                      {"joint_map", {{"name", c.joint_map.name}, {"source", c.joint_map.source}, {"scale", c.joint_map.scale},
                                     {"hold_frames", c.joint_map.hold_frames}}},
                      {"takes", takes},
                      {"skipped", c.skipped},
                      {"validation", segments},
                      {"normalisation", json::parse(normalisation_json(c.normalisation))},
                      {"config", c.config}};
  io::write_file_atomic((fs::path(dir) / "dataset.json").string(),
                          index.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
}

DatasetCache read_cache(const std::string& dir) {
  // Shared while it reads: a `prepare` replacing this cache now is refused, and this read is
  // refused while one runs (io/folder_lock.hpp).
  const io::FolderLock lock(dir, io::FolderLock::Mode::Shared, "gesturecl reading a prepared dataset");
  const std::string path = (fs::path(dir) / "dataset.json").string();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw data::DataError(path + ": no prepared dataset here (run gesturecl prepare)");
  const std::string text = io::read_small_file(path, "a dataset index (dataset.json)", 1u << 30);
  json index;
  try {
    index = json::parse(text);
  } catch (const json::exception& e) {
    throw data::DataError(path + ": not valid JSON: " + io::untagged(e.what()));
  }
  if (!index.is_object()) {
    throw data::DataError(path + ": not a gesturecl dataset index (a JSON " + std::string(index.type_name()) +
                          ", where an object with format, takes, validation and normalisation belongs)");
  }
  if (!index.contains("format") || !index["format"].is_string() || index["format"] != "gesturecl-dataset") {
    throw data::DataError(path + ": not a gesturecl dataset (its 'format' is not \"gesturecl-dataset\")");
  }
  const int version = whole_number(index, "format_version", path, 0);
  if (version == 1) {
    throw data::DataError(path + ": a dataset of format version 1, prepared before speech rows were centred on their "
                          "instant and before every joint map gave centimetres; run gesturecl prepare again");
  }
  if (version != kDatasetFormatVersion) {
    throw data::DataError(path + ": dataset format version " + std::to_string(version) + "; this gesturecl reads version " +
                          std::to_string(kDatasetFormatVersion));
  }
  DatasetCache c;
  try {
    if (string_field(index, "motion_unit", path) != "cm") throw data::DataError(path + ": motion_unit must be \"cm\"");
    const json& m = field(index, "joint_map", json::value_t::object, path);
    const std::string at_map = path + ": joint_map";
    c.joint_map.name = string_field(m, "name", at_map);
    c.joint_map.source = string_field(m, "source", at_map);
    c.joint_map.scale = field(m, "scale", json::value_t::number_float, at_map).get<double>();
    c.joint_map.hold_frames = whole_number(m, "hold_frames", at_map);
    std::map<std::string, int> by_name;
    const json& takes = field(index, "takes", json::value_t::array, path);
    for (size_t k = 0; k < takes.size(); ++k) {
      const std::string name = string_field(takes[k], "name", path + ": takes[" + std::to_string(k) + "]");
      by_name[name] = static_cast<int>(c.takes.size());
      c.takes.push_back(read_take((fs::path(dir) / "takes" / (name + ".safetensors")).string()));
    }
    const json& validation = field(index, "validation", json::value_t::array, path);
    for (size_t k = 0; k < validation.size(); ++k) {
      const json& s = validation[k];
      const std::string at = path + ": validation[" + std::to_string(k) + "]";
      const std::string take = string_field(s, "take", at);
      if (by_name.count(take) == 0) throw data::DataError(at + ": take '" + io::shortened(take) + "' is not listed in 'takes'");
      data::Segment seg{by_name.at(take), whole_number(s, "start", at), whole_number(s, "end", at)};
      const int frames = c.takes[size_t(seg.take)].frames;
      if (seg.start < 0 || seg.end <= seg.start || seg.end > frames) {
        throw data::DataError(path + ": validation segment [" + std::to_string(seg.start) + ", " + std::to_string(seg.end) +
                              ") of take '" + c.takes[size_t(seg.take)].name + "' is not inside its " +
                              std::to_string(frames) + " frames (start < end)");
      }
      c.validation.push_back(seg);
    }
    c.normalisation = normalisation_from(field(index, "normalisation", json::value_t::object, path), path);
    check_normalisation(c.normalisation, path);
    const json& skipped = field(index, "skipped", json::value_t::array, path);
    for (size_t k = 0; k < skipped.size(); ++k) {
      if (!skipped[k].is_string()) {
        throw data::DataError(path + ": skipped[" + std::to_string(k) + "] is a JSON " + std::string(skipped[k].type_name()) +
                              ", where a string belongs");
      }
      c.skipped.push_back(skipped[k].get<std::string>());
    }
    if (index.contains("config")) c.config = string_field(index, "config", path);
  } catch (const json::exception& e) {
    throw data::DataError(path + ": not the index prepare writes (" + io::untagged(e.what()) + ")");
  } catch (const std::out_of_range&) {
    throw data::DataError(path + ": a validation segment names a take that is not listed");
  }
  return c;
}

DatasetCache prepare_dataset(const std::string& data_dir, const std::string& cache_dir, const config::Config& config,
                             const config::JointMap& map, const std::function<void(const std::string&)>& report) {
  // The source folder is read throughout (a synth writing it now is refused, and it is refused).
  const io::FolderLock source_lock(data_dir, io::FolderLock::Mode::Shared, "gesturecl prepare reading a corpus");
  std::vector<std::string> unpaired;
  std::string layout;
  const std::vector<data::Take> takes = data::find_takes(data_dir, &unpaired, &layout);
  if (!layout.empty()) report(data_dir + ": " + layout);
  DatasetCache c;
  c.config = config.text;
  c.joint_map = map;
  for (const std::string& u : unpaired) {
    c.skipped.push_back(u);
    report("skipped " + u);
  }
  // Written as a unit (io/atomic_file.hpp): into a staging folder beside cache_dir, renamed
  // to it once dataset.json is written, so a kill or a full disk leaves the previous cache (or
  // none), never an old dataset.json beside new takes. Only a folder that is a cache already
  // (or empty) is replaced.
  io::StagingDir staging(
      cache_dir,
      [](const std::string& dir) {
        std::error_code ec;
        return fs::exists(fs::path(dir) / "dataset.json", ec) ||
               (fs::exists(fs::path(dir) / "takes", ec) && std::distance(fs::directory_iterator(dir, ec), {}) == 1);
      },
      "prepared dataset (it has no dataset.json)");
  fs::create_directories(fs::path(staging.path()) / "takes");
  data::PrepareOptions o;
  o.features = config.features;
  o.joint_map = map;
  o.length_tolerance = config.data.length_tolerance;
  o.annotation_tier = config.data.annotation_tier;
  o.allow_narrowband = config.data.allow_narrowband;
  for (size_t i = 0; i < takes.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string counter = "[" + std::to_string(i + 1) + "/" + std::to_string(takes.size()) + "] ";
    try {
      data::PreparedTake p = data::prepare_take(takes[i], o);
      p.name = utf8_name(p.name);
      write_take((fs::path(staging.path()) / "takes" / (p.name + ".safetensors")).string(), p, takes[i]);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::ostringstream line;
      line << counter << p.name << ": " << std::fixed << std::setprecision(1) << p.frames / 100.0 << " s, "
           << p.frames << " frames at 100 fps, " << p.annotated_frames() << " annotated (" << secs << " s)";
      report(line.str());
      for (const std::string& w : p.warnings) report(counter + "warning: " + w);
      c.takes.push_back(std::move(p));
    } catch (const std::exception& e) {
      c.skipped.push_back(takes[i].name + ": " + e.what());
      report(counter + "skipped " + takes[i].name + ": " + e.what());
    }
  }
  if (c.takes.empty()) throw data::DataError(data_dir + ": no take could be prepared");
  c.validation = data::choose_validation(c.takes, config.data.validation_segments, config.data.validation_seconds,
                                         config.seed);
  bool annotated = false;
  for (const data::PreparedTake& t : c.takes) annotated = annotated || t.annotated_frames() > 0;
  if (int(c.validation.size()) < config.data.validation_segments) {
    report("validation: " + std::to_string(c.validation.size()) + " of " + std::to_string(config.data.validation_segments) +
           " segments of " + io::number(config.data.validation_seconds) + " s fit in the " +
           (annotated ? "annotated time of the takes" : "takes"));
  }
  if (!annotated) {
    report("no take has phase annotations (NAME.tsv, .eaf or .anvil): the validation segments come from all "
           "frames, and train leaves out the phase classifier and the phase discriminator (as --without phase)");
  }
  c.normalisation = data::compute_normalisation(c.takes, c.validation);
  check_normalisation(c.normalisation, cache_dir + " (the normalisation of the prepared takes)");
  write_cache(staging.path(), c);
  staging.commit();
  return c;
}

}  // namespace gesturecl::data
