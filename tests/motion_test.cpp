// Motion import (data/motion.hpp, through assimp) and our BVH writer (data/bvh.hpp) on real
// motion capture: assimp-testmodels' CMU 01_01.bvh (120 fps) and Boxing_Toes.bvh (100 fps), and
// on a take of the synthetic corpus.
// World positions from the importer against an independent forward kinematics written from the
// BVH definition (tests/reference/bvh_fk.hpp), within 1e-4 of the skeleton's height; BVH write
// -> read gives the same positions; root locking, resampling, the 5 offsets of 20 fps, and
// refusals. Skipped where assimp-testmodels is missing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "data/bvh.hpp"
#include "config/model_skeleton.hpp"
#include "data/rotation_bvh.hpp"
#include "data/motion.hpp"
#include "tests/reference/bvh_fk.hpp"
#include "tests/synthetic_corpus.hpp"
#include "tests/test_files.hpp"

namespace gesturecl {
namespace {

namespace fs = std::filesystem;
const std::string kModels = "/usr/share/assimp/models/BVH/";

using TempDir = testing::ScratchDir;

double height(const reference::BvhFk& fk) {
  double lo = 1e30, hi = -1e30;
  for (size_t j = 0; j < fk.names.size(); ++j) {
    lo = std::min(lo, fk.positions[j * 3 + 1]);
    hi = std::max(hi, fk.positions[j * 3 + 1]);
  }
  return hi - lo;
}

// Every joint of the reference, found by name in the clip, at the given frames.
void expect_same_positions(const data::MotionClip& clip, const reference::BvhFk& fk, double tol,
                           const std::vector<int>& frames) {
  ASSERT_EQ(clip.frames, fk.frames);
  const size_t J = fk.names.size();
  double worst = 0;
  for (size_t j = 0; j < J; ++j) {
    const int k = clip.skeleton.find(fk.names[j]);
    ASSERT_GE(k, 0) << "the import has no joint " << fk.names[j];
    for (int f : frames) {
      const auto p = clip.at(f, k);
      for (int c = 0; c < 3; ++c) {
        const double d = std::abs(p[size_t(c)] - fk.positions[(size_t(f) * J + j) * 3 + size_t(c)]);
        worst = std::max(worst, d);
        ASSERT_LE(d, tol) << fk.names[j] << " frame " << f << " axis " << c;
      }
    }
  }
  std::cout << "  largest difference " << worst << " (tolerance " << tol << ")\n";
}

std::vector<int> some_frames(int frames) { return {0, 1, frames / 3, frames / 2, frames - 2, frames - 1}; }

bool have_models() { return fs::exists(kModels + "01_01.bvh"); }

// The real files, and "synthetic": a take of the synthetic corpus (tests/synthetic_corpus.hpp).
class RealMotion : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "synthetic") {
      if (testing::synthetic_corpus().empty()) GTEST_SKIP() << "espeak-ng is missing (the synthetic corpus needs it)";
      path = testing::synthetic_corpus() + "/synth_001.bvh";
    } else {
      if (!have_models()) GTEST_SKIP() << kModels << " is missing (Debian assimp-testmodels)";
      path = kModels + GetParam();
    }
  }
  std::string path;
};

TEST_P(RealMotion, ImportMatchesIndependentForwardKinematics) {
  const reference::BvhFk fk = reference::bvh_forward_kinematics(path);
  const data::MotionClip clip = data::import_motion(path);
  EXPECT_NEAR(clip.fps, 1.0 / fk.frame_time, 1e-3);
  std::cout << GetParam() << ": " << clip.frames << " frames at " << clip.fps << " fps, " << fk.names.size()
            << " joints, height " << height(fk) << "\n";
  expect_same_positions(clip, fk, 1e-4 * height(fk), some_frames(fk.frames));
}

