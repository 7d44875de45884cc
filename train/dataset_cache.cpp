#include "train/dataset_cache.hpp"

#include "data/atomic_file.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "nn/safetensors.hpp"

namespace gesturecl::train {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

nn::Tensor tensor(std::vector<long> shape, const std::vector<float>& v) {
  return {std::move(shape), std::vector<double>(v.begin(), v.end()), "F32"};
}
nn::Tensor tensor(std::vector<long> shape, const std::vector<int>& v) {
  return {std::move(shape), std::vector<double>(v.begin(), v.end()), "F32"};
}

const nn::Tensor& need(const nn::TensorFile& f, const std::string& name, const std::vector<long>& shape,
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

data::Normalisation parse_normalisation(const std::string& text, const std::string& source) {
  if (text.empty() || text == "{}") throw data::DataError(source + ": holds no normalisation");
  try {
    const json z = json::parse(text);
    data::Normalisation n{z.at("speech_mean"), z.at("speech_std"), z.at("motion_mean"), z.at("motion_std")};
    if (n.speech_std.size() != n.speech_mean.size() || n.motion_std.size() != n.motion_mean.size())
      throw data::DataError(source + ": the normalisation's means and deviations differ in count");
    for (float s : n.speech_std)
      if (!(s > 0)) throw data::DataError(source + ": a speech deviation of the normalisation is not positive");
    for (float s : n.motion_std)
      if (!(s > 0)) throw data::DataError(source + ": a motion deviation of the normalisation is not positive");
    return n;
  } catch (const json::exception& e) {
    throw data::DataError(source + ": unreadable normalisation: " + e.what());
  }
}

void write_take(const std::string& path, const data::PreparedTake& t, const data::Take& source) {
  nn::TensorFile f;
  const long n = t.frames;
  f.tensors["speech"] = tensor({n, 27}, t.speech);
  f.tensors["motion"] = tensor({n, 63}, t.motion);
  f.tensors["phase6"] = tensor({n}, t.phase6);
  f.tensors["phase4"] = tensor({n}, t.phase4);
  f.metadata = {{"take", t.name},        {"audio", source.audio}, {"motion", source.motion},
                {"annotation", source.annotation}, {"fps", "100"}, {"frames", std::to_string(n)},
                {"audio_seconds", std::to_string(t.audio_seconds)}, {"motion_seconds", std::to_string(t.motion_seconds)}};
  nn::write_safetensors(path, f);
}

data::PreparedTake read_take(const std::string& path) {
  const nn::TensorFile f = nn::read_safetensors(path);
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
  data::write_file_atomic((fs::path(dir) / "dataset.json").string(),
                          index.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
}

DatasetCache read_cache(const std::string& dir) {
  const std::string path = (fs::path(dir) / "dataset.json").string();
  std::ifstream in(path);
  if (!in) throw data::DataError(path + ": no prepared dataset here (run gesturecl prepare)");
  json index;
  try {
    index = json::parse(in);
  } catch (const json::exception& e) {
    throw data::DataError(path + ": not valid JSON: " + e.what());
  }
  if (index.value("format", "") != "gesturecl-dataset") throw data::DataError(path + ": not a gesturecl dataset");
  const int version = index.value("format_version", 0);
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
    if (index.at("motion_unit") != "cm") throw data::DataError(path + ": motion_unit must be \"cm\"");
    const auto& m = index.at("joint_map");
    c.joint_map.name = m.at("name");
    c.joint_map.source = m.at("source");
    c.joint_map.scale = m.at("scale");
    c.joint_map.hold_frames = m.at("hold_frames");
    std::map<std::string, int> by_name;
    for (const auto& t : index.at("takes")) {
      const std::string name = t.at("name");
      by_name[name] = static_cast<int>(c.takes.size());
      c.takes.push_back(read_take((fs::path(dir) / "takes" / (name + ".safetensors")).string()));
    }
    for (const auto& s : index.at("validation")) c.validation.push_back({by_name.at(s.at("take")), s.at("start"), s.at("end")});
    const auto& z = index.at("normalisation");
    c.normalisation = {z.at("speech_mean"), z.at("speech_std"), z.at("motion_mean"), z.at("motion_std")};
    c.skipped = index.at("skipped").get<std::vector<std::string>>();
    c.config = index.value("config", "");
  } catch (const json::exception& e) {
    throw data::DataError(path + ": " + e.what());
  } catch (const std::out_of_range&) {
    throw data::DataError(path + ": a validation segment names a take that is not listed");
  }
  return c;
}

DatasetCache prepare_dataset(const std::string& data_dir, const std::string& cache_dir, const Config& config,
                             const data::JointMap& map, const std::function<void(const std::string&)>& report) {
  std::vector<std::string> unpaired;
  const std::vector<data::Take> takes = data::find_takes(data_dir, &unpaired);
  DatasetCache c;
  c.config = config.text;
  c.joint_map = map;
  for (const std::string& u : unpaired) {
    c.skipped.push_back(u);
    report("skipped " + u);
  }
  fs::create_directories(fs::path(cache_dir) / "takes");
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
      write_take((fs::path(cache_dir) / "takes" / (p.name + ".safetensors")).string(), p, takes[i]);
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
           " segments of " + std::to_string(config.data.validation_seconds) + " s fit in the " +
           (annotated ? "annotated time of the takes" : "takes"));
  }
  if (!annotated) report("validation: no take is annotated, so the segments come from all frames");
  c.normalisation = data::compute_normalisation(c.takes, c.validation);
  write_cache(cache_dir, c);
  return c;
}

}  // namespace gesturecl::train
