// `gesturecl tune`'s parts: the per-device tuning file (written, read back, refused with its
// name and the place when it is bad, found where the commands look) and the tuner itself (the
// defaults always measured, a wrong candidate caught by the reference and never chosen).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "backend/context.hpp"
#include "backend/kernel_source.hpp"
#include "tests/scoped_env.hpp"
#include "tests/test_context.hpp"
#include "tests/test_files.hpp"
#include "tune/tuner.hpp"
#include "tune/tuning_file.hpp"

namespace gesturecl {
namespace {

using testing::test_context;
using tune::DeviceKey;
using tune::TuningFile;

TuningFile sample_file() {
  TuningFile f;
  f.key = {"Some Platform", "Some Device", "1.2.3", 4};
  f.tuning.set("gemm.family", "simt");
  f.tuning.set("gemm.simt_group", "8");
  f.tuning.set("gru.register_tile", "passes");
  f.tuned_json = R"({"date": "2026-12-25T00:00:00Z"})";
  return f;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(TuningFile, WhatIsWrittenIsReadBack) {
  testing::ScratchDir dir("gesturecl_tuning_file");
  const std::string path = dir.file("sub/t.json");  // the folder is made
  tune::write_tuning_file(path, sample_file());
  const TuningFile back = tune::read_tuning_file(path);
  EXPECT_EQ(back.key, sample_file().key);
  EXPECT_EQ(back.tuning.values(), sample_file().tuning.values());
  EXPECT_EQ(back.tuning.source, path);
  EXPECT_EQ(nlohmann::json::parse(back.tuned_json)["date"], "2026-12-25T00:00:00Z");
}

TEST(TuningFile, ABadFileIsRefusedWithItsNameAndWhatIsWrong) {
  testing::ScratchDir dir("gesturecl_tuning_bad");
  const std::string path = dir.file("t.json");
  const auto read = [&] { tune::read_tuning_file(path); };
  write(path, "{\"gesturecl_tuning\": 1,\n \"device\": [}");
  std::string e = error_of(read);
  EXPECT_NE(e.find(path + ": not JSON"), std::string::npos) << e;
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
  write(path, R"({"hello": 1})");
  e = error_of(read);
  EXPECT_NE(e.find(path + ": not a gesturecl tuning file"), std::string::npos) << e;
  write(path, R"({"gesturecl_tuning": 2, "device": {}, "parameters": {}})");
  e = error_of(read);
  EXPECT_NE(e.find("this gesturecl reads version 1"), std::string::npos) << e;
  write(path, R"({"gesturecl_tuning": 1, "device": {"platform": "p", "device": "d", "driver_version": "v"},
                  "parameters": {}})");
  e = error_of(read);
  EXPECT_NE(e.find("\"device\" has no \"compute_units\""), std::string::npos) << e;
  write(path, R"({"gesturecl_tuning": 1, "device": {"platform": "p", "device": "d", "driver_version": "v",
                  "compute_units": 2}, "parameters": {"gemm.simt_group": "12"}})");
  e = error_of(read);
  EXPECT_NE(e.find(path + ": \"parameters\": tuning parameter gemm.simt_group = '12': expected one of 8, 16"),
            std::string::npos)
      << e;
  write(path, R"({"gesturecl_tuning": 1, "device": {"platform": "p", "device": "d", "driver_version": "v",
                  "compute_units": 2}, "parameters": {"gemm.simt_group": 8}})");
  e = error_of(read);
  EXPECT_NE(e.find("\"parameters\".\"gemm.simt_group\" is a number, expected a string"), std::string::npos) << e;
}

