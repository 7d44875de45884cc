// Motion import: any file assimp reads with a node hierarchy and a skeletal animation (BVH, and
// FBX, which the Trinity corpus uses) to world joint positions per frame. Our own forward
// kinematics over assimp's nodes: a node's local transform at frame f is its animation
// channel's translation, rotation and scaling keys at f (or its rest transform when it has no
// channel), and its world transform the product down from the scene's root. BVH end sites come
// in as nodes named "EndSite_<joint>" (assimp's naming).
//
// lock_root (paper §3.1): the root joint's animated translation and rotation are replaced by
// the identity, so the root stays at the origin with zero rotation and every other joint is
// placed relative to it.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "data/audio.hpp"  // DataError

namespace gesturecl::data {

struct Skeleton {
  std::vector<std::string> names;
  std::vector<int> parents;  // -1 for the top
  int find(const std::string& name) const;  // -1 when absent
};

struct MotionClip {
  Skeleton skeleton;
  double fps = 0;
  int frames = 0;
  std::vector<float> positions;  // (frames, joints, 3) world positions
  int joints() const { return static_cast<int>(skeleton.names.size()); }
  std::array<float, 3> at(int frame, int joint) const {
    const size_t i = (size_t(frame) * joints() + joint) * 3;
    return {positions[i], positions[i + 1], positions[i + 2]};
  }
};

struct ImportOptions {
  bool lock_root = false;
  std::string root;  // the root joint's name; empty: the first node with an animated translation
};

// A BVH file (by extension) is first checked as text by check_bvh(); any file's hierarchy deeper
// than kMaxBvhDepth is refused.
MotionClip import_motion(const std::string& path, const ImportOptions& options = {});

// Deeper than any real skeleton (CMU's is 9 levels, a hand-rigged one about 20).
constexpr int kMaxBvhDepth = 128;

// A BVH file's text against its own declarations, before assimp sees it: braces balance and
// nest at most kMaxBvhDepth deep, OFFSETs are finite, "Frames: N" and a positive "Frame Time",
// then at least N frame lines (further ones are ignored, as assimp does), each of exactly the
// declared number of channels, every value a finite number. Throws DataError naming the file,
// the line and the problem.
void check_bvh(const std::string& path);

// Linear interpolation of the positions to `fps` (frame i at time i / fps, as long as the clip).
MotionClip resample_motion(const MotionClip& clip, double fps);
// Frames [0, n) take the pose of frame n, so a take's leading T-pose frame (CMU's conversions
// start with one) is gone while every frame keeps its time. Throws when the clip has <= n frames.
void hold_leading_frames(MotionClip& clip, int n, const std::string& path);

// The frames offset, offset + step, offset + 2 step, ...: 20 fps from 100 fps with step 5 and
// offsets 0..4 (§3.1).
MotionClip subsample_motion(const MotionClip& clip, int step, int offset);

}  // namespace gesturecl::data