// The reference's joints, offsets and local rotations through our writer, read back by assimp
// (and by the reference parser): the original positions.
TEST_P(RealMotion, BvhWriteThenReadGivesTheSamePositions) {
  const reference::BvhFk fk = reference::bvh_forward_kinematics(path);
  const size_t J = fk.names.size();
  data::BvhMotion m;
  m.fps = 1.0 / fk.frame_time;
  m.frames = std::min(fk.frames, 400);
  for (size_t j = 0; j < J; ++j) {
    m.joints.push_back({fk.end_site[j] ? "" : fk.names[j], fk.parents[j], fk.offsets[j], bool(fk.has_position[j]),
                        bool(fk.end_site[j])});
  }
  m.translations.assign(fk.translations.begin(), fk.translations.begin() + long(size_t(m.frames) * J * 3));
  m.rotations.assign(fk.rotations.begin(), fk.rotations.begin() + long(size_t(m.frames) * J * 9));
  // Position channels are written as the full local translation (OFFSET + channels) with
  // OFFSET 0, so the file states it once.
  for (size_t j = 0; j < J; ++j)
    if (m.joints[j].position_channels) m.joints[j].offset = {0, 0, 0};
  TempDir dir("gesturecl_motion");
  const std::string out = dir.file("out.bvh");
  data::write_bvh(out, m);
  reference::BvhFk original = fk;
  original.frames = m.frames;
  original.positions.resize(size_t(m.frames) * J * 3);
  const double tol = 1e-4 * height(fk);
  expect_same_positions(data::import_motion(out), original, tol, some_frames(m.frames));
  const reference::BvhFk again = reference::bvh_forward_kinematics(out);
  ASSERT_EQ(again.names, fk.names);
  for (size_t i = 0; i < original.positions.size(); ++i) ASSERT_NEAR(again.positions[i], original.positions[i], tol) << i;
}

