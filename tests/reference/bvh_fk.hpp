// An independent forward kinematics of a BVH file, written from the BVH definition (Biovision;
// as read by Blender, MotionBuilder, CMU's tools) and nothing else: its own parser, double
// precision. A joint's local transform is T(OFFSET) T(position channels) R(rotation channels),
// the rotations applied in the order the CHANNELS line lists them (R = R_1 R_2 R_3, angles in
// degrees); its world transform is the product down from the ROOT. End sites are named
// "EndSite_<joint>", as assimp names them, so the two can be compared joint by joint.
#pragma once

#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace gesturecl::reference {

struct BvhFk {
  std::vector<std::string> names;
  std::vector<int> parents;
  int frames = 0;
  double frame_time = 0;
  std::vector<double> positions;  // (frames, joints, 3) world positions
  // What a writer needs to reproduce the file: per joint its OFFSET, whether it has position
  // channels, whether it is an end site; per frame and joint the local translation (OFFSET +
  // position channels) and the local rotation (row-major 3x3).
  std::vector<std::array<double, 3>> offsets;
  std::vector<bool> has_position, end_site;
  std::vector<double> translations;  // (frames, joints, 3)
  std::vector<double> rotations;     // (frames, joints, 9)
};

namespace bvh_detail {
using Mat = std::array<double, 16>;  // row-major 4x4
inline Mat identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }
inline Mat mul(const Mat& a, const Mat& b) {
  Mat c{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) c[i * 4 + j] += a[i * 4 + k] * b[k * 4 + j];
  return c;
}
inline Mat translation(double x, double y, double z) {
  Mat m = identity();
  m[3] = x; m[7] = y; m[11] = z;
  return m;
}
inline Mat rotation(char axis, double degrees) {
  const double r = degrees * 3.14159265358979323846 / 180.0, c = std::cos(r), s = std::sin(r);
  Mat m = identity();
  if (axis == 'X') { m[5] = c; m[6] = -s; m[9] = s; m[10] = c; }
  if (axis == 'Y') { m[0] = c; m[2] = s; m[8] = -s; m[10] = c; }
  if (axis == 'Z') { m[0] = c; m[1] = -s; m[4] = s; m[5] = c; }
  return m;
}
struct Joint {
  std::array<double, 3> offset{};
  std::vector<std::string> channels;
  int first_channel = 0;
};
}  // namespace bvh_detail

inline BvhFk bvh_forward_kinematics(const std::string& path) {
  using namespace bvh_detail;
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string tok;
  BvhFk out;
  std::vector<Joint> joints;
  std::vector<int> stack;
  int channels = 0;
  auto expect = [&](const std::string& want) {
    in >> tok;
    if (tok != want) throw std::runtime_error(path + ": expected '" + want + "', read '" + tok + "'");
  };
  expect("HIERARCHY");
  while (in >> tok && tok != "MOTION") {
    if (tok == "ROOT" || tok == "JOINT" || tok == "End") {
      std::string name;
      in >> name;  // "Site" for an end site
      if (tok == "End") name = "EndSite_" + out.names[size_t(stack.back())];
      out.end_site.push_back(tok == "End");
      out.names.push_back(name);
      out.parents.push_back(stack.empty() ? -1 : stack.back());
      joints.emplace_back();
      stack.push_back(static_cast<int>(joints.size()) - 1);
      expect("{");
    } else if (tok == "OFFSET") {
      auto& o = joints[size_t(stack.back())].offset;
      in >> o[0] >> o[1] >> o[2];
    } else if (tok == "CHANNELS") {
      int n = 0;
      in >> n;
      Joint& j = joints[size_t(stack.back())];
      j.first_channel = channels;
      j.channels.resize(size_t(n));
      for (auto& c : j.channels) in >> c;
      channels += n;
    } else if (tok == "}") {
      stack.pop_back();
    } else {
      throw std::runtime_error(path + ": unexpected '" + tok + "' in the hierarchy");
    }
  }
  expect("Frames:");
  in >> out.frames;
  expect("Frame");
  expect("Time:");
  in >> out.frame_time;
  const size_t J = joints.size();
  out.positions.resize(size_t(out.frames) * J * 3);
  out.translations.resize(size_t(out.frames) * J * 3);
  out.rotations.resize(size_t(out.frames) * J * 9);
  for (const Joint& j : joints) {
    out.offsets.push_back(j.offset);
    bool pos = false;
    for (const auto& c : j.channels) pos = pos || c.substr(1) == "position";
    out.has_position.push_back(pos);
  }
  std::vector<double> values(static_cast<size_t>(channels));
  std::vector<Mat> world(J);
  for (int f = 0; f < out.frames; ++f) {
    for (double& v : values)
      if (!(in >> v)) throw std::runtime_error(path + ": motion data ends early at frame " + std::to_string(f));
    for (size_t j = 0; j < J; ++j) {
      const Joint& jt = joints[j];
      Mat local = translation(jt.offset[0], jt.offset[1], jt.offset[2]);
      Mat rot = identity();
      std::array<double, 3> pos{};
      for (size_t c = 0; c < jt.channels.size(); ++c) {
        const std::string& name = jt.channels[c];
        const double v = values[size_t(jt.first_channel) + c];
        if (name.size() == 9 && name.substr(1) == "position") pos[size_t(name[0] - 'X')] = v;
        else if (name.size() == 9 && name.substr(1) == "rotation") rot = mul(rot, rotation(name[0], v));
        else throw std::runtime_error(path + ": unknown channel " + name);
      }
      local = mul(mul(local, translation(pos[0], pos[1], pos[2])), rot);
      for (int k = 0; k < 3; ++k) out.translations[(size_t(f) * J + j) * 3 + size_t(k)] = local[size_t(k) * 4 + 3];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) out.rotations[(size_t(f) * J + j) * 9 + size_t(r * 3 + c)] = rot[size_t(r * 4 + c)];
      world[j] = out.parents[j] < 0 ? local : mul(world[size_t(out.parents[j])], local);
      for (int k = 0; k < 3; ++k) out.positions[(size_t(f) * J + j) * 3 + size_t(k)] = world[j][size_t(k) * 4 + 3];
    }
  }
  return out;
}

}  // namespace gesturecl::reference
