// Joint maps (configs/joint_maps/*.toml, data/joint_map.hpp): every shipped map loads and names
// all 21 model joints; the CMU map on real motion capture (assimp-testmodels 01_01.bvh) gives
// the model's 63 values per frame with the fingertip handling its file states; a skeleton that
// lacks a mapped joint and bad map files are refused with the file, the map and the joint; the
// GENEA 2020 map on a BVH this test writes in the Trinity skeleton's hierarchy (joint names,
// ZXY channel order, centimetres, 60 fps) against the independent forward kinematics.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "data/joint_map.hpp"
#include "config/model_skeleton.hpp"
#include "data/motion.hpp"
#include "config/config.hpp"
#include "tests/reference/bvh_fk.hpp"
#include "tests/test_files.hpp"


namespace gesturecl {
namespace {

namespace fs = std::filesystem;
const std::string kMaps = GESTURECL_SOURCE_DIR "/configs/joint_maps/";
const std::string kCmu = "/usr/share/assimp/models/BVH/01_01.bvh";

TEST(JointMap, ShippedMapsLoad) {
  for (const char* name : {"cmu", "genea2020", "synthetic"}) {
    const config::JointMap m = config::load_joint_map(kMaps + name + ".toml");
    EXPECT_EQ(m.name, name);
    EXPECT_EQ(m.root, "Hips");
    for (const auto& candidates : m.joints) EXPECT_FALSE(candidates.empty());
  }
  const config::JointMap g = config::load_joint_map(kMaps + "genea2020.toml");
  EXPECT_EQ(g.joints[8], (std::vector<std::string>{"LeftHandThumb4", "EndSite_LeftHandThumb3", "LeftHandThumb3"}));
}

// A BVH in the hierarchy of the Trinity Speech-Gesture / GENEA 2020 recordings: Hips with six
// channels, the spine Spine..Spine3, Neck, Neck1, Head, per side Shoulder, Arm, ForeArm, Hand and
// five fingers of three joints ending in an end site, and the legs; every other joint three
// rotation channels in the order Z X Y, offsets in centimetres. The root's channels are zero
// when `still_root` (what lock_root makes of it), else it walks and turns. Every joint rotates
// by its own sines, so no two frames and no two joints share a pose.
std::string trinity_bvh(int frames, double fps, bool still_root) {
  struct J {
    std::string name;
    int depth;
    double x, y, z;
    bool end;  // an End Site after it
  };
  std::vector<J> joints = {{"Hips", 0, 0, 0, 0, false},   {"Spine", 1, 0, 8, 0, false},   {"Spine1", 2, 0, 10, 0, false},
                           {"Spine2", 3, 0, 10, 0, false}, {"Spine3", 4, 0, 10, 0, false}, {"Neck", 5, 0, 12, 0, false},
                           {"Neck1", 6, 0, 5, 0, false},   {"Head", 7, 0, 6, 0, true}};
  for (const double side : {-1.0, 1.0}) {
    const std::string s = side < 0 ? "Right" : "Left";
    joints.push_back({s + "Shoulder", 5, 3 * side, 8, 0, false});
    joints.push_back({s + "Arm", 6, 15 * side, 0, 0, false});
    joints.push_back({s + "ForeArm", 7, 28 * side, 0, 0, false});
    joints.push_back({s + "Hand", 8, 25 * side, 0, 0, false});
    const char* fingers[] = {"Thumb", "Index", "Middle", "Ring", "Pinky"};
    for (int f = 0; f < 5; ++f) {
      const double z = f == 0 ? 3.0 : 2.0 - 1.1 * f;
      joints.push_back({s + "Hand" + fingers[f] + "1", 9, (f == 0 ? 3.0 : 9.0 - 0.3 * f) * side, f == 0 ? -1.0 : 0.0, z, false});
      joints.push_back({s + "Hand" + fingers[f] + "2", 10, (f == 0 ? 3.0 : 4.0) * side, 0, f == 0 ? 1.0 : 0.0, false});
      joints.push_back({s + "Hand" + fingers[f] + "3", 11, 2.5 * side, 0, 0, true});
    }
  }
  for (const double side : {-1.0, 1.0}) {
    const std::string s = side < 0 ? "Right" : "Left";
    joints.push_back({s + "UpLeg", 1, 9 * side, -5, 0, false});
    joints.push_back({s + "Leg", 2, 0, -42, 0, false});
    joints.push_back({s + "Foot", 3, 0, -40, 0, false});
    joints.push_back({s + "ForeFoot", 4, 0, -6, 12, false});
    joints.push_back({s + "ToeBase", 5, 0, 0, 5, true});
  }
  std::ostringstream o;
  o << "HIERARCHY\n";
  const auto pad = [](int d) { return std::string(size_t(d) * 2, ' '); };
  for (size_t i = 0; i < joints.size(); ++i) {
    const J& j = joints[i];
    o << pad(j.depth) << (i == 0 ? "ROOT " : "JOINT ") << j.name << "\n" << pad(j.depth) << "{\n"
      << pad(j.depth + 1) << "OFFSET " << j.x << " " << j.y << " " << j.z << "\n" << pad(j.depth + 1)
      << (i == 0 ? "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                 : "CHANNELS 3 Zrotation Xrotation Yrotation\n");
    if (j.end) {
      // The head's end 15 cm up, a toe's 4 cm forward, a fingertip 2 cm on along its finger.
      const bool head = j.name == "Head", toe = j.name.find("ToeBase") != std::string::npos;
      const double x = head || toe ? 0.0 : (j.x > 0 ? 2.0 : -2.0);
      o << pad(j.depth + 1) << "End Site\n" << pad(j.depth + 1) << "{\n" << pad(j.depth + 2) << "OFFSET " << x << " "
        << (head ? 15.0 : 0.0) << " " << (toe ? 4.0 : 0.0) << "\n" << pad(j.depth + 1) << "}\n";
    }
    const int next = i + 1 < joints.size() ? joints[i + 1].depth : 0;
    for (int d = j.depth; d >= next; --d) o << pad(d) << "}\n";
  }
  o.precision(9);
  o << "MOTION\nFrames: " << frames << "\nFrame Time: " << 1.0 / fps << "\n";
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    for (size_t i = 0; i < joints.size(); ++i) {
      if (i == 0) {
        const double k = still_root ? 0.0 : 1.0;
        o << k * 20 * std::sin(0.3 * t) << " " << k * (95 + 2 * std::sin(1.1 * t)) << " " << k * 10 * t << " "
          << k * 5 * std::sin(0.7 * t) << " " << k * 3 * std::sin(0.5 * t) << " " << k * 40 * std::sin(0.2 * t);
        continue;
      }
      for (int c = 0; c < 3; ++c) o << " " << (10 + 3 * c) * std::sin((0.6 + 0.07 * double(i) + 0.2 * c) * t + 0.4 * double(i) + c);
    }
    o << "\n";
  }
  return o.str();
}

// Through import (assimp, the root locked as prepare locks it) and the genea2020 map, every one of
// the 21 model joints is where the independent FK of the same hierarchy puts its mapped joint
// (the fingertips at the end sites of the ...3 joints), in centimetres.
TEST(JointMap, Genea2020MapOnTheTrinityHierarchy) {
  testing::ScratchDir dir("gesturecl_trinity");
  const int frames = 90;
  const std::string moving = dir.file("Recording_001.bvh"), still = dir.file("still.bvh");
  std::ofstream(moving) << trinity_bvh(frames, 60.0, false);
  std::ofstream(still) << trinity_bvh(frames, 60.0, true);
  const config::JointMap map = config::load_joint_map(kMaps + "genea2020.toml");
  data::ImportOptions o;
  o.lock_root = true;
  o.root = map.root;
  const data::MotionClip clip = data::import_motion(moving, o);
  ASSERT_EQ(clip.frames, frames);
  EXPECT_NEAR(clip.fps, 60.0, 1e-4);  // assimp reads the frame time as a float
  const std::vector<float> v = data::apply_joint_map(clip, map, moving);
  ASSERT_EQ(v.size(), size_t(frames) * 63);
  const reference::BvhFk fk = reference::bvh_forward_kinematics(still);
  const auto index = [&](const std::string& name) {
    for (size_t j = 0; j < fk.names.size(); ++j)
      if (fk.names[j] == name) return j;
    ADD_FAILURE() << name << " is not in the reference's skeleton";
    return size_t(0);
  };
  const std::vector<std::string> expected = {
      "Spine", "Spine2", "Spine3", "Neck", "Head", "LeftArm", "LeftForeArm", "LeftHand",
      "EndSite_LeftHandThumb3", "EndSite_LeftHandIndex3", "EndSite_LeftHandMiddle3", "EndSite_LeftHandRing3",
      "EndSite_LeftHandPinky3", "RightArm", "RightForeArm", "RightHand", "EndSite_RightHandThumb3",
      "EndSite_RightHandIndex3", "EndSite_RightHandMiddle3", "EndSite_RightHandRing3", "EndSite_RightHandPinky3"};
  ASSERT_EQ(expected.size(), size_t(config::kModelJoints));
  double worst = 0;
  for (int f = 0; f < frames; ++f)
    for (int m = 0; m < config::kModelJoints; ++m) {
      const size_t j = index(expected[size_t(m)]);
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(double(v[(size_t(f) * 21 + size_t(m)) * 3 + size_t(c)]) -
                                         fk.positions[(size_t(f) * fk.names.size() + j) * 3 + size_t(c)]));
    }
  EXPECT_LT(worst, 1e-3) << "cm, the largest difference of any joint in any frame";
  // The map's scale is 1: the forearm (LeftForeArm to LeftHand) keeps the file's 25 cm.
  for (int f : {0, frames - 1}) {
    const float* e = &v[(size_t(f) * 21 + size_t(config::model_joint("left_elbow"))) * 3];
    const float* w = &v[(size_t(f) * 21 + size_t(config::model_joint("left_wrist"))) * 3];
    EXPECT_NEAR(std::sqrt((e[0] - w[0]) * (e[0] - w[0]) + (e[1] - w[1]) * (e[1] - w[1]) + (e[2] - w[2]) * (e[2] - w[2])),
                25.0, 1e-3);
  }
}

TEST(JointMap, CmuMapOnRealMotionCapture) {
  if (!fs::exists(kCmu)) GTEST_SKIP() << kCmu << " is missing (Debian assimp-testmodels)";
  const config::JointMap map = config::load_joint_map(kMaps + "cmu.toml");
  data::ImportOptions o;
  o.lock_root = true;
  o.root = map.root;
  const data::MotionClip clip = data::import_motion(kCmu, o);
  const std::vector<float> v = data::apply_joint_map(clip, map, kCmu);
  ASSERT_EQ(v.size(), size_t(clip.frames) * 63);
  const auto joint = [&](int f, int m) {
    return std::array<float, 3>{v[size_t(f) * 63 + m * 3], v[size_t(f) * 63 + m * 3 + 1], v[size_t(f) * 63 + m * 3 + 2]};
  };
  const int wrist = 7, thumb = 8, index = 9, pinky = 12, head = 4, spine = 0;
  for (int f : {0, clip.frames / 2, clip.frames - 1}) {
    const auto hand = clip.at(f, clip.skeleton.find("LeftHand"));
    for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(joint(f, wrist)[size_t(c)], float(hand[size_t(c)] * map.scale));
    EXPECT_EQ(joint(f, index), joint(f, pinky)) << "the four finger tips share the finger chain's end";
    EXPECT_NE(joint(f, thumb), joint(f, index));
    EXPECT_GT(joint(f, head)[1], joint(f, spine)[1]) << "the head is above the spine (y up)";
  }
}

// Every map gives centimetres: CMU's unit is 1/0.45 inch, so 01_01's femur (LeftUpLeg to LeftLeg,
// 7.158 units in the file) is 40.4 cm, where a scale of 1 left it at 7.2.
TEST(JointMap, CmuMapGivesCentimetres) {
  if (!fs::exists(kCmu)) GTEST_SKIP() << kCmu << " is missing (Debian assimp-testmodels)";
  const config::JointMap map = config::load_joint_map(kMaps + "cmu.toml");
  const data::MotionClip clip = data::import_motion(kCmu, {});
  const int hip = clip.skeleton.find("LeftUpLeg"), knee = clip.skeleton.find("LeftLeg");
  ASSERT_GE(hip, 0);
  ASSERT_GE(knee, 0);
  for (int f : {1, clip.frames / 2}) {
    const auto a = clip.at(f, hip), b = clip.at(f, knee);
    const double units = std::sqrt(std::pow(a[0] - b[0], 2) + std::pow(a[1] - b[1], 2) + std::pow(a[2] - b[2], 2));
    EXPECT_NEAR(units, 7.158, 0.01) << "the file's femur";
    EXPECT_NEAR(units * map.scale, 40.4, 0.1) << "the femur in cm";
  }
  EXPECT_EQ(map.hold_frames, 1) << "the T-pose frame";
  EXPECT_EQ(config::load_joint_map(kMaps + "synthetic.toml").scale, 1.0) << "gesturecl synth writes cm";
}

TEST(JointMap, MissingJointIsRefusedWithFileMapAndJoint) {
  if (!fs::exists(kCmu)) GTEST_SKIP() << kCmu << " is missing (Debian assimp-testmodels)";
  const config::JointMap map = config::load_joint_map(kMaps + "synthetic.toml");
  const data::MotionClip clip = data::import_motion(kCmu);
  try {
    data::apply_joint_map(clip, map, kCmu);
    ADD_FAILURE() << "mapped a skeleton that lacks Spine2";
  } catch (const data::DataError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(kCmu), std::string::npos) << m;
    EXPECT_NE(m.find("the joint map 'synthetic'"), std::string::npos) << m;
    EXPECT_NE(m.find("needs 'Spine2' for spine2, which the skeleton lacks"), std::string::npos) << m;
    EXPECT_NE(m.find("it has: Hips, LHipJoint"), std::string::npos) << m;
  }
}

TEST(JointMap, BadMapFilesAreRefused) {
  const std::string dir = (fs::temp_directory_path() / ("gesturecl_maps_" + std::to_string(::getpid()))).string();
  fs::create_directories(dir);
  std::ifstream in(kMaps + "cmu.toml");
  const std::string good((std::istreambuf_iterator<char>(in)), {});
  const auto refused = [&](const std::string& text, const std::string& problem) {
    const std::string path = dir + "/bad.toml";
    std::ofstream(path) << text;
    try {
      config::load_joint_map(path);
      ADD_FAILURE() << "accepted: " << problem;
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  std::string no_head = good;
  no_head.erase(no_head.find("head = \"Head\"\n"), 14);
  refused(no_head, "[joints] has no entry for head");
  refused(good + "\n[extra]\nx = 1\n", "unknown key 'extra' in the joint map");
  std::string typo = good;
  typo.replace(typo.find("left_elbow"), 10, "left_elbw");
  refused(typo, "'left_elbw' is not one of the 21 model joints");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gesturecl