// Locked root (§3.1): the root at the origin every frame; the others are the unlocked
// positions seen from the root: R^T (p - t) with the root's rotation R and translation t.
TEST_P(RealMotion, LockedRootStaysAtTheOriginWithZeroRotation) {
  const reference::BvhFk fk = reference::bvh_forward_kinematics(path);
  data::ImportOptions options;
  options.lock_root = true;
  const data::MotionClip clip = data::import_motion(path, options);
  const size_t J = fk.names.size();
  const int root = clip.skeleton.find(fk.names[0]);
  const double tol = 1e-4 * height(fk);
  for (int f : some_frames(fk.frames)) {
    const auto r = clip.at(f, root);
    for (float v : r) EXPECT_NEAR(v, 0.0, 1e-6);
    const double* R = &fk.rotations[size_t(f) * J * 9];
    const double* t = &fk.translations[size_t(f) * J * 3];
    for (size_t j = 1; j < J; ++j) {
      const double* p = &fk.positions[(size_t(f) * J + j) * 3];
      const auto got = clip.at(f, clip.skeleton.find(fk.names[j]));
      for (int a = 0; a < 3; ++a) {
        double want = 0;
        for (int b = 0; b < 3; ++b) want += R[b * 3 + a] * (p[b] - t[b]);
        ASSERT_NEAR(got[size_t(a)], want, tol) << fk.names[j] << " frame " << f;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Assimp, RealMotion, ::testing::Values("01_01.bvh", "Boxing_Toes.bvh", "synthetic"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('.')); });

TEST(Motion, PositionsBvhRoundTrip) {
  const std::vector<std::string> names = {"spine", "head", "left_wrist", "right_wrist"};
  const int frames = 7;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f);
  std::vector<float> pos(size_t(frames) * names.size() * 3);
  for (float& v : pos) v = u(rng);
  TempDir dir("gesturecl_motion");
  data::write_bvh(dir.file("p.bvh"), data::positions_as_bvh(names, pos, frames, 20.0));
  const data::MotionClip clip = data::import_motion(dir.file("p.bvh"));
  ASSERT_EQ(clip.frames, frames);
  EXPECT_NEAR(clip.fps, 20.0, 1e-6);
  for (size_t j = 0; j < names.size(); ++j) {
    const int k = clip.skeleton.find(names[j]);
    ASSERT_GE(k, 0) << names[j];
    for (int f = 0; f < frames; ++f)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(clip.at(f, k)[size_t(c)], pos[(size_t(f) * names.size() + j) * 3 + size_t(c)], 1e-4);
  }
}

// The rotation BVH (data/rotation_bvh.hpp) of a rigid 21-joint model skeleton, every joint
// turning by its own sines (the positions by our own forward kinematics here): read back
// through the independent forward kinematics and through assimp, every joint is where the
// positions put it (well within 0.1 cm), and every bone keeps one length over the frames.
TEST(Motion, RotationBvhOfARigidSkeletonGivesItsPositionsBack) {
  const int frames = 60, J = config::kModelJoints;
  const std::vector<int> parents = config::model_joint_parents();
  std::vector<std::array<double, 3>> offset(J);
  offset[0] = {0, 10, 1};
  offset[1] = {0, 11, 0};
  offset[2] = {0, 10, -1};
  offset[3] = {0, 12, 0};
  offset[4] = {0, 10, 2};
  for (int side = 0; side < 2; ++side) {
    const double s = side ? -1.0 : 1.0;
    const int shoulder = config::kFirstArmJoint + 8 * side;
    offset[size_t(shoulder)] = {18 * s, 4, 0};
    offset[size_t(shoulder + 1)] = {28 * s, 0, 0};
    offset[size_t(shoulder + 2)] = {25 * s, -1, 0};
    for (int tip = 0; tip < 5; ++tip) offset[size_t(shoulder + 3 + tip)] = {(9 - tip) * s, -1.0 * tip, 3.0 - 1.5 * tip};
  }
  using M = std::array<double, 9>;
  const auto mul = [](const M& a, const M& b) {
    M c{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) c[size_t(i * 3 + j)] += a[size_t(i * 3 + k)] * b[size_t(k * 3 + j)];
    return c;
  };
  const auto rot = [&](double z, double x, double y) {  // Rz Rx Ry, radians
    const M Rz = {std::cos(z), -std::sin(z), 0, std::sin(z), std::cos(z), 0, 0, 0, 1};
    const M Rx = {1, 0, 0, 0, std::cos(x), -std::sin(x), 0, std::sin(x), std::cos(x)};
    const M Ry = {std::cos(y), 0, std::sin(y), 0, 1, 0, -std::sin(y), 0, std::cos(y)};
    return mul(mul(Rz, Rx), Ry);
  };
  std::vector<float> pos(size_t(frames) * J * 3);
  for (int f = 0; f < frames; ++f) {
    const double t = f / 20.0;
    const M root = rot(0.2 * std::sin(t), 0.1 * std::sin(0.7 * t), 0.5 * std::sin(0.3 * t));
    std::vector<M> world(J);
    std::vector<std::array<double, 3>> p(J);
    for (int j = 0; j < J; ++j) {
      const int parent = parents[size_t(j)];
      const M& pw = parent < 0 ? root : world[size_t(parent)];
      const std::array<double, 3> base = parent < 0 ? std::array<double, 3>{0, 0, 0} : p[size_t(parent)];
      for (int c = 0; c < 3; ++c)
        p[size_t(j)][size_t(c)] = base[size_t(c)] + pw[size_t(c * 3)] * offset[size_t(j)][0] +
                                  pw[size_t(c * 3 + 1)] * offset[size_t(j)][1] + pw[size_t(c * 3 + 2)] * offset[size_t(j)][2];
      world[size_t(j)] = mul(pw, rot(0.6 * std::sin(t + j), 0.5 * std::sin(1.3 * t + 2 * j), 0.4 * std::sin(0.9 * t - j)));
      for (int c = 0; c < 3; ++c) pos[(size_t(f) * J + size_t(j)) * 3 + size_t(c)] = float(p[size_t(j)][size_t(c)]);
    }
  }
  const std::vector<std::string> names(config::model_joint_names().begin(), config::model_joint_names().end());
  TempDir dir("gesturecl_rotation_bvh");
  data::write_bvh(dir.file("r.bvh"), data::positions_as_rotation_bvh(names, parents, pos, frames, 20.0));
  const reference::BvhFk fk = reference::bvh_forward_kinematics(dir.file("r.bvh"));
  const data::MotionClip clip = data::import_motion(dir.file("r.bvh"));
  ASSERT_EQ(fk.frames, frames);
  ASSERT_EQ(clip.frames, frames);
  double worst_fk = 0, worst_assimp = 0, worst_length = 0;
  const auto index = [&](const std::string& n) {
    for (size_t k = 0; k < fk.names.size(); ++k)
      if (fk.names[k] == n) return k;
    ADD_FAILURE() << n << " is not in the file";
    return size_t(0);
  };
  std::vector<double> first_length(J, -1);
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < J; ++j) {
      const size_t k = index(names[size_t(j)]);
      const int a = clip.skeleton.find(names[size_t(j)]);
      ASSERT_GE(a, 0);
      std::array<double, 3> here{}, up{};
      for (int c = 0; c < 3; ++c) {
        const double want = pos[(size_t(f) * J + size_t(j)) * 3 + size_t(c)];
        here[size_t(c)] = fk.positions[(size_t(f) * fk.names.size() + k) * 3 + size_t(c)];
        worst_fk = std::max(worst_fk, std::abs(here[size_t(c)] - want));
        worst_assimp = std::max(worst_assimp, std::abs(clip.at(f, a)[size_t(c)] - want));
        const int parent = parents[size_t(j)];
        up[size_t(c)] = parent < 0 ? 0.0 : fk.positions[(size_t(f) * fk.names.size() + index(names[size_t(parent)])) * 3 + size_t(c)];
      }
      const double length = std::sqrt(std::pow(here[0] - up[0], 2) + std::pow(here[1] - up[1], 2) + std::pow(here[2] - up[2], 2));
      if (first_length[size_t(j)] < 0) first_length[size_t(j)] = length;
      worst_length = std::max(worst_length, std::abs(length - first_length[size_t(j)]));
    }
  EXPECT_LT(worst_fk, 1e-3) << "cm, the reference forward kinematics";
  EXPECT_LT(worst_assimp, 1e-3) << "cm, assimp";
  EXPECT_LT(worst_length, 1e-4) << "cm, a bone's length over the frames";
  EXPECT_GE(fk.names.size(), size_t(J) + 1 + 3 + 10) << "Hips, the 21 joints, spine2's 3 and the wrists' 10 connectors";
  // Given rest lengths (the training skeleton's) replace the motion's own: twice the true ones
  // give every bone twice its length in the file, in the same direction.
  std::vector<double> twice(J);
  for (int j = 0; j < J; ++j) {
    const auto& o = offset[size_t(j)];
    twice[size_t(j)] = 2 * std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
  }
  const data::BvhMotion b = data::positions_as_rotation_bvh(names, parents, pos, frames, 20.0, twice);
  for (const data::BvhJoint& joint : b.joints) {
    const auto it = std::find(names.begin(), names.end(), joint.name);
    if (it == names.end()) continue;
    const auto& o = joint.offset;
    EXPECT_NEAR(std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]), twice[size_t(it - names.begin())], 1e-9) << joint.name;
  }
  EXPECT_THROW(data::positions_as_rotation_bvh(names, parents, pos, frames, 20.0, {1.0, 2.0}), data::DataError);
}

