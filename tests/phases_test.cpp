// Phase annotations (data/phases.hpp): the nine labels of Table 1 and their 6- and 4-class
// groups (§4.1), the TSV, ELAN and ANVIL readers on files in each tool's format, per-frame
// labels at 20 fps with unannotated time marked, and the refusals.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "data/phases.hpp"
#include "tests/test_files.hpp"

namespace gesturecl {
namespace {

namespace fs = std::filesystem;
using data::Phase;

class PhasesTest : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = scratch.file(name);
    std::ofstream(p) << text;
    return p;
  }
  testing::ScratchDir scratch{"gesturecl_phases"};
  const fs::path& dir = scratch.path();
};

template <typename F>
void expect_error(F&& f, const std::string& problem) {
  testing::expect_refusal<data::DataError>(f, {problem});
}

TEST(Phases, NineLabelsAndTheirClasses) {
  // (label as annotators write it, phase, 6-class, 4-class)
  const std::vector<std::tuple<std::string, Phase, int, int>> table = {
      {"Preparation", Phase::Preparation, 0, 0}, {"stroke", Phase::Stroke, 1, 1},
      {"Pre-hold", Phase::PreHold, 2, 2},        {"hold", Phase::Hold, 2, 2},
      {"Independent hold", Phase::IndependentHold, 2, 2}, {"rest_hold", Phase::RestHold, 2, 2},
      {"Partial retract", Phase::PartialRetract, 3, 3},   {"Retract", Phase::Retract, 4, 3},
      {"\xe2\x80\x98None\xe2\x80\x99", Phase::None, 5, 3}};
  for (const auto& [label, phase, six, four] : table) {
    EXPECT_EQ(data::parse_phase_label(label, "x"), phase) << label;
    EXPECT_EQ(data::phase_class(phase, 6), six) << label;
    EXPECT_EQ(data::phase_class(phase, 4), four) << label;
  }
  expect_error([] { data::parse_phase_label("wiggle", "take.tsv:4"); }, "take.tsv:4: unknown phase label 'wiggle'");
  EXPECT_THROW(data::phase_class(Phase::Hold, 5), data::DataError);
}

TEST_F(PhasesTest, TsvWithHeaderAndErrors) {
  const auto p = write("a.tsv", "start\tend\tlabel\n0.5\t1.0\tpreparation\n1.0\t2.25\tstroke\n# a comment\n\n2.25\t3\thold\n");
  const auto s = data::read_phases(p);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[1].start, 1.0);
  EXPECT_DOUBLE_EQ(s[1].end, 2.25);
  EXPECT_EQ(s[2].phase, Phase::Hold);
  EXPECT_EQ(s[2].where, p + ":6");
  const auto bad = write("b.tsv", "0.5\t1.0\tpreparation\n1.0 2.0 stroke\n");
  expect_error([&] { data::read_phases(bad); }, bad + ":2: expected 3 tab-separated fields");
  const auto nan = write("c.tsv", "0.5\tlater\tstroke\n");
  expect_error([&] { data::read_phases(nan); }, nan + ":1: end 'later' is not a number of seconds");
  expect_error([&] { data::read_phases((dir / "none.tsv").string()); }, "no such annotation file");
}

