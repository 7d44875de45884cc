// A BVH writer of our own (assimp reads BVH but does not write it): a hierarchy with offsets
// and channels, then one line of channel values per frame. Rotations are given as local 3x3
// matrices and written as "Zrotation Xrotation Yrotation" Euler angles in degrees (R = Rz Rx Ry,
// the order the CMU files use); joints with position channels add "Xposition Yposition
// Zposition" before them. End sites carry only an offset. The file is written atomically
// (temporary file + rename).
//
// positions_as_bvh() turns joint positions (what the generator produces) into a BVH that any
// viewer plays: a root at the origin and one child per joint with position channels only, so
// every joint sits exactly at its position.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "data/audio.hpp"  // DataError

namespace gesturecl::data {

struct BvhJoint {
  std::string name;
  int parent = -1;                  // -1: the root (exactly one)
  std::array<double, 3> offset{};   // from the parent
  bool position_channels = false;   // the root usually has them
  bool end_site = false;            // no channels; named "End Site" in the file
};

struct BvhMotion {
  std::vector<BvhJoint> joints;
  double fps = 0;
  int frames = 0;
  std::vector<double> translations;  // (frames, joints, 3), read for joints with position channels
  std::vector<double> rotations;     // (frames, joints, 9) row-major local rotations
};

void write_bvh(const std::string& path, const BvhMotion& motion);

// positions (frames, names.size(), 3) -> the point skeleton described above.
BvhMotion positions_as_bvh(const std::vector<std::string>& names, const std::vector<float>& positions,
                           int frames, double fps);

// Z-X-Y Euler angles in degrees of a rotation matrix (R = Rz(z) Rx(x) Ry(y)): {z, x, y}.
std::array<double, 3> euler_zxy_degrees(const double* R);

}  // namespace gesturecl::data
