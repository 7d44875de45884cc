// Hostile input: every reader refuses a malformed file with an error naming the file
// and the problem, and never crashes, hangs or allocates what the input cannot justify. One
// test per class of failure that a sanitizer build and the fuzzers (fuzz/) found or could find;
// every crash a fuzzer finds becomes a case here.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "data/audio.hpp"
#include "data/motion.hpp"
#include "data/phases.hpp"
#include "io/atomic_file.hpp"
#include "io/safetensors.hpp"
#include "tests/synthetic_corpus.hpp"
#include "config/config.hpp"
#include "data/dataset_cache.hpp"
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
    expect_refusal<std::runtime_error>([&] { io::read_safetensors(path); }, {path, problem});
  }
  ScratchDir dir{"gesturecl_hostile_st"};
  const std::string path = dir.file("x.safetensors");
};

TEST_F(SafetensorsHeader, AWellFormedFileReads) {
  write_bytes(path, safetensors_bytes(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                                      R"("b":{"dtype":"F32","shape":[],"data_offsets":[8,12]}})",
                                      std::string(12, '\0')));
  const io::TensorFile f = io::read_safetensors(path);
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
  expect_refusal<std::runtime_error>([&] { io::read_safetensors(path); }, {path, "runs past the end"});
  // A file long enough for the declared length (sparse: nothing is written) is refused by the
  // limit before 200 MB are read.
  std::filesystem::resize_file(path, n + 16);
  expect_refusal<std::runtime_error>([&] { io::read_safetensors(path); }, {path, "over the format's limit"});
}

TEST(SafetensorsFile, AnEndlessDeviceIsRefusedAtOnce) {
  // /dev/zero would be read forever: only regular files are read.
  expect_refusal<std::runtime_error>([] { io::read_safetensors("/dev/zero"); }, {"/dev/zero", "not a regular file"});
  ScratchDir dir{"gesturecl_hostile_dir"};
  expect_refusal<std::runtime_error>([&] { io::read_safetensors(dir.path().string()); }, {"not a regular file"});
}

// A 16-bit PCM WAV written byte by byte, so its header can say anything.
std::string wav_bytes(uint32_t rate, uint16_t channels, uint32_t frames) {
  auto u32 = [](uint32_t v) { return std::string{char(v), char(v >> 8), char(v >> 16), char(v >> 24)}; };
  auto u16 = [](uint16_t v) { return std::string{char(v), char(v >> 8)}; };
  const uint32_t data = frames * channels * 2;
  return "RIFF" + u32(36 + data) + "WAVE" + "fmt " + u32(16) + u16(1) + u16(channels) + u32(rate) +
         u32(rate * channels * 2) + u16(uint16_t(channels * 2)) + u16(16) + "data" + u32(data) + std::string(data, '\1');
}

TEST(WavHeader, ARateOfAFewHzIsRefusedBeforeAnythingIsAllocated) {
  // 1 s of samples at a declared 4 Hz would be 4000 s at 16 kHz after resampling.
  ScratchDir dir{"gesturecl_hostile_wav"};
  const std::string path = dir.file("slow.wav");
  write_bytes(path, wav_bytes(4, 1, 16000));
  expect_refusal<data::DataError>([&] { data::load_speech(path); }, {path, "sample rate of 4 Hz", "outside"});
  write_bytes(path, wav_bytes(16000, 1, 16000));
  EXPECT_EQ(data::load_speech(path).samples.size(), 16000u);  // the same samples at a real rate
}

TEST(WavHeader, AbsurdChannelCount) {
  ScratchDir dir{"gesturecl_hostile_wav"};
  const std::string path = dir.file("many.wav");
  write_bytes(path, wav_bytes(16000, 1000, 10));
  expect_refusal<data::DataError>([&] { data::read_audio(path); }, {path, "1000 channels"});
}

