#include "nn/safetensors.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace gesturecl::nn {

namespace {

std::size_t element_count(const std::vector<long>& shape) {
  std::size_t n = 1;
  for (long d : shape) n *= static_cast<std::size_t>(d);
  return n;
}

std::size_t dtype_size(const std::string& path, const std::string& name, const std::string& dtype) {
  if (dtype == "F32") return 4;
  if (dtype == "F64") return 8;
  throw std::runtime_error(path + ": tensor '" + name + "' has dtype '" + dtype +
                           "'; only F32 and F64 are supported");
}

[[noreturn]] void bad(const std::string& path, const std::string& problem) {
  throw std::runtime_error(path + ": not a valid safetensors file: " + problem);
}

}  // namespace

void write_safetensors(const std::string& path, const TensorFile& file) {
  nlohmann::json header = nlohmann::json::object();
  std::size_t offset = 0;
  for (const auto& [name, t] : file.tensors) {
    if (element_count(t.shape) != t.values.size()) {
      throw std::runtime_error(path + ": tensor '" + name + "' has " +
                               std::to_string(t.values.size()) + " values for its shape");
    }
    const std::size_t bytes = t.values.size() * dtype_size(path, name, t.dtype);
    header[name] = {{"dtype", t.dtype}, {"shape", t.shape}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  if (!file.metadata.empty()) header["__metadata__"] = file.metadata;
  std::string text = header.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  text.append((8 - text.size() % 8) % 8, ' ');  // keep the data 8-byte aligned

  const std::string tmp = path + ".tmp";
  {
    errno = 0;
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(tmp + ": cannot open for writing (" + std::strerror(errno) + ")");
    const std::uint64_t n = text.size();
    unsigned char len[8];
    for (int i = 0; i < 8; ++i) len[i] = static_cast<unsigned char>(n >> (8 * i));
    out.write(reinterpret_cast<const char*>(len), 8);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    for (const auto& [name, t] : file.tensors) {
      if (t.dtype == "F32") {
        std::vector<float> f(t.values.begin(), t.values.end());
        out.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size() * 4));
      } else {
        out.write(reinterpret_cast<const char*>(t.values.data()),
                  static_cast<std::streamsize>(t.values.size() * 8));
      }
    }
    out.flush();
    if (!out) {
      // A full disk (or a file-size limit): say why, and leave no partial file; the file at
      // path, if any, is untouched.
      const std::string why = errno != 0 ? std::strerror(errno) : "unknown error";
      out.close();
      std::remove(tmp.c_str());
      throw std::runtime_error(path + ": cannot write (" + why + "); the previous file, if any, is kept");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename " + tmp + " over it");
  }
}

TensorFile read_safetensors(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 8) bad(path, "shorter than the 8-byte header length");
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  if (n > bytes.size() - 8) bad(path, "header length " + std::to_string(n) + " runs past the end of the file (truncated?)");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(bytes.begin() + 8, bytes.begin() + 8 + static_cast<long>(n));
  } catch (const nlohmann::json::exception& e) {
    bad(path, std::string("header is not JSON: ") + e.what());
  }
  if (!header.is_object()) bad(path, "header is not a JSON object");
  const std::size_t data_start = 8 + n, data_size = bytes.size() - data_start;

  TensorFile file;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      for (const auto& [k, v] : entry.items()) {
        if (!v.is_string()) bad(path, "metadata '" + k + "' is not a string");
        file.metadata[k] = v.get<std::string>();
      }
      continue;
    }
    try {
      Tensor t;
      t.dtype = entry.at("dtype").get<std::string>();
      t.shape = entry.at("shape").get<std::vector<long>>();
      const auto offsets = entry.at("data_offsets").get<std::vector<std::size_t>>();
      const std::size_t size = dtype_size(path, name, t.dtype), count = element_count(t.shape);
      if (offsets.size() != 2 || offsets[1] < offsets[0] || offsets[1] - offsets[0] != count * size) {
        bad(path, "tensor '" + name + "' has data offsets that do not match its shape");
      }
      if (offsets[1] > data_size) {
        bad(path, "tensor '" + name + "' ends at byte " + std::to_string(offsets[1]) +
                      " of a data section of " + std::to_string(data_size) + " bytes (truncated?)");
      }
      const char* p = bytes.data() + data_start + offsets[0];
      t.values.resize(count);
      for (std::size_t i = 0; i < count; ++i) {
        if (size == 4) {
          float f;
          std::memcpy(&f, p + 4 * i, 4);
          t.values[i] = f;
        } else {
          std::memcpy(&t.values[i], p + 8 * i, 8);
        }
      }
      file.tensors[name] = std::move(t);
    } catch (const nlohmann::json::exception& e) {
      bad(path, "tensor '" + name + "': " + e.what());
    }
  }
  return file;
}

}  // namespace gesturecl::nn
