// Joint positions to files (what `gesturecl generate` writes), every file written atomically:
//   bvh   joint rotations on a skeleton with bone offsets (data/rotation_bvh.hpp; needs the
//         parents): what Blender and the GENEA tools read as a rig
//   points-bvh  a point skeleton (data/bvh.hpp positions_as_bvh): a root "Origin" at 0 and one
//         child per joint with position channels, so any BVH player shows each joint exactly
//         at its position
//   csv   comment lines ("# ...": the unit, the rate, the up axis, each joint's parent), then a
//         header "frame,time,<joint>_x,<joint>_y,<joint>_z,...", one row per frame (numpy's
//         loadtxt and pandas' read_csv(comment="#") skip the comments)
//   json  {"fps", "frames", "unit", "up_axis", "joints": [names], "parents": [index of each
//         joint's parent, -1 for the root's child], "positions": [[x, y, z, ...] per frame]}
//   jsonl JSON lines: a first line {"fps", "unit", "up_axis", "joints", "parents"}, then one
//         line per frame {"frame": f, "time": seconds, "positions": [x, y, z, ...]}; what
//         generate --stream writes as frames are computed (pandas.read_json(lines=True) after
//         the first line)
//   npy   NumPy's format, a structured array of `frames` records: "time" (float32 seconds,
//         which gives the frame rate) and per joint a field of its name holding (x, y, z)
//         as float32 (np.load(path)["left_wrist"] -> (frames, 3))
//   genea-npy  a plain float32 array of shape (frames, 3 x joints), what the GENEA numerical
//         evaluation scripts (genea_numerical_evaluations: compute_jerks(data, dim=3)) load;
//         no names or rate (the rate is generate's --fps)
// Positions are (frames, joints, 3), in `unit` (the model's centimetres).
#pragma once

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

namespace gesturecl::data {

enum class MotionFormat { Bvh, PointsBvh, Csv, Json, JsonLines, Npy, GeneaNpy };

// "bvh", "points-bvh", "csv", "json", "jsonl", "npy", "genea-npy"; empty: from the path's extension
// (.bvh: bvh, .npy: npy).
// Throws naming what it got.
MotionFormat motion_format(const std::string& name, const std::string& path);
const char* motion_format_name(MotionFormat f);

// What a file says about its skeleton beside the names: the unit, the up axis and each joint's
// parent (an index into the joints; -1: the root at the origin). Parents may be empty (unknown).
struct MotionMeta {
  std::string unit = "cm";
  std::string up_axis = "y";
  std::vector<int> parents;
  std::vector<double> bone_lengths;  // the rotation BVH's rest lengths (empty: the motion's own)
};

void write_motion(const std::string& path, MotionFormat format, const std::vector<std::string>& joints,
                  const std::vector<float>& positions, int frames, double fps, const MotionMeta& meta = {});

// The line formats (csv, jsonl) a frame at a time: the header on construction, then rows() as
// frames come (generate --stream writes to standard output this way; write_motion writes a
// file's text the same way, so a stream and a file of the same frames hold the same bytes).
class MotionLineWriter {
 public:
  MotionLineWriter(std::ostream& out, MotionFormat format, const std::vector<std::string>& joints, double fps,
                   const MotionMeta& meta = {});
  // (frames, joints, 3) positions, numbered on from the frames written before.
  void rows(const float* positions, int frames);
  int frames() const { return frame_; }

 private:
  std::ostream& out_;
  MotionFormat format_;
  size_t values_;
  double fps_;
  int frame_ = 0;
};

// Joint positions read back from a CSV, JSON, JSON lines or NPY file in the layout above (what write_motion
// writes; the viewer reads them): the joints' names, (frames, joints, 3) positions and the rate
// (JSON's fps; CSV's and NPY's from the time column). Bad input (a short row, a value that is not
// a finite number, a header that is not this layout, a truncated NPY, times that do not advance)
// throws DataError naming the file and the place.
struct MotionFile {
  std::vector<std::string> joints;
  std::vector<float> positions;
  int frames = 0;
  double fps = 0;
};
MotionFile read_motion(const std::string& path, MotionFormat format);

}  // namespace gesturecl::data
