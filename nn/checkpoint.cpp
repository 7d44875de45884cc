#include "nn/checkpoint.hpp"

#include <cmath>

#include <set>
#include <sstream>

#include "io/safetensors.hpp"

namespace gesturecl::nn {

namespace {

const char* kFormat = "gesturecl-checkpoint";

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw CheckpointError("checkpoint " + path + ": " + problem);
}

std::string shape_text(const std::vector<long>& shape) {
  std::ostringstream s;
  s << "(";
  for (size_t i = 0; i < shape.size(); ++i) s << (i ? ", " : "") << shape[i];
  s << ")";
  return s.str();
}

// Every tensor of a network: its parameters and its state, with their device buffers.
struct Entry {
  std::string name;
  std::vector<long> shape;
  Buffer<float>* buffer;
};
std::vector<Entry> entries(Network& net) {
  std::vector<Entry> out;
  for (Param* p : net.params()) out.push_back({p->name, {p->shape.begin(), p->shape.end()}, &p->value});
  for (const StateTensor& s : net.state()) out.push_back({s.name, {s.shape.begin(), s.shape.end()}, s.buffer});
  return out;
}

std::string get(const std::map<std::string, std::string>& m, const std::string& key,
                const std::string& path) {
  auto it = m.find(key);
  if (it == m.end()) fail(path, "metadata has no '" + key + "'");
  return it->second;
}

}  // namespace

CheckpointInfo checkpoint_info(const io::TensorFile& file, const std::string& path) {
  const auto& m = file.metadata;
  auto format = m.find("format");
  if (format == m.end() || format->second != kFormat) {
    fail(path, "not a gesturecl checkpoint (metadata 'format' is " +
                   (format == m.end() ? std::string("missing") : "'" + format->second + "'") + ")");
  }
  const std::string version = get(m, "format_version", path);
  CheckpointInfo info;
  info.format_version = -1;
  for (int v = kOldestCheckpointFormatVersion; v <= kCheckpointFormatVersion; ++v)
    if (version == std::to_string(v)) info.format_version = v;
  if (info.format_version < 0) {
    fail(path, "unknown format version '" + version + "' (this build reads versions " +
                   std::to_string(kOldestCheckpointFormatVersion) + " to " +
                   std::to_string(kCheckpointFormatVersion) + ")");
  }
  info.config = get(m, "config", path);
  info.stage = get(m, "stage", path);
  const std::string step = get(m, "step", path);
  try {
    size_t used = 0;
    info.step = std::stol(step, &used);
    if (used != step.size()) throw std::invalid_argument(step);
  } catch (const std::exception&) {
    fail(path, "metadata 'step' is not an integer: '" + step + "'");
  }
  info.normalisation = get(m, "normalisation", path);
  if (auto ts = m.find("train_state"); ts != m.end()) info.train_state = ts->second;
  if (auto pv = m.find("provenance"); pv != m.end()) info.provenance = pv->second;
  std::stringstream names(get(m, "networks", path));
  for (std::string n; std::getline(names, n, ',');) info.networks.push_back(n);
  auto order = m.find("layer_order");
  if (order != m.end()) {
    std::stringstream layers(order->second);
    for (std::string l; std::getline(layers, l, ',');) info.layer_order.push_back(l);
  }
  return info;
}

namespace {
// A checkpoint never holds a value that is not finite: a spoiled tensor (a fault, a diverged
// run) stops the write, and the file already there stays.
void require_finite(const std::string& path, const std::string& tensor, const std::vector<float>& v, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) {
      throw std::runtime_error(path + ": not written: " + tensor + "[" + std::to_string(i) + "] is " +
                               std::to_string(v[i]) + ", not a finite number (the file there before, if any, is kept)");
    }
  }
}
}  // namespace

