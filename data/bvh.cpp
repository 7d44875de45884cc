#include "data/bvh.hpp"

#include "io/atomic_file.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>

namespace gesturecl::data {

namespace {
constexpr double kDegrees = 180.0 / 3.14159265358979323846;
}

std::array<double, 3> euler_zxy_degrees(const double* R) {
  // Rz(a) Rx(b) Ry(c): R21 = sin b, R20 = -cos b sin c, R22 = cos b cos c,
  // R01 = -sin a cos b, R11 = cos a cos b.
  const double sb = std::max(-1.0, std::min(1.0, R[7]));
  const double b = std::asin(sb);
  double a, c;
  if (std::abs(sb) < 1.0 - 1e-9) {
    a = std::atan2(-R[1], R[4]);
    c = std::atan2(-R[6], R[8]);
  } else {  // gimbal lock: only a + c (or a - c) is defined; put it all in a
    c = 0.0;
    a = std::atan2(R[3], R[0]);
  }
  return {a * kDegrees, b * kDegrees, c * kDegrees};
}

void write_bvh(const std::string& path, const BvhMotion& m) {
  const size_t J = m.joints.size();
  if (J == 0 || m.frames < 0 || m.fps <= 0) throw DataError(path + ": nothing to write (no joints or fps)");
  if (m.rotations.size() != size_t(m.frames) * J * 9 || m.translations.size() != size_t(m.frames) * J * 3) {
    throw DataError(path + ": rotations or translations do not match frames x joints");
  }
  std::vector<std::vector<int>> children(J);
  int root = -1;
  for (size_t j = 0; j < J; ++j) {
    if (m.joints[j].parent < 0) {
      if (root >= 0) throw DataError(path + ": more than one root joint");
      root = static_cast<int>(j);
    } else {
      children[size_t(m.joints[j].parent)].push_back(static_cast<int>(j));
    }
  }
  if (root < 0) throw DataError(path + ": no root joint");

  std::ostringstream out;
  out << std::setprecision(9);
  std::vector<int> order;  // joints with channels, in the order of their CHANNELS lines
  std::function<void(int, int)> write_joint = [&](int j, int depth) {
    const BvhJoint& jt = m.joints[size_t(j)];
    const std::string pad(size_t(depth) * 2, ' ');
    if (jt.end_site) {
      out << pad << "End Site\n" << pad << "{\n";
    } else {
      out << pad << (depth == 0 ? "ROOT " : "JOINT ") << jt.name << "\n" << pad << "{\n";
    }
    out << pad << "  OFFSET " << jt.offset[0] << " " << jt.offset[1] << " " << jt.offset[2] << "\n";
    if (!jt.end_site) {
      order.push_back(j);
      out << pad << "  CHANNELS " << (jt.position_channels ? 6 : 3)
          << (jt.position_channels ? " Xposition Yposition Zposition" : "")
          << " Zrotation Xrotation Yrotation\n";
      for (int c : children[size_t(j)]) write_joint(c, depth + 1);
    }
    out << pad << "}\n";
  };
  out << "HIERARCHY\n";
  write_joint(root, 0);
  out << "MOTION\nFrames: " << m.frames << "\nFrame Time: " << 1.0 / m.fps << "\n";
  for (int f = 0; f < m.frames; ++f) {
    for (size_t i = 0; i < order.size(); ++i) {
      const size_t j = size_t(order[i]);
      if (m.joints[j].position_channels) {
        const double* t = &m.translations[(size_t(f) * J + j) * 3];
        out << t[0] << " " << t[1] << " " << t[2] << " ";
      }
      const auto e = euler_zxy_degrees(&m.rotations[(size_t(f) * J + j) * 9]);
      out << e[0] << " " << e[1] << " " << e[2] << (i + 1 < order.size() ? " " : "");
    }
    out << "\n";
  }
  io::write_file_atomic(path, out.str());
}

BvhMotion positions_as_bvh(const std::vector<std::string>& names, const std::vector<float>& positions,
                           int frames, double fps) {
  const size_t P = names.size();
  if (positions.size() != size_t(frames) * P * 3) throw DataError("positions_as_bvh: positions do not match frames x joints");
  BvhMotion m;
  m.fps = fps;
  m.frames = frames;
  m.joints.push_back({"Origin", -1, {0, 0, 0}, true, false});
  for (const std::string& n : names) m.joints.push_back({n, 0, {0, 0, 0}, true, false});
  const size_t J = m.joints.size();
  m.translations.assign(size_t(frames) * J * 3, 0.0);
  m.rotations.assign(size_t(frames) * J * 9, 0.0);
  for (int f = 0; f < frames; ++f) {
    for (size_t j = 0; j < J; ++j) {
      double* r = &m.rotations[(size_t(f) * J + j) * 9];
      r[0] = r[4] = r[8] = 1.0;
      if (j == 0) continue;
      for (int k = 0; k < 3; ++k) {
        m.translations[(size_t(f) * J + j) * 3 + size_t(k)] = positions[(size_t(f) * P + j - 1) * 3 + size_t(k)];
      }
    }
  }
  return m;
}

}  // namespace gesturecl::data