TEST(Resample, RatiosPastLibsamplerateslimitAreRefusedBeforeAllocating) {
  data::Audio a;
  a.sample_rate = 1;
  a.samples.assign(100000, 0.f);
  expect_refusal<data::DataError>([&] { data::resample(a, 16000); }, {"ratio past 256"});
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

std::string eaf_text(const std::string& t1, const std::string& t2) {
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<ANNOTATION_DOCUMENT><TIME_ORDER><TIME_SLOT TIME_SLOT_ID="ts1" TIME_VALUE=")" + t1 +
         R"("/><TIME_SLOT TIME_SLOT_ID="ts2" TIME_VALUE=")" + t2 + R"("/></TIME_ORDER>
<TIER TIER_ID="phase"><ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="a1" TIME_SLOT_REF1="ts1" TIME_SLOT_REF2="ts2">
<ANNOTATION_VALUE>stroke</ANNOTATION_VALUE></ALIGNABLE_ANNOTATION></ANNOTATION></TIER></ANNOTATION_DOCUMENT>)";
}

TEST(ElanTimes, WholeMillisecondsAreRead) {
  ScratchDir dir{"gesturecl_hostile_eaf"};
  write_bytes(dir.file("a.eaf"), eaf_text("500", "1250"));
  const auto s = data::read_phases(dir.file("a.eaf"));
  ASSERT_EQ(s.size(), 1u);
  EXPECT_DOUBLE_EQ(s[0].start, 0.5);
  EXPECT_DOUBLE_EQ(s[0].end, 1.25);
}

TEST(ElanTimes, TimesThatAreNotWholeMillisecondsAreRefused) {
  // pugixml's as_double read "1.5e3" as 1500, "12ms" as 12 and "abc" as 0.
  ScratchDir dir{"gesturecl_hostile_eaf"};
  for (const char* bad : {"1.5", "12ms", "abc", "-40", "", "1e3"}) {
    write_bytes(dir.file("a.eaf"), eaf_text("0", bad));
    expect_refusal<data::DataError>([&] { data::read_phases(dir.file("a.eaf")); },
                                    {dir.file("a.eaf"), "time slot 'ts2'", "not a whole number of milliseconds"});
  }
}

TEST(AnnotationFile, AnEndlessDeviceIsRefused) {
  expect_refusal<data::DataError>([] { data::read_phases("/dev/zero"); }, {"/dev/zero", "not a regular file"});
  expect_refusal<data::DataError>([] { data::read_audio("/dev/zero"); }, {"/dev/zero", "not a regular file"});
}

namespace fs = std::filesystem;

// A cache prepared once from the synthetic corpus; each test works on a copy.
class CacheIndex : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (testing::synthetic_corpus().empty()) return;
    source_ = new ScratchDir("gesturecl_hostile_cache");
    config::Config config = config::default_config();
    config.data.validation_segments = 1;
    config.data.validation_seconds = 2.0f;
    const config::JointMap map = config::load_joint_map(GESTURECL_SOURCE_DIR "/configs/joint_maps/synthetic.toml");
    data::prepare_dataset(testing::synthetic_corpus(), source_->file("cache"), config, map, [](const std::string&) {});
  }
  static void TearDownTestSuite() { delete source_; }
  void SetUp() override {
    if (source_ == nullptr) GTEST_SKIP() << "needs espeak-ng for the synthetic corpus";
    fs::copy(source_->file("cache"), cache, fs::copy_options::recursive);
    original = index();
  }
  nlohmann::json index() const { return nlohmann::json::parse(std::ifstream(cache + "/dataset.json")); }
  // One change to the prepared index (each call starts from the original).
  void expect_index_refused(const std::function<void(nlohmann::json&)>& change, const std::string& problem) {
    nlohmann::json j = original;
    change(j);
    std::ofstream(cache + "/dataset.json") << j.dump();
    expect_refusal<data::DataError>([&] { data::read_cache(cache); }, {cache + "/dataset.json", problem});
  }
  static ScratchDir* source_;
  ScratchDir dir{"gesturecl_hostile_copy"};
  const std::string cache = dir.file("cache");
  nlohmann::json original;
};
ScratchDir* CacheIndex::source_ = nullptr;

TEST_F(CacheIndex, ACopyReads) { EXPECT_EQ(data::read_cache(cache).takes.size(), 1u); }

TEST_F(CacheIndex, NormalisationOfTheWrongLength) {
  expect_index_refused([](nlohmann::json& j) { j["normalisation"]["speech_mean"].erase(0); }, "26 speech means, not 27");
  expect_index_refused([](nlohmann::json& j) { j["normalisation"]["motion_std"].push_back(1.0); }, "64 motion deviations, not 63");
}