TEST(Motion, EulerZxyRoundTrip) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-80.0, 80.0);
  for (int i = 0; i < 100; ++i) {
    const double z = u(rng), x = u(rng), y = u(rng);
    reference::bvh_detail::Mat R = reference::bvh_detail::mul(
        reference::bvh_detail::mul(reference::bvh_detail::rotation('Z', z), reference::bvh_detail::rotation('X', x)),
        reference::bvh_detail::rotation('Y', y));
    const double m[9] = {R[0], R[1], R[2], R[4], R[5], R[6], R[8], R[9], R[10]};
    const auto e = data::euler_zxy_degrees(m);
    EXPECT_NEAR(e[0], z, 1e-9);
    EXPECT_NEAR(e[1], x, 1e-9);
    EXPECT_NEAR(e[2], y, 1e-9);
  }
}

data::MotionClip ramp(int frames, double fps) {
  data::MotionClip c;
  c.skeleton.names = {"a", "b"};
  c.skeleton.parents = {-1, 0};
  c.fps = fps;
  c.frames = frames;
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 3; ++k) c.positions.push_back(float(f) / float(fps) * float(1 + j + k));  // linear in time
  return c;
}

TEST(Motion, ResampleTo100FpsAndTheFiveOffsetsOf20Fps) {
  for (double fps : {120.0, 60.0, 100.0}) {
    const data::MotionClip c = ramp(int(fps) * 2 + 1, fps);  // 2 s
    const data::MotionClip r = data::resample_motion(c, 100.0);
    EXPECT_EQ(r.frames, 201) << fps;
    EXPECT_DOUBLE_EQ(r.fps, 100.0);
    for (int f = 0; f < r.frames; ++f) EXPECT_NEAR(r.at(f, 1)[2], f / 100.0 * 4, 1e-5) << fps << " frame " << f;
  }
  const data::MotionClip c100 = ramp(203, 100.0);
  for (int o = 0; o < 5; ++o) {
    const data::MotionClip s = data::subsample_motion(c100, 5, o);
    EXPECT_DOUBLE_EQ(s.fps, 20.0);
    EXPECT_EQ(s.frames, (203 - o + 4) / 5);
    for (int f = 0; f < s.frames; ++f) EXPECT_FLOAT_EQ(s.at(f, 0)[0], c100.at(o + 5 * f, 0)[0]);
  }
  EXPECT_THROW(data::subsample_motion(c100, 5, 5), data::DataError);
}

