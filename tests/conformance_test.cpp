// `gesturecl conformance` (conformance/conformance.hpp): every family passes on the test
// device; a broken kernel is caught and reported with its shape, tensor and element; the JSON
// report has its fields.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "backend/kernel_source.hpp"
#include "conformance/conformance.hpp"
#include "tests/scoped_env.hpp"
#include "tests/test_context.hpp"

namespace gesturecl {
namespace {

using testing::ScopedEnv;
using testing::test_context;

TEST(Conformance, EveryFamilyPassesOnTheTestDeviceInQuickMode) {
  std::ostringstream progress;
  const conformance::Report report = conformance::run(test_context(), true, nullptr, &progress);
  ASSERT_EQ(report.families.size(), conformance::family_names().size());
  EXPECT_EQ(report.families.size(), 12u);
  for (const auto& f : report.families) {
    EXPECT_TRUE(f.pass) << f.family << ": " << f.first_failure;
    EXPECT_GT(f.checks, 0) << f.family;
    EXPECT_LE(f.worst_ratio, 1.0) << f.family;
    EXPECT_GE(f.seconds, 0.0) << f.family;
  }
  EXPECT_TRUE(report.pass());
  EXPECT_NE(progress.str().find("conformance: gru ... pass"), std::string::npos) << progress.str();
  EXPECT_NE(conformance::format_report(report).find("all 12 families pass"), std::string::npos);
}

// A softmax kernel that forgets to normalise: the report names the family, the shape, the
// tensor and its first wrong element; the families not asked for do not run.
TEST(Conformance, ABrokenKernelFailsItsFamilyAndTheFirstMismatchIsNamed) {
  char dir_template[] = "/tmp/gesturecl_conformance_XXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template;
  for (const std::string file : {"softmax.cl"}) {
    std::string source = kernel_source(file);
    const std::string from = "1.0f / s;";
    const size_t at = source.find(from);
    ASSERT_NE(at, std::string::npos) << "softmax.cl changed: update this mutation";
    source.replace(at, from.size(), "1.0f / (s + s);");  // every probability halved
    std::ofstream(dir + "/" + file) << source;
  }
  conformance::Report report;
  {
    ScopedEnv kernels("GESTURECL_KERNEL_DIR", dir.c_str());
    Context ctx(test_context().device());  // a fresh program cache
    report = conformance::run(ctx, true, nullptr, nullptr, {"softmax"});
  }
  std::remove((dir + "/softmax.cl").c_str());
  std::remove(dir.c_str());
  ASSERT_EQ(report.families.size(), 1u);
  const conformance::FamilyResult& f = report.families[0];
  EXPECT_EQ(f.family, "softmax");
  EXPECT_FALSE(f.pass);
  EXPECT_FALSE(report.pass());
  EXPECT_GT(f.failed, 0);
  EXPECT_GT(f.worst_ratio, 1.0);
  // "rows1_C1 y[0]: got 0.5, expected 1 (...)"
  EXPECT_NE(f.first_failure.find("rows1_C1 y[0]: got 0.5, expected 1"), std::string::npos) << f.first_failure;
  const std::string table = conformance::format_report(report);
  EXPECT_NE(table.find("FAIL"), std::string::npos) << table;
  EXPECT_NE(table.find("first mismatch: rows1_C1 y[0]"), std::string::npos) << table;

  const nlohmann::json j = nlohmann::json::parse(conformance::report_json(report));
  EXPECT_EQ(j["pass"], false);
  EXPECT_EQ(j["quick"], true);
  EXPECT_EQ(j["device"], test_context().device().label());
  ASSERT_EQ(j["families"].size(), 1u);
  for (const char* key : {"family", "pass", "checks", "failed", "worst_error_over_tolerance", "worst_at",
                          "first_failure", "seconds"}) {
    EXPECT_TRUE(j["families"][0].contains(key)) << key;
  }
  EXPECT_FALSE(j["families"][0].contains("peer_seconds"));  // no peer was given
}

TEST(Conformance, AnUnknownFamilyIsRefusedWithTheList) {
  try {
    conformance::run(test_context(), true, nullptr, nullptr, {"convolution"});
    FAIL() << "an unknown family should be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'convolution'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("minibatch"), std::string::npos) << e.what();
  }
}

// With a peer (here the same device in a second context), each family gets the peer's time.
TEST(Conformance, APeerDeviceGetsTheSameWorkTimed) {
  Context peer(test_context().device());
  const conformance::Report report = conformance::run(test_context(), true, &peer, nullptr, {"reductions"});
  ASSERT_EQ(report.families.size(), 1u);
  EXPECT_GT(report.families[0].peer_seconds, 0.0);
  EXPECT_FALSE(report.peer_device.empty());
  const nlohmann::json j = nlohmann::json::parse(conformance::report_json(report));
  EXPECT_TRUE(j["families"][0].contains("speed_vs_peer"));
}

}  // namespace
}  // namespace gesturecl
