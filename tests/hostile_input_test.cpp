// Hostile input (issue 17): every reader refuses a malformed file with an error naming the file
// and the problem, and never crashes, hangs or allocates what the input cannot justify. One
// test per class of failure that a sanitizer build and the fuzzers (fuzz/) found or could find;
// every crash a fuzzer finds becomes a case here.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "data/audio.hpp"
#include "data/motion.hpp"
#include "nn/safetensors.hpp"
#include "tests/test_files.hpp"

namespace gesturecl {
namespace {

using testing::ScratchDir;
using testing::expect_refusal;

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// A safetensors file with this JSON header (padded to 8 bytes) and `data` after it.
std::string safetensors_bytes(std::string header, const std::string& data) {
  header.append((8 - header.size() % 8) % 8, ' ');
  std::string out(8, '\0');
  for (int i = 0; i < 8; ++i) out[size_t(i)] = char((uint64_t(header.size()) >> (8 * i)) & 0xff);
  return out + header + data;
}

class SafetensorsHeader : public ::testing::Test {
 protected:
  void expect_bad(const std::string& header, const std::string& data, const std::string& problem) {
    write_bytes(path, safetensors_bytes(header, data));
    expect_refusal<std::runtime_error>([&] { nn::read_safetensors(path); }, {path, problem});
  }
  ScratchDir dir{"gesturecl_hostile_st"};
  const std::string path = dir.file("x.safetensors");
};

TEST_F(SafetensorsHeader, AWellFormedFileReads) {
  write_bytes(path, safetensors_bytes(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                                      R"("b":{"dtype":"F32","shape":[],"data_offsets":[8,12]}})",
                                      std::string(12, '\0')));
  const nn::TensorFile f = nn::read_safetensors(path);
  EXPECT_EQ(f.tensors.at("a").values.size(), 2u);
  EXPECT_EQ(f.tensors.at("b").values.size(), 1u);  // a 0-D tensor holds one value
}

TEST_F(SafetensorsHeader, NegativeDimension) {
  expect_bad(R"({"a":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", std::string(4, '\0'),
             "not a non-negative integer");
}

TEST_F(SafetensorsHeader, FractionalDimension) {
  expect_bad(R"({"a":{"dtype":"F32","shape":[1.5],"data_offsets":[0,4]}})", std::string(4, '\0'),
             "not a non-negative integer");
}

TEST_F(SafetensorsHeader, ShapeWhoseProductOverflows) {
  // 2^32 x 2^32 x 4 bytes wraps to 0 in 64 bits: the product must be checked as it is formed.
  expect_bad(R"({"a":{"dtype":"F32","shape":[4294967296,4294967296],"data_offsets":[0,0]}})", "",
             "needs more bytes than the data section");
}

TEST_F(SafetensorsHeader, OffsetsThatAreNotIntegers) {
  expect_bad(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0.0,4.5]}})", std::string(4, '\0'),
             "not two non-negative integers");
  expect_bad(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":["0","4"]}})", std::string(4, '\0'),
             "not two non-negative integers");
  expect_bad(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[-4,0]}})", std::string(4, '\0'),
             "not two non-negative integers");
}

TEST_F(SafetensorsHeader, OverlappingTensors) {
  expect_bad(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
             R"("b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
             std::string(12, '\0'), "overlaps");
}

TEST_F(SafetensorsHeader, HolesAndTrailingBytes) {
  expect_bad(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", std::string(8, '\0'),
             "belong to no tensor");
  expect_bad(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", std::string(8, '\0'),
             "after its last tensor");
}

TEST_F(SafetensorsHeader, EntriesOfTheWrongType) {
  expect_bad(R"({"a":3})", "", "is not an object");
  expect_bad(R"({"a":{"dtype":7,"shape":[1],"data_offsets":[0,4]}})", std::string(4, '\0'), "no dtype");
  expect_bad(R"({"a":{"dtype":"F32","shape":1,"data_offsets":[0,4]}})", std::string(4, '\0'), "no shape");
  expect_bad(R"({"__metadata__":[1]})", "", "__metadata__ is not an object");
}

TEST_F(SafetensorsHeader, HeaderOverTheFormatsLimit) {
  std::string bytes(8, '\0');
  const uint64_t n = 200'000'000;
  for (int i = 0; i < 8; ++i) bytes[size_t(i)] = char((n >> (8 * i)) & 0xff);
  write_bytes(path, bytes + "{}");
  expect_refusal<std::runtime_error>([&] { nn::read_safetensors(path); }, {path, "runs past the end"});
  // A file long enough for the declared length (sparse: nothing is written) is refused by the
  // limit before 200 MB are read.
  std::filesystem::resize_file(path, n + 16);
  expect_refusal<std::runtime_error>([&] { nn::read_safetensors(path); }, {path, "over the format's limit"});
}

