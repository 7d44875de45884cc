// Joint positions (what the generator produces) as a BVH of joint rotations on a skeleton with
// bone offsets, which Blender, MotionBuilder and the GENEA tools read as a rig (the point
// skeleton of positions_as_bvh is kept as `--format points-bvh`).
//
// The skeleton: a ROOT "Hips" at the origin (its translation fixed at 0, as the model's root is
// locked), then the given joints under their parents. Each bone (parent -> child) has a rest
// offset: the mean direction of the bone over the motion, at the given rest length (`generate`
// gives the training skeleton's, which the model records) or else the median over the frames.
// A joint with one child aims that bone: its world rotation is the smallest rotation taking the
// rest direction to the bone's direction in that frame (so the twist about the bone is the
// rest pose's, continuous over time). A joint with several children (spine2: neck and both
// shoulders; a wrist: its five fingertips) keeps its parent's rotation and reaches each child
// through a connector joint "<joint>_to_<child>" at its own position that aims that bone. A
// leaf (head, fingertip) keeps its parent's rotation and ends in a 2 cm end site along its bone.
// Written with write_bvh (ZXY Euler angles, centimetres).
//
// What it keeps: every bone's direction in every frame, exactly; every bone's length constant
// (the rest length). So joint positions are reproduced exactly where the motion's bone lengths
// are constant (a rigid skeleton's), and otherwise each within the sum of its chain's length
// deviations.
#pragma once

#include <string>
#include <vector>

#include "data/bvh.hpp"

namespace gesturecl::data {

// positions (frames, names.size(), 3); parents[j] the index of joint j's parent, -1 for the root;
// lengths[j] the rest length of the bone parent -> j (cm; empty: the motion's own medians).
BvhMotion positions_as_rotation_bvh(const std::vector<std::string>& names, const std::vector<int>& parents,
                                    const std::vector<float>& positions, int frames, double fps,
                                    const std::vector<double>& lengths = {});

}  // namespace gesturecl::data
