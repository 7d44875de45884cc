// The safetensors file format (https://github.com/huggingface/safetensors): an 8-byte
// little-endian header length, a JSON header {name: {dtype, shape, data_offsets}, "__metadata__":
// {string: string}}, then the raw little-endian tensor bytes. Used for checkpoints and for
// exchanging tensors with PyTorch in the conformance tests. The header is parsed with
// nlohmann-json. F32 and F64 tensors are supported.
//
// Writes are atomic: the file is written to "<path>.tmp" and renamed over <path>, so a crash
// never leaves a half-written file under the real name. Reads check the header against the file
// size and refuse anything inconsistent with an error naming the file and the problem.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace gesturecl::io {

struct Tensor {
  std::vector<long> shape;
  std::vector<double> values;  // held in double; written as dtype
  std::string dtype = "F32";   // "F32" or "F64"
};

struct TensorFile {
  std::map<std::string, Tensor> tensors;
  std::map<std::string, std::string> metadata;
};

void write_safetensors(const std::string& path, const TensorFile& file);
TensorFile read_safetensors(const std::string& path);

}  // namespace gesturecl::io
