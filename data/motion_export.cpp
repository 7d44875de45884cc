#include "data/motion_export.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "data/atomic_file.hpp"
#include "data/audio.hpp"  // DataError
#include "data/bvh.hpp"

namespace gesturecl::data {

namespace {

std::string csv(const std::vector<std::string>& joints, const std::vector<float>& p, int frames, double fps,
                const MotionMeta& meta) {
  std::ostringstream o;
  o << "# gesturecl motion: " << joints.size() << " joints, x y z positions in " << meta.unit << ", " << fps
    << " fps, " << meta.up_axis << " up, the root (hips) locked at the origin\n";
  if (!meta.parents.empty()) {
    o << "# parents (-1: the root):";
    for (size_t j = 0; j < joints.size(); ++j)
      o << " " << joints[j] << "=" << (meta.parents[j] < 0 ? std::string("-1") : joints[size_t(meta.parents[j])]);
    o << "\n";
  }
  o << "frame,time";
  for (const std::string& j : joints) o << "," << j << "_x," << j << "_y," << j << "_z";
  o << "\n" << std::setprecision(9);
  const size_t J = joints.size();
  for (int f = 0; f < frames; ++f) {
    o << f << "," << f / fps;
    for (size_t k = 0; k < J * 3; ++k) o << "," << p[size_t(f) * J * 3 + k];
    o << "\n";
  }
  return o.str();
}

std::string json(const std::vector<std::string>& joints, const std::vector<float>& p, int frames, double fps,
                 const MotionMeta& meta) {
  std::ostringstream o;
  o << std::setprecision(9) << "{\"fps\": " << fps << ", \"frames\": " << frames << ", \"unit\": \"" << meta.unit
    << "\", \"up_axis\": \"" << meta.up_axis << "\",\n \"joints\": [";
  for (size_t j = 0; j < joints.size(); ++j) o << (j ? ", " : "") << "\"" << joints[j] << "\"";
  if (!meta.parents.empty()) {
    o << "],\n \"parents\": [";
    for (size_t j = 0; j < joints.size(); ++j) o << (j ? ", " : "") << meta.parents[j];
  }
  o << "],\n \"positions\": [";
  const size_t J = joints.size();
  for (int f = 0; f < frames; ++f) {
    o << (f ? ",\n  [" : "\n  [");
    for (size_t k = 0; k < J * 3; ++k) o << (k ? ", " : "") << p[size_t(f) * J * 3 + k];
    o << "]";
  }
  o << "]}\n";
  return o.str();
}

// NPY version 1.0 (version 2.0 when the header needs more than 65535 bytes).
std::string npy(const std::vector<std::string>& joints, const std::vector<float>& p, int frames, double fps) {
  std::string header = "{'descr': [('time', '<f4')";
  for (const std::string& j : joints) header += ", ('" + j + "', '<f4', (3,))";
  header += "], 'fortran_order': False, 'shape': (" + std::to_string(frames) + ",), }";
  const bool v2 = header.size() + 12 > 65535;
  const size_t prefix = v2 ? 12 : 10;
  header.append((64 - (prefix + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY";
  out += char(v2 ? 2 : 1);
  out += char(0);
  const size_t n = header.size();
  for (size_t i = 0; i < (v2 ? 4u : 2u); ++i) out += char((n >> (8 * i)) & 0xff);
  out += header;
  const size_t J = joints.size();
  std::vector<float> record(1 + 3 * J);
  for (int f = 0; f < frames; ++f) {
    record[0] = static_cast<float>(f / fps);
    for (size_t k = 0; k < 3 * J; ++k) record[1 + k] = p[size_t(f) * J * 3 + k];
    out.append(reinterpret_cast<const char*>(record.data()), record.size() * sizeof(float));
  }
  return out;
}

}  // namespace

MotionFormat motion_format(const std::string& name, const std::string& path) {
  std::string n = name;
  if (n.empty()) {
    n = std::filesystem::path(path).extension().string();
    if (!n.empty()) n = n.substr(1);
  }
  if (n == "bvh") return MotionFormat::Bvh;
  if (n == "csv") return MotionFormat::Csv;
  if (n == "json") return MotionFormat::Json;
  if (n == "npy") return MotionFormat::Npy;
  throw DataError(path + ": unknown motion format '" + n + "' (bvh, csv, json, npy; --format or the extension)");
}

const char* motion_format_name(MotionFormat f) {
  switch (f) {
    case MotionFormat::Bvh: return "bvh";
    case MotionFormat::Csv: return "csv";
    case MotionFormat::Json: return "json";
    case MotionFormat::Npy: return "npy";
  }
  return "?";
}

void write_motion(const std::string& path, MotionFormat format, const std::vector<std::string>& joints,
                  const std::vector<float>& positions, int frames, double fps, const MotionMeta& meta) {
  if (positions.size() != size_t(frames) * joints.size() * 3)
    throw DataError(path + ": positions do not match " + std::to_string(frames) + " frames of " +
                    std::to_string(joints.size()) + " joints");
  if (!meta.parents.empty()) {
    if (meta.parents.size() != joints.size()) throw DataError(path + ": a parent per joint is needed");
    for (int p : meta.parents)
      if (p < -1 || p >= int(joints.size())) throw DataError(path + ": parent index " + std::to_string(p) + " is no joint");
  }
  switch (format) {
    case MotionFormat::Bvh: write_bvh(path, positions_as_bvh(joints, positions, frames, fps)); return;
    case MotionFormat::Csv: write_file_atomic(path, csv(joints, positions, frames, fps, meta)); return;
    case MotionFormat::Json: write_file_atomic(path, json(joints, positions, frames, fps, meta)); return;
    case MotionFormat::Npy: write_file_atomic(path, npy(joints, positions, frames, fps)); return;
  }
}

}  // namespace gesturecl::data