// Where the commands look: $GESTURECL_TUNING (off, or a file that must be this device's), else
// the device's file in the tuning folder, used only when it names this device.
TEST(TuningFile, TheCommandsFindTheDevicesFileAndOnlyIt) {
  testing::ScratchDir dir("gesturecl_tuning_find");
  testing::ScopedEnv cache("GESTURECL_CACHE_DIR", dir.path().string().c_str());
  testing::ScopedEnv unset("GESTURECL_TUNING", nullptr);
  const DeviceInfo& device = test_context().device();
  const DeviceKey key = DeviceKey::of(device);
  EXPECT_EQ(tune::tuning_dir(), dir.path() / "tuning");
  EXPECT_EQ(tune::default_tuning_path(key).parent_path(), dir.path() / "tuning");

  tune::TuningChoice none = tune::find_tuning(device);
  EXPECT_TRUE(none.tuning.empty());
  EXPECT_EQ(none.why.rfind("none (no file at " + tune::default_tuning_path(key).string(), 0), 0u) << none.why;

  TuningFile mine = sample_file();
  mine.key = key;
  tune::write_tuning_file(tune::default_tuning_path(key), mine);
  tune::TuningChoice found = tune::find_tuning(device);
  EXPECT_EQ(found.tuning.values(), mine.tuning.values());
  EXPECT_EQ(found.why, tune::default_tuning_path(key).string());
  Context tuned(device, found.tuning);
  EXPECT_EQ(tuned.gemm_family(), Context::KernelFamily::Simt);
  EXPECT_EQ(tuned.gemm_simt().group, 8);

  // A file at that name made on another device (copied in by hand) is not used.
  tune::write_tuning_file(tune::default_tuning_path(key), sample_file());
  tune::TuningChoice other = tune::find_tuning(device);
  EXPECT_TRUE(other.tuning.empty());
  EXPECT_NE(other.why.find("is for Some Platform / Some Device"), std::string::npos) << other.why;

  {
    testing::ScopedEnv off("GESTURECL_TUNING", "off");
    tune::write_tuning_file(tune::default_tuning_path(key), mine);
    EXPECT_TRUE(tune::find_tuning(device).tuning.empty());
  }
  const std::string foreign = dir.file("foreign.json");
  tune::write_tuning_file(foreign, sample_file());
  testing::ScopedEnv named("GESTURECL_TUNING", foreign.c_str());
  const std::string e = error_of([&] { tune::find_tuning(device); });
  EXPECT_NE(e.find(foreign + " (GESTURECL_TUNING) was tuned on Some Platform / Some Device"), std::string::npos) << e;
  EXPECT_NE(e.find("not on the selected " + key.label()), std::string::npos) << e;
}

// Without HOME (and the other two), there is no tuning folder: the defaults, and tune says why.
TEST(TuningFile, WithoutAnyCacheFolderTheCommandsTakeTheDefaults) {
  testing::ScopedEnv a("GESTURECL_CACHE_DIR", nullptr), b("XDG_CACHE_HOME", nullptr), c("HOME", nullptr);
  testing::ScopedEnv d("GESTURECL_TUNING", nullptr);
  const tune::TuningChoice choice = tune::find_tuning(test_context().device());
  EXPECT_TRUE(choice.tuning.empty());
  EXPECT_NE(choice.why.find("none of GESTURECL_CACHE_DIR, XDG_CACHE_HOME and HOME is set"), std::string::npos)
      << choice.why;
  EXPECT_NE(error_of([] { tune::tuning_dir(); }).find("no folder for tuning files"), std::string::npos);
}

