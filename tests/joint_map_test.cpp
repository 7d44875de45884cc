// Joint maps (configs/joint_maps/*.toml, data/joint_map.hpp): every shipped map loads and names
// all 21 model joints; the CMU map on real motion capture (assimp-testmodels 01_01.bvh) gives
// the model's 63 values per frame with the fingertip handling its file states; a skeleton that
// lacks a mapped joint and bad map files are refused with the file, the map and the joint.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "data/joint_map.hpp"
#include "train/config.hpp"
#include "tests/test_files.hpp"


namespace gesturecl {
namespace {

namespace fs = std::filesystem;
const std::string kMaps = GESTURECL_SOURCE_DIR "/configs/joint_maps/";
const std::string kCmu = "/usr/share/assimp/models/BVH/01_01.bvh";

TEST(JointMap, ShippedMapsLoad) {
  for (const char* name : {"cmu", "genea2020", "synthetic"}) {
    const data::JointMap m = train::load_joint_map(kMaps + name + ".toml");
    EXPECT_EQ(m.name, name);
    EXPECT_EQ(m.root, "Hips");
    for (const auto& candidates : m.joints) EXPECT_FALSE(candidates.empty());
  }
  const data::JointMap g = train::load_joint_map(kMaps + "genea2020.toml");
  EXPECT_EQ(g.joints[8], (std::vector<std::string>{"LeftHandThumb4", "EndSite_LeftHandThumb3", "LeftHandThumb3"}));
}

TEST(JointMap, CmuMapOnRealMotionCapture) {
  if (!fs::exists(kCmu)) GTEST_SKIP() << kCmu << " is missing (Debian assimp-testmodels)";
  const data::JointMap map = train::load_joint_map(kMaps + "cmu.toml");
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
  const data::JointMap map = train::load_joint_map(kMaps + "cmu.toml");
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
  EXPECT_EQ(train::load_joint_map(kMaps + "synthetic.toml").scale, 1.0) << "gesturecl synth writes cm";
}

TEST(JointMap, MissingJointIsRefusedWithFileMapAndJoint) {
  if (!fs::exists(kCmu)) GTEST_SKIP() << kCmu << " is missing (Debian assimp-testmodels)";
  const data::JointMap map = train::load_joint_map(kMaps + "synthetic.toml");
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
      train::load_joint_map(path);
      ADD_FAILURE() << "accepted: " << problem;
    } catch (const train::ConfigError& e) {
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