TEST(Motion, BadFilesAreRefusedWithTheirName) {
  TempDir dir("gesturecl_motion");
  const auto expect_error = [](const std::string& path, const std::string& problem) {
    testing::expect_refusal<data::DataError>([&] { data::import_motion(path); }, {path, problem});
  };
  expect_error(dir.file("missing.bvh"), "no such motion file");
  { std::ofstream(dir.file("text.bvh")) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n"; }
  expect_error(dir.file("text.bvh"), "OFFSET needs three numbers");
  if (have_models()) {
    std::ifstream in(kModels + "01_01.bvh");
    std::string all((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir.file("cut.bvh")) << all.substr(0, all.size() / 2);
    // Cut inside a frame line: that line is short (check_bvh names it).
    expect_error(dir.file("cut.bvh"), "values; the hierarchy declares");
  }
  // A point skeleton of 3 frames, then its Frame Time or one value made hostile.
  const std::string good = dir.file("good.bvh");
  data::write_bvh(good, data::positions_as_bvh({"A"}, {0, 0, 0, 1, 1, 1, 2, 2, 2}, 3, 100.0));
  std::ifstream gin(good);
  const std::string text((std::istreambuf_iterator<char>(gin)), {});
  EXPECT_EQ(data::import_motion(good).frames, 3);
  const auto variant = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string t = text;
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    std::ofstream(dir.file(name)) << t;
    return dir.file(name);
  };
  const size_t ft = text.find("Frame Time:");
  const std::string frame_time = text.substr(ft, text.find('\n', ft) - ft);
  // A Frame Time of 0 reached a NaN index and a crash in resampling.
  expect_error(variant("zero_rate.bvh", frame_time, "Frame Time: 0"), "positive number of seconds");
  expect_error(variant("slow_rate.bvh", frame_time, "Frame Time: 100000"), "outside [1, 10000]");
  // A non-finite channel value: refused with its frame and joint, never a NaN position.
  const size_t last = text.rfind("2 2 2");
  ASSERT_NE(last, std::string::npos);
  std::string nan_text = text;
  nan_text.replace(last, 5, "2 1e999 2");
  std::ofstream(dir.file("inf.bvh")) << nan_text;
  try {
    const data::MotionClip c = data::import_motion(dir.file("inf.bvh"));
    for (float v : c.positions) EXPECT_TRUE(std::isfinite(v)) << "imported a non-finite position";
  } catch (const data::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("'1e999' is not a finite number"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gesturecl

namespace gesturecl {
namespace {

// FBX (the Trinity corpus' format) through the same importer: assimp-testmodels'
// animation_with_skeleton.fbx (24 fps). No independent FBX kinematics exists here, so the checks
// are structural: the frames and rate of its animation, finite positions that move, and bones
// whose channel holds one translation key (rigid offsets) keeping their lengths.
TEST(Motion, FbxImport) {
  const std::string path = "/usr/share/assimp/models/FBX/animation_with_skeleton.fbx";
  if (!fs::exists(path)) GTEST_SKIP() << path << " is missing (Debian assimp-testmodels)";
  const data::MotionClip clip = data::import_motion(path);
  EXPECT_NEAR(clip.fps, 24.0, 1e-6);
  ASSERT_GT(clip.frames, 10);
  double moved = 0, extent = 0;
  for (int j = 0; j < clip.joints(); ++j) {
    const auto a = clip.at(0, j);
    for (int f = 0; f < clip.frames; ++f) {
      const auto p = clip.at(f, j);
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(std::isfinite(p[size_t(c)]));
        moved = std::max(moved, double(std::abs(p[size_t(c)] - a[size_t(c)])));
        extent = std::max(extent, double(std::abs(p[size_t(c)])));
      }
    }
  }
  EXPECT_GT(moved, 1e-3 * extent) << "the animation moves joints";
  // Children whose parent is animated by rotation only keep their distance to it.
  int rigid = 0;
  for (int j = 0; j < clip.joints(); ++j) {
    const int p = clip.skeleton.parents[size_t(j)];
    if (p < 0) continue;
    const auto d = [&](int f) {
      const auto a = clip.at(f, j), b = clip.at(f, p);
      return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    };
    bool constant = true;
    for (int f = 1; f < clip.frames; ++f) constant = constant && std::abs(d(f) - d(0)) <= 1e-4 * std::max(1.0, extent);
    rigid += constant && d(0) > 1e-6;
  }
  EXPECT_GT(rigid, 3) << "bones of constant length";
}

}  // namespace
}  // namespace gesturecl