TEST_F(CacheIndex, ZeroNegativeOrNullDeviations) {
  expect_index_refused([](nlohmann::json& j) { j["normalisation"]["speech_std"][3] = 0.0; }, "speech deviation 3 is 0");
  expect_index_refused([](nlohmann::json& j) { j["normalisation"]["motion_std"][5] = -2.0; }, "motion deviation 5 is -2");
  // What a NaN in one take made of the whole normalisation before: null.
  expect_index_refused([](nlohmann::json& j) { j["normalisation"]["motion_mean"][0] = nullptr; }, "motion_mean[0] is null, not a number");
}

TEST_F(CacheIndex, NumbersThatAreNotWholeOrOutOfRange) {
  // fuzz_dataset's finding: a format_version of 2.7e83 was converted to int (undefined).
  expect_index_refused([](nlohmann::json& j) { j["format_version"] = 2.7e83; }, "'format_version' is");
  expect_index_refused([](nlohmann::json& j) { j["format_version"] = 2.5; }, "not a whole number");
  expect_index_refused([](nlohmann::json& j) { j["validation"][0]["start"] = 1e300; }, "'start' is");
  expect_index_refused([](nlohmann::json& j) { j["validation"][0]["end"] = 4294967296ull; }, "'end' is 4294967296");
  expect_index_refused([](nlohmann::json& j) { j["joint_map"]["hold_frames"] = "one"; }, "'hold_frames' is \"one\"");
}

TEST_F(CacheIndex, ReversedOrOutsideValidationSegments) {
  expect_index_refused([](nlohmann::json& j) { std::swap(j["validation"][0]["start"], j["validation"][0]["end"]); },
                       "is not inside its");
  expect_index_refused([](nlohmann::json& j) { j["validation"][0]["end"] = 1 << 30; }, "is not inside its");
  expect_index_refused([](nlohmann::json& j) { j["validation"][0]["take"] = "nobody"; }, "validation[0]: take 'nobody' is not listed in 'takes'");
}

TEST_F(CacheIndex, AFailedPrepareLeavesThePreviousCacheWhole) {
  // A second prepare whose every take fails: it throws, and the previous cache is as it was,
  // with no staging folder left beside it.
  const std::string bad = dir.file("bad_data");
  fs::create_directories(bad);
  std::ofstream(bad + "/take.wav") << "not audio";
  std::ofstream(bad + "/take.bvh") << "not motion";
  const config::JointMap map = config::load_joint_map(GESTURECL_SOURCE_DIR "/configs/joint_maps/synthetic.toml");
  const std::string before = index().dump();
  EXPECT_THROW(data::prepare_dataset(bad, cache, config::default_config(), map, [](const std::string&) {}), data::DataError);
  EXPECT_EQ(index().dump(), before);
  EXPECT_EQ(data::read_cache(cache).takes.size(), 1u);
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();
}

TEST_F(CacheIndex, AFolderOfTheUsersIsNeverReplaced) {
  const std::string mine = dir.file("mine");
  fs::create_directories(mine);
  std::ofstream(mine + "/notes.txt") << "keep me";
  const config::JointMap map = config::load_joint_map(GESTURECL_SOURCE_DIR "/configs/joint_maps/synthetic.toml");
  expect_refusal<data::DataError>(
      [&] { data::prepare_dataset(testing::synthetic_corpus(), mine, config::default_config(), map, [](const std::string&) {}); },
      {mine, "is not a prepared dataset", "nothing was changed"});
  EXPECT_TRUE(fs::exists(mine + "/notes.txt"));
}

