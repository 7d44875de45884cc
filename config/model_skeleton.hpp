// The model's 21 joints (paper Figure 2) in the order of the generator's 63 outputs (x, y, z per
// joint): five spine, neck and head joints, then per side (left, then right) shoulder, elbow,
// wrist and the five fingertips. A skeleton's joints are mapped onto these by the joint map of
// the data pipeline. The 16 arm and hand joints are the last 16: their per-frame offsets feed
// the phase classifier and the displacement discriminator; the (fingertip, wrist) pairs feed
// the finger penalty (eq. 5).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace gesturecl::config {

constexpr int kModelJoints = 21;
constexpr int kArmJoints = 16;
constexpr int kFirstArmJoint = 5;

inline const std::array<const char*, kModelJoints>& model_joint_names() {
  static const std::array<const char*, kModelJoints> names = {
      "spine", "spine1", "spine2", "neck", "head",
      "left_shoulder", "left_elbow", "left_wrist", "left_thumb_tip", "left_index_tip",
      "left_middle_tip", "left_ring_tip", "left_pinky_tip",
      "right_shoulder", "right_elbow", "right_wrist", "right_thumb_tip", "right_index_tip",
      "right_middle_tip", "right_ring_tip", "right_pinky_tip"};
  return names;
}

// The model joint of a name, or -1.
inline int model_joint(const std::string& name) {
  for (int j = 0; j < kModelJoints; ++j)
    if (name == model_joint_names()[size_t(j)]) return j;
  return -1;
}

// The 16 arm and hand joints: the last 16, in order (the default of the config's [skeleton]).
inline std::vector<int> arm_joints() {
  std::vector<int> joints;
  for (int j = kFirstArmJoint; j < kModelJoints; ++j) joints.push_back(j);
  return joints;
}

// Each model joint's parent (a model joint), -1 for spine, whose parent is the locked root (the
// hips) at the origin: the spine chain to the head, each shoulder on spine2, the arm down to the
// wrist, the five fingertips on their wrist.
inline std::vector<int> model_joint_parents() {
  std::vector<int> p = {-1, 0, 1, 2, 3};
  for (int side = 0; side < 2; ++side) {
    const int shoulder = kFirstArmJoint + 8 * side;
    p.push_back(2);             // shoulder on spine2
    p.push_back(shoulder);      // elbow
    p.push_back(shoulder + 1);  // wrist
    for (int tip = 0; tip < 5; ++tip) p.push_back(shoulder + 2);
  }
  return p;
}

// The x, y, z columns of joints among the 63 values.
inline std::vector<int> joint_columns(const std::vector<int>& joints) {
  std::vector<int> cols;
  for (int j : joints)
    for (int c = 0; c < 3; ++c) cols.push_back(3 * j + c);
  return cols;
}

// The 48 columns of the 16 arm and hand joints.
inline std::vector<int> arm_joint_columns() { return joint_columns(arm_joints()); }

// (fingertip, wrist) joint pairs, flattened: 10 pairs.
inline std::vector<int> finger_wrist_pairs() {
  std::vector<int> pairs;
  for (int side = 0; side < 2; ++side) {
    const int wrist = kFirstArmJoint + 8 * side + 2;
    for (int tip = 1; tip <= 5; ++tip) {
      pairs.push_back(wrist + tip);
      pairs.push_back(wrist);
    }
  }
  return pairs;
}

}  // namespace gesturecl::config