TEST_F(PhasesTest, ElanEaf) {
  const auto p = write("a.eaf", R"(<?xml version="1.0" encoding="UTF-8"?>
<ANNOTATION_DOCUMENT AUTHOR="" DATE="2019-01-01T00:00:00+00:00" FORMAT="3.0" VERSION="3.0">
  <HEADER MEDIA_FILE="" TIME_UNITS="milliseconds"/>
  <TIME_ORDER>
    <TIME_SLOT TIME_SLOT_ID="ts1" TIME_VALUE="500"/>
    <TIME_SLOT TIME_SLOT_ID="ts2" TIME_VALUE="1200"/>
    <TIME_SLOT TIME_SLOT_ID="ts3" TIME_VALUE="2000"/>
  </TIME_ORDER>
  <TIER LINGUISTIC_TYPE_REF="default" TIER_ID="words">
    <ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="a9" TIME_SLOT_REF1="ts1" TIME_SLOT_REF2="ts3">
      <ANNOTATION_VALUE>hello there</ANNOTATION_VALUE></ALIGNABLE_ANNOTATION></ANNOTATION>
  </TIER>
  <TIER LINGUISTIC_TYPE_REF="default" TIER_ID="Gesture phase">
    <ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="a1" TIME_SLOT_REF1="ts1" TIME_SLOT_REF2="ts2">
      <ANNOTATION_VALUE>Preparation</ANNOTATION_VALUE></ALIGNABLE_ANNOTATION></ANNOTATION>
    <ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="a2" TIME_SLOT_REF1="ts2" TIME_SLOT_REF2="ts3">
      <ANNOTATION_VALUE>Stroke</ANNOTATION_VALUE></ALIGNABLE_ANNOTATION></ANNOTATION>
  </TIER>
</ANNOTATION_DOCUMENT>
)");
  const auto s = data::read_phases(p);  // the tier named like "phase"
  ASSERT_EQ(s.size(), 2u);
  EXPECT_DOUBLE_EQ(s[0].start, 0.5);
  EXPECT_DOUBLE_EQ(s[0].end, 1.2);
  EXPECT_EQ(s[1].phase, Phase::Stroke);
  expect_error([&] { data::read_phases(p, "words"); }, p + ": annotation a9: unknown phase label 'hello there'");
  expect_error([&] { data::read_phases(p, "gestures"); }, "has no tier 'gestures' (it has: words, Gesture phase)");
  const auto cut = write("cut.eaf", "<ANNOTATION_DOCUMENT><TIME_ORDER>");
  expect_error([&] { data::read_phases(cut); }, cut + ": not valid XML");
}

TEST_F(PhasesTest, AnvilFile) {
  const auto p = write("a.anvil", R"(<?xml version="1.0" encoding="UTF-8"?>
<annotation>
  <head><specification src="spec.xml"/><video src="take.mov"/></head>
  <body>
    <track name="gesture.phase" type="primary">
      <el index="0" start="0.1" end="0.9"><attribute name="phase">preparation</attribute></el>
      <el index="1" start="0.9" end="1.5"><attribute name="phase">stroke</attribute></el>
      <el index="2" start="1.5" end="2.0"><attribute name="phase">rest hold</attribute></el>
    </track>
    <track name="speech.words" type="primary">
      <el index="0" start="0.0" end="1.0"><attribute name="token">so</attribute></el>
    </track>
  </body>
</annotation>
)");
  const auto s = data::read_phases(p);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[0].start, 0.1);
  EXPECT_EQ(s[2].phase, Phase::RestHold);
  expect_error([&] { data::read_phases(p, "speech.words"); }, "element 0: unknown phase label 'so'");
}

TEST(Phases, FrameLabelsAt20Fps) {
  const std::vector<data::PhaseSegment> s = {{0.10, 0.30, Phase::Preparation, "a"},
                                             {0.30, 0.50, Phase::Stroke, "b"},
                                             {0.70, 0.80, Phase::Retract, "c"}};
  // Frame centres 0.025, 0.075, ...: frames 2-5 preparation, 6-9 stroke, 14-15 retract.
  const auto six = data::frame_labels(s, 20, 20.0, 6, 1.0);
  const std::vector<int> want6 = {-1, -1, 0, 0, 0, 0, 1, 1, 1, 1, -1, -1, -1, -1, 4, 4, -1, -1, -1, -1};
  EXPECT_EQ(six, want6);
  const auto four = data::frame_labels(s, 20, 20.0, 4, 1.0);
  EXPECT_EQ(four[14], 3);  // retract -> other
  expect_error([&] { data::frame_labels({{0.5, 1.4, Phase::Hold, "take.tsv:3"}}, 20, 20.0, 6, 1.0); },
               "take.tsv:3: the segment 0.5-1.4 s is outside its take (0-1 s)");
  expect_error([&] { data::frame_labels({{0.5, 0.4, Phase::Hold, "take.tsv:2"}}, 20, 20.0, 6, 1.0); },
               "take.tsv:2: the segment ends");
  expect_error([&] { data::frame_labels({{0.0, 0.5, Phase::Hold, "x:1"}, {0.3, 0.6, Phase::Stroke, "x:2"}}, 20, 20.0, 6, 1.0); },
               "x:2: overlaps x:1 by 0.2");
  // A touch of overlap (within one frame) is tolerated; the later segment wins.
  const auto t = data::frame_labels({{0.0, 0.52, Phase::Hold, "x:1"}, {0.5, 0.6, Phase::Stroke, "x:2"}}, 20, 20.0, 6, 1.0);
  EXPECT_EQ(t[10], 1);
}

}  // namespace
}  // namespace gesturecl
