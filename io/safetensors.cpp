#include "io/safetensors.hpp"

#include "io/atomic_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace gesturecl::io {

namespace {

// The header-size limit of the reference implementation (safetensors' MAX_HEADER_SIZE).
constexpr std::uint64_t kMaxHeaderBytes = 100'000'000;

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

  TempFile tmp(path + ".tmp");
  {
    errno = 0;
    std::ofstream out(tmp.path(), std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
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
      // A full disk (or a file-size limit): say why; the temporary file goes with `tmp`, and
      // the file at path, if any, is untouched.
      const std::string why = errno != 0 ? std::strerror(errno) : "unknown error";
      throw std::runtime_error(path + ": cannot write (" + why + "); the previous file, if any, is kept");
    }
  }
  tmp.commit(path);
}

TensorFile read_safetensors(const std::string& path) {
  // Only a regular file: /dev/zero, a FIFO or a folder would be read forever or not at all.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw std::runtime_error(path + ": cannot open for reading (no such file)");
  if (!std::filesystem::is_regular_file(status)) bad(path, "not a regular file");
  const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot read its size (" + ec.message() + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  if (file_size < 8) bad(path, "shorter than the 8-byte header length");
  unsigned char len[8];
  in.read(reinterpret_cast<char*>(len), 8);
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<std::uint64_t>(len[i]) << (8 * i);
  if (n > file_size - 8) bad(path, "header length " + std::to_string(n) + " runs past the end of the file (truncated?)");
  if (n > kMaxHeaderBytes) {
    bad(path, "header length " + std::to_string(n) + " is over the format's limit of " + std::to_string(kMaxHeaderBytes) + " bytes");
  }
  std::string text(static_cast<std::size_t>(n), '\0');
  in.read(text.data(), static_cast<std::streamsize>(n));
  const std::size_t data_start = 8 + n, data_size = static_cast<std::size_t>(file_size - data_start);
  std::string data(data_size, '\0');
  in.read(data.data(), static_cast<std::streamsize>(data_size));
  if (!in) bad(path, "shorter than its size says (changed while being read?)");

  nlohmann::json header;
  try {
    header = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    bad(path, std::string("header is not JSON: ") + e.what());
  }
  if (!header.is_object()) bad(path, "header is not a JSON object");

  TensorFile file;
  std::vector<std::pair<std::size_t, std::size_t>> extents;  // [begin, end) of every tensor
  std::map<std::size_t, std::string> by_begin;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      if (!entry.is_object()) bad(path, "__metadata__ is not an object");
      for (const auto& [k, v] : entry.items()) {
        if (!v.is_string()) bad(path, "metadata '" + k + "' is not a string");
        file.metadata[k] = v.get<std::string>();
      }
      continue;
    }
    const std::string where = "tensor '" + name + "'";
    if (!entry.is_object()) bad(path, where + " is not an object");
    if (!entry.contains("dtype") || !entry["dtype"].is_string()) bad(path, where + " has no dtype string");
    if (!entry.contains("shape") || !entry["shape"].is_array()) bad(path, where + " has no shape array");
    if (!entry.contains("data_offsets") || !entry["data_offsets"].is_array()) bad(path, where + " has no data_offsets array");
    Tensor t;
    t.dtype = entry["dtype"].get<std::string>();
    const std::size_t size = dtype_size(path, name, t.dtype);
    // Every dimension a non-negative integer, and their product (in bytes) inside the data
    // section: checked as it is formed, so it cannot overflow.
    std::size_t bytes = size;
    for (const auto& d : entry["shape"]) {
      if (!d.is_number_integer() || d.get<long long>() < 0) {
        bad(path, where + " has a dimension that is not a non-negative integer (" + d.dump() + ")");
      }
      const auto dim = d.get<unsigned long long>();
      if (dim > data_size || (dim != 0 && bytes > data_size / dim)) {
        bad(path, where + "'s shape " + entry["shape"].dump() + " needs more bytes than the data section's " +
                      std::to_string(data_size));
      }
      bytes *= static_cast<std::size_t>(dim);
      t.shape.push_back(static_cast<long>(dim));
    }
    const auto& offsets = entry["data_offsets"];
    if (offsets.size() != 2 || !offsets[0].is_number_unsigned() || !offsets[1].is_number_unsigned()) {
      bad(path, where + " has data_offsets that are not two non-negative integers (" + offsets.dump() + ")");
    }
    const auto begin = offsets[0].get<unsigned long long>(), end = offsets[1].get<unsigned long long>();
    if (end < begin || end - begin != bytes) bad(path, where + " has data offsets that do not match its shape");
    if (end > data_size) {
      bad(path, where + " ends at byte " + std::to_string(end) + " of a data section of " + std::to_string(data_size) +
                    " bytes (truncated?)");
    }
    extents.emplace_back(begin, end);
    by_begin[begin] = name;
    const std::size_t count = bytes / size;
    const char* p = data.data() + begin;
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
  }
  // The format's rule: the tensors tile the data section, with no overlap and no hole.
  std::sort(extents.begin(), extents.end());
  std::size_t at = 0;
  for (const auto& [begin, end] : extents) {
    if (begin < at) bad(path, "tensor '" + by_begin[begin] + "' overlaps the tensor before it");
    if (begin > at) bad(path, "bytes " + std::to_string(at) + " to " + std::to_string(begin) + " of the data section belong to no tensor");
    at = end;
  }
  if (at != data_size) {
    bad(path, "the data section has " + std::to_string(data_size - at) + " bytes after its last tensor");
  }
  return file;
}

}  // namespace gesturecl::io