void save_checkpoint(const std::string& path, const std::vector<Network*>& networks,
                     const CheckpointInfo& info, const std::vector<StateTensor>& extra) {
  io::TensorFile file;
  std::string names, layers;
  std::set<std::string> seen;
  for (Network* net : networks) {
    names += (names.empty() ? "" : ",") + net->name();
    for (const Entry& e : entries(*net)) {
      // "<network>.<layer>.<tensor>": params() lists the layers in forward order.
      const std::string layer = e.name.substr(0, e.name.rfind('.'));
      if (seen.insert(layer).second) layers += (layers.empty() ? "" : ",") + layer;
      const std::vector<float> v = e.buffer->download();
      size_t n = 1;
      for (long d : e.shape) n *= size_t(d);
      require_finite(path, e.name, v, n);
      file.tensors[e.name] = io::Tensor{e.shape, std::vector<double>(v.begin(), v.begin() + n), "F32"};
    }
  }
  for (const StateTensor& e : extra) {
    const std::vector<float> v = e.buffer->download();
    size_t n = 1;
    for (int d : e.shape) n *= size_t(d);
    require_finite(path, e.name, v, n);
    file.tensors[e.name] = io::Tensor{{e.shape.begin(), e.shape.end()}, std::vector<double>(v.begin(), v.begin() + n), "F32"};
  }
  file.metadata = {{"format", kFormat},
                   {"format_version", std::to_string(kCheckpointFormatVersion)},
                   {"networks", names},
                   {"config", info.config},
                   {"stage", info.stage},
                   {"step", std::to_string(info.step)},
                   {"normalisation", info.normalisation},
                   {"layer_order", layers},
                   {"train_state", info.train_state},
                   {"provenance", info.provenance}};
  io::write_safetensors(path, file);
}

CheckpointInfo read_checkpoint_info(const std::string& path) {
  io::TensorFile file;
  try {
    file = io::read_safetensors(path);
  } catch (const std::runtime_error& e) {
    throw CheckpointError(std::string("checkpoint ") + e.what());
  }
  return checkpoint_info(file, path);
}

CheckpointInfo load_checkpoint(const std::string& path, const std::vector<Network*>& networks,
                               const std::vector<StateTensor>& extra) {
  io::TensorFile file;
  try {
    file = io::read_safetensors(path);
  } catch (const std::runtime_error& e) {
    throw CheckpointError(std::string("checkpoint ") + e.what());
  }
  CheckpointInfo info = checkpoint_info(file, path);

  // Check everything first.
  std::vector<std::pair<const Entry, const io::Tensor*>> plan;
  for (Network* net : networks) {
    bool listed = false;
    std::string held;
    for (const std::string& n : info.networks) {
      listed = listed || n == net->name();
      held += (held.empty() ? "" : ", ") + n;
    }
    if (!listed) fail(path, "holds no " + net->name() + " (it holds: " + held + ")");
    if (info.format_version < 2 && net->name() == "minibatch_discriminator") {
      fail(path, "format version " + std::to_string(info.format_version) +
                     " holds a minibatch discriminator without the second feed-forward layer that "
                     "version 2 added (paper Figure 6 b); train or init it again");
    }
    std::set<std::string> expected;
    for (const Entry& e : entries(*net)) {
      expected.insert(e.name);
      auto it = file.tensors.find(e.name);
      if (it == file.tensors.end()) fail(path, "missing tensor '" + e.name + "'");
      if (it->second.shape != e.shape) {
        fail(path, "tensor '" + e.name + "' has shape " + shape_text(it->second.shape) +
                       ", the network needs " + shape_text(e.shape));
      }
      plan.emplace_back(e, &it->second);
    }
    const std::string prefix = net->name() + ".";
    for (const auto& [name, t] : file.tensors) {
      if (name.compare(0, prefix.size(), prefix) == 0 && !expected.count(name)) {
        fail(path, "tensor '" + name + "' is not part of " + net->name() +
                       " as configured (a checkpoint of another configuration?)");
      }
    }
  }
  for (const StateTensor& s : extra) {
    const Entry e{s.name, {s.shape.begin(), s.shape.end()}, s.buffer};
    auto it = file.tensors.find(e.name);
    if (it == file.tensors.end()) fail(path, "missing tensor '" + e.name + "'");
    if (it->second.shape != e.shape) {
      fail(path, "tensor '" + e.name + "' has shape " + shape_text(it->second.shape) + ", the run needs " +
                     shape_text(e.shape));
    }
    plan.emplace_back(e, &it->second);
  }
  // Then load.
  for (const auto& [e, t] : plan) {
    e.buffer->upload(std::vector<float>(t->values.begin(), t->values.end()));
  }
  return info;
}

}  // namespace gesturecl::nn
