#include "data/motion_export.hpp"
#include "io/text.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "io/atomic_file.hpp"
#include "data/audio.hpp"  // DataError
#include "data/bvh.hpp"
#include "data/rotation_bvh.hpp"

#include <nlohmann/json.hpp>

namespace gesturecl::data {

namespace {

std::string lines(MotionFormat format, const std::vector<std::string>& joints, const std::vector<float>& p, int frames,
                  double fps, const MotionMeta& meta) {
  std::ostringstream o;
  MotionLineWriter w(o, format, joints, fps, meta);
  w.rows(p.data(), frames);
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

// The NPY preamble (magic, version, header length) and the header padded to 64 bytes: version
// 1.0, or 2.0 when the header needs more than 65535 bytes.
std::string npy_head(std::string header) {
  const bool v2 = header.size() + 12 > 65535;
  const size_t prefix = v2 ? 12 : 10;
  header.append((64 - (prefix + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY";
  out += char(v2 ? 2 : 1);
  out += char(0);
  const size_t n = header.size();
  for (size_t i = 0; i < (v2 ? 4u : 2u); ++i) out += char((n >> (8 * i)) & 0xff);
  return out + header;
}

// A plain (frames, 3 J) float32 array.
std::string genea_npy(const std::vector<std::string>& joints, const std::vector<float>& p, int frames) {
  std::string out = npy_head("{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(frames) + ", " +
                             std::to_string(3 * joints.size()) + "), }");
  out.append(reinterpret_cast<const char*>(p.data()), p.size() * sizeof(float));
  return out;
}

// NPY version 1.0 (version 2.0 when the header needs more than 65535 bytes).
std::string npy(const std::vector<std::string>& joints, const std::vector<float>& p, int frames, double fps) {
  std::string header = "{'descr': [('time', '<f4')";
  for (const std::string& j : joints) header += ", ('" + j + "', '<f4', (3,))";
  header += "], 'fortran_order': False, 'shape': (" + std::to_string(frames) + ",), }";
  std::string out = npy_head(header);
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
  if (n == "points-bvh") return MotionFormat::PointsBvh;
  if (n == "csv") return MotionFormat::Csv;
  if (n == "json") return MotionFormat::Json;
  if (n == "jsonl") return MotionFormat::JsonLines;
  if (n == "npy") return MotionFormat::Npy;
  if (n == "genea-npy") return MotionFormat::GeneaNpy;
  throw DataError(path + ": unknown motion format '" + n + "' (bvh, points-bvh, csv, json, jsonl, npy, genea-npy; --format or the extension)");
}

const char* motion_format_name(MotionFormat f) {
  switch (f) {
    case MotionFormat::Bvh: return "bvh";
    case MotionFormat::PointsBvh: return "points-bvh";
    case MotionFormat::Csv: return "csv";
    case MotionFormat::Json: return "json";
    case MotionFormat::JsonLines: return "jsonl";
    case MotionFormat::Npy: return "npy";
    case MotionFormat::GeneaNpy: return "genea-npy";
  }
  return "?";
}

MotionLineWriter::MotionLineWriter(std::ostream& out, MotionFormat format, const std::vector<std::string>& joints,
                                   double fps, const MotionMeta& meta)
    : out_(out), format_(format), values_(3 * joints.size()), fps_(fps) {
  if (format != MotionFormat::Csv && format != MotionFormat::JsonLines) {
    throw DataError(std::string("a motion stream is csv or jsonl, not ") + motion_format_name(format));
  }
  std::ostream& o = out_;
  if (format == MotionFormat::Csv) {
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
    o << "\n";
  } else {
    o << std::setprecision(9) << "{\"fps\": " << fps << ", \"unit\": \"" << meta.unit << "\", \"up_axis\": \""
      << meta.up_axis << "\", \"joints\": [";
    for (size_t j = 0; j < joints.size(); ++j) o << (j ? ", " : "") << "\"" << joints[j] << "\"";
    o << "]";
    if (!meta.parents.empty()) {
      o << ", \"parents\": [";
      for (size_t j = 0; j < joints.size(); ++j) o << (j ? ", " : "") << meta.parents[j];
      o << "]";
    }
    o << "}\n";
  }
  o << std::setprecision(9);
}

void MotionLineWriter::rows(const float* positions, int frames) {
  std::ostream& o = out_;
  for (int i = 0; i < frames; ++i, ++frame_) {
    const float* p = positions + size_t(i) * values_;
    if (format_ == MotionFormat::Csv) {
      o << frame_ << "," << frame_ / fps_;
      for (size_t k = 0; k < values_; ++k) o << "," << p[k];
    } else {
      o << "{\"frame\": " << frame_ << ", \"time\": " << frame_ / fps_ << ", \"positions\": [";
      for (size_t k = 0; k < values_; ++k) o << (k ? ", " : "") << p[k];
      o << "]}";
    }
    o << "\n";
  }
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
    case MotionFormat::Bvh:
      if (meta.parents.empty()) throw DataError(path + ": a rotation BVH needs each joint's parent");
      write_bvh(path, positions_as_rotation_bvh(joints, meta.parents, positions, frames, fps, meta.bone_lengths));
      return;
    case MotionFormat::PointsBvh: write_bvh(path, positions_as_bvh(joints, positions, frames, fps)); return;
    case MotionFormat::Csv:
    case MotionFormat::JsonLines: io::write_file_atomic(path, lines(format, joints, positions, frames, fps, meta)); return;
    case MotionFormat::Json: io::write_file_atomic(path, json(joints, positions, frames, fps, meta)); return;
    case MotionFormat::Npy: io::write_file_atomic(path, npy(joints, positions, frames, fps)); return;
    case MotionFormat::GeneaNpy: io::write_file_atomic(path, genea_npy(joints, positions, frames)); return;
  }
}

namespace {

[[noreturn]] void bad(const std::string& path, const std::string& where, const std::string& problem) {
  throw DataError(path + (where.empty() ? "" : ":" + where) + ": " + problem);
}

// The rate from a time column: the frames over the time they span; the times must advance.
double rate_from_times(const std::string& path, const std::vector<double>& t, const char* column) {
  if (t.size() < 2) bad(path, "", "fewer than 2 frames: no frame rate in its " + std::string(column));
  for (size_t f = 1; f < t.size(); ++f)
    if (!(t[f] > t[f - 1])) bad(path, "", std::string(column) + " of frame " + std::to_string(f) + " does not advance");
  const double fps = double(t.size() - 1) / (t.back() - t.front());
  if (!(fps >= 1.0 && fps <= 10000.0)) bad(path, "", "a frame rate of " + io::number(fps) + " fps (1 to 10000 allowed)");
  return fps;
}

// "<joint>_x,<joint>_y,<joint>_z" triplets after "frame,time".
std::vector<std::string> csv_joints(const std::string& path, int line, const std::vector<std::string>& header) {
  if (header.size() < 5 || header[0] != "frame" || header[1] != "time" || (header.size() - 2) % 3 != 0)
    bad(path, std::to_string(line), "the header is not frame,time,<joint>_x,<joint>_y,<joint>_z,...");
  std::vector<std::string> joints;
  for (size_t c = 2; c < header.size(); c += 3) {
    const std::string& x = header[c];
    if (x.size() < 3 || x.compare(x.size() - 2, 2, "_x") != 0) bad(path, std::to_string(line), "column '" + x + "' is not <joint>_x");
    const std::string name = x.substr(0, x.size() - 2);
    if (header[c + 1] != name + "_y" || header[c + 2] != name + "_z")
      bad(path, std::to_string(line), "columns of '" + name + "' are not " + name + "_x, _y, _z");
    joints.push_back(name);
  }
  return joints;
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  for (size_t i = 0; i <= line.size(); ++i)
    if (i == line.size() || line[i] == ',') {
      out.push_back(line.substr(start, i - start));
      start = i + 1;
    }
  return out;
}

double number(const std::string& path, const std::string& where, const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size()) bad(path, where, "'" + text + "' is not a number");
  if (!std::isfinite(v)) bad(path, where, "'" + text + "' is not finite");
  return v;
}

MotionFile read_csv(const std::string& path) {
  std::istringstream in(io::read_small_file(path, "a motion CSV", std::uintmax_t(1) << 31));
  MotionFile m;
  std::vector<double> times;
  int line_no = 0;
  bool header = false;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> cells = split_commas(line);
    if (!header) {
      m.joints = csv_joints(path, line_no, cells);
      header = true;
      continue;
    }
    const size_t want = 2 + 3 * m.joints.size();
    if (cells.size() != want)
      bad(path, std::to_string(line_no), std::to_string(cells.size()) + " values, the header has " + std::to_string(want));
    times.push_back(number(path, std::to_string(line_no) + ": time", cells[1]));
    for (size_t c = 2; c < cells.size(); ++c)
      m.positions.push_back(float(number(path, std::to_string(line_no) + ": column " + std::to_string(c + 1), cells[c])));
  }
  if (!header) bad(path, "", "no header line (frame,time,<joint>_x,...)");
  m.frames = int(times.size());
  m.fps = rate_from_times(path, times, "time");
  return m;
}

MotionFile read_json(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(io::read_small_file(path, "a motion JSON", std::uintmax_t(1) << 31));
  } catch (const nlohmann::json::parse_error& e) {
    bad(path, "", std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) bad(path, "", "not a JSON object");
  MotionFile m;
  const auto field = [&](const char* key) -> const nlohmann::json& {
    if (!j.contains(key)) bad(path, "", std::string("no '") + key + "'");
    return j[key];
  };
  const nlohmann::json& fps = field("fps");
  if (!fps.is_number() || !(fps.get<double>() >= 1.0 && fps.get<double>() <= 10000.0))
    bad(path, "", "'fps' must be a number from 1 to 10000");
  m.fps = fps.get<double>();
  const nlohmann::json& joints = field("joints");
  if (!joints.is_array() || joints.empty()) bad(path, "", "'joints' must be a list of names");
  for (size_t k = 0; k < joints.size(); ++k) {
    if (!joints[k].is_string()) bad(path, "", "joints[" + std::to_string(k) + "] is not a name");
    m.joints.push_back(joints[k].get<std::string>());
  }
  const nlohmann::json& frames = field("positions");
  if (!frames.is_array()) bad(path, "", "'positions' must be a list of frames");
  const size_t want = 3 * m.joints.size();
  for (size_t f = 0; f < frames.size(); ++f) {
    const nlohmann::json& row = frames[f];
    if (!row.is_array() || row.size() != want)
      bad(path, "", "positions[" + std::to_string(f) + "] is not a list of " + std::to_string(want) + " numbers");
    for (size_t k = 0; k < want; ++k) {
      if (!row[k].is_number()) bad(path, "", "positions[" + std::to_string(f) + "][" + std::to_string(k) + "] is not a number");
      m.positions.push_back(row[k].get<float>());
    }
  }
  m.frames = int(frames.size());
  if (m.frames == 0) bad(path, "", "'positions' holds no frame");
  if (j.contains("frames") && (!j["frames"].is_number_integer() || j["frames"].get<long>() != long(m.frames)))
    bad(path, "", "'frames' says " + j["frames"].dump() + ", 'positions' holds " + std::to_string(m.frames));
  return m;
}

// The first line's fps and joints, then a frame a line, numbered 0, 1, ... (a stream cut short
// by an interrupted generate --stream ends at its last whole line).
MotionFile read_jsonl(const std::string& path) {
  std::istringstream in(io::read_small_file(path, "a motion JSON lines file", std::uintmax_t(1) << 31));
  MotionFile m;
  size_t want = 0;
  int line_no = 0;
  bool header = false;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::string where = std::to_string(line_no);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::parse_error& e) {
      bad(path, where, std::string("not JSON: ") + e.what());
    }
    if (!j.is_object()) bad(path, where, "not a JSON object");
    if (!header) {
      if (!j.contains("fps") || !j["fps"].is_number() || !(j["fps"].get<double>() >= 1.0 && j["fps"].get<double>() <= 10000.0))
        bad(path, where, "the first line's 'fps' must be a number from 1 to 10000");
      m.fps = j["fps"].get<double>();
      if (!j.contains("joints") || !j["joints"].is_array() || j["joints"].empty())
        bad(path, where, "the first line's 'joints' must be a list of names");
      for (size_t k = 0; k < j["joints"].size(); ++k) {
        if (!j["joints"][k].is_string()) bad(path, where, "joints[" + std::to_string(k) + "] is not a name");
        m.joints.push_back(j["joints"][k].get<std::string>());
      }
      want = 3 * m.joints.size();
      header = true;
      continue;
    }
    if (!j.contains("frame") || !j["frame"].is_number_integer() || j["frame"].get<long>() != long(m.frames))
      bad(path, where, "'frame' must be " + std::to_string(m.frames) + " (frames in order from 0)");
    if (!j.contains("positions") || !j["positions"].is_array() || j["positions"].size() != want)
      bad(path, where, "'positions' is not a list of " + std::to_string(want) + " numbers");
    for (size_t k = 0; k < want; ++k) {
      const nlohmann::json& v = j["positions"][k];
      if (!v.is_number()) bad(path, where, "positions[" + std::to_string(k) + "] is not a number");
      m.positions.push_back(v.get<float>());
    }
    ++m.frames;
  }
  if (!header) bad(path, "", "no first line with 'fps' and 'joints'");
  if (m.frames == 0) bad(path, "", "holds no frame");
  return m;
}

MotionFile read_npy(const std::string& path) {
  const std::string bytes = io::read_small_file(path, "a motion NPY", std::uintmax_t(1) << 31);
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0) bad(path, "", "not a NumPy file (no \\x93NUMPY magic)");
  const int major = uint8_t(bytes[6]);
  if (major != 1 && major != 2 && major != 3) bad(path, "", "NumPy format version " + std::to_string(major) + " is not 1, 2 or 3");
  const size_t lenbytes = major == 1 ? 2 : 4, prefix = 8 + lenbytes;
  if (bytes.size() < prefix) bad(path, "", "truncated in its header");
  size_t hlen = 0;
  for (size_t i = 0; i < lenbytes; ++i) hlen |= size_t(uint8_t(bytes[8 + i])) << (8 * i);
  if (bytes.size() < prefix + hlen) bad(path, "", "truncated in its header");
  const std::string h = bytes.substr(prefix, hlen);
  if (h.find("'fortran_order': False") == std::string::npos) bad(path, "header", "not C order");
  // 'descr': [('time', '<f4'), ('<joint>', '<f4', (3,)), ...]
  const size_t d = h.find("'descr': [");
  if (d == std::string::npos) bad(path, "header", "no structured 'descr' (a list of fields)");
  MotionFile m;
  size_t at = d + 10;
  bool first = true;
  while (true) {
    const size_t open = h.find("('", at);
    const size_t close_list = h.find(']', at);
    if (open == std::string::npos || (close_list != std::string::npos && close_list < open)) break;
    const size_t name_end = h.find("'", open + 2);
    if (name_end == std::string::npos) bad(path, "header", "a field name is not closed");
    const std::string name = h.substr(open + 2, name_end - open - 2);
    const std::string rest = first ? "', '<f4')" : "', '<f4', (3,))";
    if (h.compare(name_end, rest.size(), rest) != 0)
      bad(path, "header", "field '" + name + "' is not " + (first ? "'<f4'" : "'<f4', (3,)") + " (little-endian float32)");
    if (first) {
      if (name != "time") bad(path, "header", "the first field is '" + name + "', not 'time'");
    } else {
      m.joints.push_back(name);
    }
    first = false;
    at = name_end + rest.size();
  }
  if (m.joints.empty()) bad(path, "header", "no joint fields after 'time'");
  const size_t s = h.find("'shape': (");
  if (s == std::string::npos) bad(path, "header", "no 'shape'");
  char* end = nullptr;
  const long n = std::strtol(h.c_str() + s + 10, &end, 10);
  if (end == h.c_str() + s + 10 || n < 0 || *end != ',') bad(path, "header", "the shape is not (frames,)");
  const size_t record = 4 * (1 + 3 * m.joints.size());
  if (bytes.size() - prefix - hlen != size_t(n) * record)
    bad(path, "", "holds " + std::to_string(bytes.size() - prefix - hlen) + " bytes of records, " + std::to_string(n) +
                      " records of " + std::to_string(record) + " need " + std::to_string(size_t(n) * record));
  std::vector<double> times(static_cast<size_t>(n));
  m.positions.resize(size_t(n) * 3 * m.joints.size());
  const char* data = bytes.data() + prefix + hlen;
  std::vector<float> r(1 + 3 * m.joints.size());  // one record
  for (long f = 0; f < n; ++f) {
    std::memcpy(r.data(), data + size_t(f) * record, record);  // little-endian hosts (x86, ARM) only
    for (size_t k = 0; k < r.size(); ++k)
      if (!std::isfinite(r[k])) bad(path, "record " + std::to_string(f), "value " + std::to_string(k) + " is not finite");
    times[size_t(f)] = r[0];
    std::copy(r.begin() + 1, r.end(), m.positions.begin() + long(size_t(f) * 3 * m.joints.size()));
  }
  m.frames = int(n);
  m.fps = rate_from_times(path, times, "time field");
  return m;
}

}  // namespace

MotionFile read_motion(const std::string& path, MotionFormat format) {
  switch (format) {
    case MotionFormat::Csv: return read_csv(path);
    case MotionFormat::Json: return read_json(path);
    case MotionFormat::JsonLines: return read_jsonl(path);
    case MotionFormat::Npy: return read_npy(path);
    case MotionFormat::Bvh:
    case MotionFormat::PointsBvh:
    case MotionFormat::GeneaNpy: break;
  }
  throw DataError(path + ": read_motion reads CSV, JSON, JSON lines and NPY (with names); BVH goes through import_motion");
}

}  // namespace gesturecl::data