TEST(TuningFile, DevicesWithTheSameNamesButAnotherDriverGetAnotherFile) {
  DeviceKey a{"P", "D", "1.0", 2}, b = a;
  b.driver_version = "1.1";
  EXPECT_NE(a.slug(), b.slug());
  b = a;
  b.compute_units = 4;
  EXPECT_NE(a.slug(), b.slug());
  EXPECT_EQ(a.slug(), DeviceKey(a).slug());
  EXPECT_EQ(a.slug().find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789-_"), std::string::npos) << a.slug();
}

// The GRU group at --quick: fused steps with both register tiles, the SIMT shape's fused steps
// and the GEMM steps measured,
// the defaults among them and marked,
// the winner the fastest that passed, and only gru.* in what it writes.
TEST(Tuner, MeasuresEveryCandidateWithTheDefaultsAndPicksTheFastest) {
  testing::ScopedEnv no_family("GESTURECL_KERNEL_FAMILY", nullptr);
  testing::ScopedEnv no_tile("GESTURECL_REGISTER_TILE", nullptr);
  tune::TuneOptions options;
  options.quick = true;
  options.groups = {"gru"};
  const tune::TuneReport report = tune::run_tuner(test_context().device(), options);
  ASSERT_EQ(report.groups.size(), 1u);
  const tune::GroupResult& g = report.groups[0];
  EXPECT_EQ(g.group, "gru");
  ASSERT_EQ(g.candidates.size(), 4u);
  ASSERT_GE(g.default_index, 0);
  ASSERT_GE(g.best, 0);
  double fastest = 1e30;
  for (const tune::Candidate& c : g.candidates) {
    EXPECT_TRUE(c.pass) << c.label << ": " << c.failure;
    EXPECT_EQ(c.seconds.size(), g.cases.size());
    fastest = std::min(fastest, c.total());
  }
  // The fastest, unless the confirmation round (it and the defaults timed again in turn) found
  // it less than 3 % faster than the defaults, which then stay.
  const double chosen = g.candidates[size_t(g.best)].total();
  if (g.best == g.default_index && chosen != fastest) {
    EXPECT_TRUE(g.within_margin);
    EXPECT_GT(g.confirm_best_seconds * 1.03, g.confirm_default_seconds);
  } else if (g.best != g.default_index) {
    EXPECT_EQ(chosen, fastest);
    EXPECT_FALSE(g.within_margin);
    EXPECT_LE(g.confirm_best_seconds * 1.03, g.confirm_default_seconds);
  }
  const Tuning best = report.best();
  EXPECT_TRUE(best.get("gru.steps").has_value());
  for (const auto& [name, value] : best.values()) EXPECT_EQ(name.rfind("gru.", 0), 0u) << name;
  const nlohmann::json j = nlohmann::json::parse(tune::report_json(report, R"({"groups": [{"group": "gemm"}]})"));
  ASSERT_EQ(j["groups"].size(), 2u) << "the earlier gemm record is kept";
  EXPECT_EQ(j["groups"][0]["group"], "gru");
  EXPECT_EQ(j["groups"][1]["group"], "gemm");
  EXPECT_NE(tune::format_report(report).find("chosen: "), std::string::npos);
}

// A candidate whose kernels compute a wrong result (here the SIMT GEMM scaled by 1.001, an error
// no crash and no bounds check would see) fails its check, is reported with the mismatch, and
// is never chosen.
TEST(Tuner, ACandidateThatComputesWrongIsCaughtAndNeverChosen) {
  testing::ScopedEnv no_family("GESTURECL_KERNEL_FAMILY", nullptr);
  testing::ScopedEnv no_tile("GESTURECL_REGISTER_TILE", nullptr);
  testing::ScratchDir dir("gesturecl_tune_kernels");
  std::string simt = kernel_source("gemm_simt.cl");
  const std::string from = "float v = alpha * acc[i][j];";
  const std::size_t at = simt.find(from);
  ASSERT_NE(at, std::string::npos) << "gemm_simt.cl's store changed; update this test";
  simt.replace(at, from.size(), "float v = alpha * acc[i][j] * 1.001f;");
  for (const std::string& file : embedded_kernel_files()) {
    std::ofstream(dir.path() / file) << (file == "gemm_simt.cl" ? simt : kernel_source(file));
  }
  testing::ScopedEnv use("GESTURECL_KERNEL_DIR", dir.path().string().c_str());
  tune::TuneOptions options;
  options.quick = true;
  options.groups = {"gemm"};
  const tune::TuneReport report = tune::run_tuner(test_context().device(), options);
  ASSERT_EQ(report.groups.size(), 1u);
  const tune::GroupResult& g = report.groups[0];
  int simt_candidates = 0;
  for (const tune::Candidate& c : g.candidates) {
    if (c.values.get("gemm.family") != "simt") {
      EXPECT_TRUE(c.pass) << c.label << ": " << c.failure;
      continue;
    }
    ++simt_candidates;
    EXPECT_FALSE(c.pass) << c.label;
    EXPECT_NE(c.failure.find(" C["), std::string::npos) << c.failure;
    EXPECT_TRUE(c.seconds.empty());
  }
  EXPECT_GE(simt_candidates, 2);
  ASSERT_GE(g.best, 0);
  EXPECT_EQ(g.candidates[size_t(g.best)].values.get("gemm.family"), "cpu");
  EXPECT_NE(tune::format_report(report).find("FAILED: "), std::string::npos);
}

TEST(Tuner, RefusesAnEnvironmentThatOverridesTheCandidatesAndAnUnknownGroup) {
  {
    testing::ScopedEnv family("GESTURECL_KERNEL_FAMILY", "cpu");
    const std::string e = error_of([] { tune::run_tuner(test_context().device(), {}); });
    EXPECT_NE(e.find("GESTURECL_KERNEL_FAMILY is set (cpu)"), std::string::npos) << e;
  }
  testing::ScopedEnv no_family("GESTURECL_KERNEL_FAMILY", nullptr);
  testing::ScopedEnv no_tile("GESTURECL_REGISTER_TILE", nullptr);
  tune::TuneOptions options;
  options.groups = {"bilstm"};
  const std::string e = error_of([&] { tune::run_tuner(test_context().device(), options); });
  EXPECT_NE(e.find("no group 'bilstm'"), std::string::npos) << e;
}

}  // namespace
}  // namespace gesturecl