TEST(SafetensorsFile, AnEndlessDeviceIsRefusedAtOnce) {
  // /dev/zero would be read forever: only regular files are read.
  expect_refusal<std::runtime_error>([] { nn::read_safetensors("/dev/zero"); }, {"/dev/zero", "not a regular file"});
  ScratchDir dir{"gesturecl_hostile_dir"};
  expect_refusal<std::runtime_error>([&] { nn::read_safetensors(dir.path().string()); }, {"not a regular file"});
}

// A two-joint BVH with `frames` lines (3 + 3 channels each) after the given header counts.
std::string bvh_text(const std::string& frame_lines, int declared_frames, const std::string& frame_time = "0.01") {
  return "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation "
         "Xrotation Yrotation\n  JOINT Spine\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation "
         "Yrotation\n    End Site\n    {\n      OFFSET 0 5 0\n    }\n  }\n}\nMOTION\nFrames: " +
         std::to_string(declared_frames) + "\nFrame Time: " + frame_time + "\n" + frame_lines;
}

class BvhText : public ::testing::Test {
 protected:
  void expect_bad(const std::string& text, std::initializer_list<std::string> parts) {
    write_bytes(path, text);
    expect_refusal<data::DataError>([&] { data::import_motion(path); }, parts);
  }
  ScratchDir dir{"gesturecl_hostile_bvh"};
  const std::string path = dir.file("x.bvh");
  const std::string good_line = "1 2 3 0 0 0 10 20 30\n";
};

TEST_F(BvhText, AWellFormedFileImports) {
  write_bytes(path, bvh_text(good_line + good_line, 2));
  const data::MotionClip clip = data::import_motion(path);
  EXPECT_EQ(clip.frames, 2);
}

TEST_F(BvhText, AFrameLineWithAValueMissingOrExtra) {
  // assimp alone would take the missing value from the next line and read garbage motion.
  expect_bad(bvh_text(good_line + "1 2 3 0 0 0 10 20\n" + good_line, 3),
             {path, ":20:", "frame 1 has 8 values", "declares 9 channels"});
  expect_bad(bvh_text(good_line + "1 2 3 0 0 0 10 20 30 40\n", 2), {path, "frame 1 has 10 values"});
}

TEST_F(BvhText, FewerFrameLinesThanDeclared) {
  expect_bad(bvh_text(good_line + good_line, 3), {path, "holds 2 frame lines", "Frames: 3"});
}

TEST_F(BvhText, MoreFrameLinesThanDeclaredReadTheDeclaredOnes) {
  // A common exporter's off-by-one (assimp's own Boxing_Toes.bvh has one line more).
  write_bytes(path, bvh_text(good_line + good_line + good_line, 2));
  EXPECT_EQ(data::import_motion(path).frames, 2);
  // ... but an extra line must still be well formed.
  expect_bad(bvh_text(good_line + good_line + "1 2\n", 2), {path, "frame 2 has 2 values"});
}

TEST_F(BvhText, NonFiniteValues) {
  for (const char* v : {"nan", "inf", "-inf", "1e999", "0x", "1,5"}) {
    expect_bad(bvh_text(good_line + "1 2 " + std::string(v) + " 0 0 0 10 20 30\n", 2), {path, "frame 1", "not a finite number"});
  }
  std::string t = bvh_text(good_line, 1);
  t.replace(t.find("OFFSET 0 10 0"), 13, "OFFSET 0 nan 0");
  expect_bad(t, {path, ":8:", "OFFSET value 'nan'"});
}

TEST_F(BvhText, AFrameTimeOfZeroOrNone) {
  expect_bad(bvh_text(good_line, 1, "0"), {path, "Frame Time"});
  expect_bad(bvh_text(good_line, 1, "-0.01"), {path, "Frame Time"});
  expect_bad(bvh_text(good_line, 1, "nan"), {path, "Frame Time"});
}

TEST_F(BvhText, AHierarchyDeeperThanAnySkeleton) {
  // 100000 nested joints overflowed the stack in assimp and in our walk; refused by the text
  // check before either sees it.
  std::string text = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  const int depth = 100000;
  for (int i = 1; i < depth; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n";
  text += std::string(size_t(depth), '}') + "\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0\n";
  expect_bad(text, {path, "nests deeper than 128 levels"});
  // A hierarchy at the limit is read.
  std::string ok = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (int i = 1; i < data::kMaxBvhDepth; ++i) ok += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n";
  ok += std::string(size_t(data::kMaxBvhDepth), '}') + "\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0\n";
  write_bytes(path, ok);
  EXPECT_EQ(data::import_motion(path).joints(), data::kMaxBvhDepth);
}

TEST_F(BvhText, UnbalancedBracesAndNoMotion) {
  expect_bad("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\n}\nMOTION\n", {path, "closes no joint"});
  expect_bad("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n", {path, "no MOTION section"});
  expect_bad("hello", {path, "no MOTION section"});
}

TEST(MotionFile, AnEndlessDeviceIsRefused) {
  expect_refusal<data::DataError>([] { data::import_motion("/dev/zero"); }, {"/dev/zero", "not a regular file"});
}

}  // namespace
}  // namespace gesturecl