TEST(JointMapFile, NonFiniteOrAbsurdScalesAreRefused) {
  ScratchDir dir{"gesturecl_hostile_map"};
  std::ifstream in(GESTURECL_SOURCE_DIR "/configs/joint_maps/synthetic.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("scale");
  ASSERT_NE(at, std::string::npos);
  const std::string before = text.substr(0, at), after = text.substr(text.find('\n', at));
  for (const char* bad : {"inf", "nan", "-1.0", "0.0", "1e300"}) {
    std::ofstream(dir.file("m.toml")) << before << "scale = " << bad << after;
    expect_refusal<config::ConfigError>([&] { config::load_joint_map(dir.file("m.toml")); },
                                       {dir.file("m.toml"), "scale must be a finite number"});
  }
}

// One writer per folder (io/folder_lock.hpp): the lock file beside the folder; a second
// exclusive lock, or a shared one beside an exclusive one, refused naming the folder and the
// holder; shared locks together; a released lock free again. (flock locks of two descriptors
// exclude each other within one process too, so one process stands for two here.)
TEST(FolderLock, ASecondWriterIsRefusedNamingTheFolderAndTheHolder) {
  ScratchDir dir{"gesturecl_folder_lock"};
  const std::string folder = dir.file("run");
  EXPECT_EQ(io::FolderLock::lock_path(folder + "/"), dir.file(".run.lock"));
  EXPECT_EQ(io::FolderLock::lock_path("a/b"), "a/.b.lock");
  {
    io::FolderLock first(folder, io::FolderLock::Mode::Exclusive, "gesturecl train");
    EXPECT_TRUE(fs::exists(dir.file(".run.lock")));
    expect_refusal<io::InputError>(
        [&] { io::FolderLock second(folder, io::FolderLock::Mode::Exclusive, "gesturecl train"); },
        {folder + ": in use by process " + std::to_string(::getpid()), "gesturecl train", "nothing was changed"});
    expect_refusal<io::InputError>(
        [&] { io::FolderLock reader(folder, io::FolderLock::Mode::Shared, "reading"); }, {folder + ": in use by"});
  }
  {
    io::FolderLock a(folder, io::FolderLock::Mode::Shared, "reading");
    io::FolderLock b(folder, io::FolderLock::Mode::Shared, "reading");  // readers together
    expect_refusal<io::InputError>(
        [&] { io::FolderLock writer(folder, io::FolderLock::Mode::Exclusive, "gesturecl prepare"); }, {"in use by"});
  }
  EXPECT_NO_THROW(io::FolderLock(folder, io::FolderLock::Mode::Exclusive, "gesturecl train")) << "released";
}

TEST(StagingDir, WhatAKilledRunLeftIsCleanedOrPutBack) {
  ScratchDir dir{"gesturecl_hostile_staging"};
  const std::string target = dir.file("out");
  // Killed between moving the previous folder aside and renaming the new one in: the previous
  // one comes back; a killed run's staging folder goes.
  fs::create_directories(target + ".old-4242");
  std::ofstream(target + ".old-4242/marker") << "previous";
  fs::create_directories(target + ".partial-4343");
  std::ofstream(target + ".partial-4343/half") << "half";
  fs::create_directories(target + ".partial-mine");  // not a run's: kept
  {
    io::StagingDir staging(target, [](const std::string&) { return true; }, "test folder");
    EXPECT_TRUE(fs::exists(target + "/marker"));
    EXPECT_FALSE(fs::exists(target + ".old-4242"));
    EXPECT_FALSE(fs::exists(target + ".partial-4343"));
    EXPECT_TRUE(fs::exists(target + ".partial-mine"));
    std::ofstream(staging.path() + "/new") << "new";
    // not committed: the staging folder goes, the previous folder stays
  }
  EXPECT_TRUE(fs::exists(target + "/marker"));
  EXPECT_FALSE(fs::exists(target + "/new"));
  {
    io::StagingDir staging(target, [](const std::string&) { return true; }, "test folder");
    std::ofstream(staging.path() + "/new") << "new";
    staging.commit();
  }
  EXPECT_TRUE(fs::exists(target + "/new"));
  EXPECT_FALSE(fs::exists(target + "/marker"));
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path()))
    entries += e.path().filename() != "out.partial-mine" && e.path().filename() != ".out.lock";
  EXPECT_EQ(entries, 1u) << "only the committed folder remains (and its lock file, io/folder_lock.hpp)";
  EXPECT_TRUE(fs::exists(dir.file(".out.lock")));
}

TEST(TempFile, AFailedOrInterruptedWriteLeavesNoTmp) {
  ScratchDir dir{"gesturecl_hostile_tmp"};
  const std::string path = dir.file("x.json");
  io::write_file_atomic(path, "one");
  {
    io::TempFile tmp(path + ".tmp");
    std::ofstream(tmp.path()) << "half";
    // an exception here: the guard removes it
  }
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(std::ifstream(path).rdbuf()), {}), "one");
}

}  // namespace
}  // namespace gesturecl
