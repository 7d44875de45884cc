#include "data/phases.hpp"
#include "io/text.hpp"

#include <pugixml.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace gesturecl::data {

namespace {

std::string normalise(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == ' ' || c == '-' || c == '_' || c == '\'' || c == '"' || c == '\t' || c == '\r') continue;
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  // Typographic quotes (UTF-8 ‘ ’ “ ”) around 'none'.
  for (const char* q : {"\xe2\x80\x98", "\xe2\x80\x99", "\xe2\x80\x9c", "\xe2\x80\x9d"}) {
    for (size_t p; (p = out.find(q)) != std::string::npos;) out.erase(p, 3);
  }
  return out;
}

double parse_seconds(const std::string& text, const std::string& where, const char* what) {
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
    return v;
  } catch (const std::exception&) {
    throw DataError(where + ": " + what + " '" + text + "' is not a number of seconds");
  }
}

std::vector<PhaseSegment> read_tsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DataError(path + ": cannot open the annotation file");
  std::vector<PhaseSegment> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, '\t');) f.push_back(cell);
    const std::string where = path + ":" + std::to_string(n);
    if (n == 1 && !f.empty() && normalise(f[0]) == "start") continue;  // a header line
    if (f.size() != 3) throw DataError(where + ": expected 3 tab-separated fields (start, end, label), found " + std::to_string(f.size()));
    out.push_back({parse_seconds(f[0], where, "start"), parse_seconds(f[1], where, "end"),
                   parse_phase_label(f[2], where), where});
  }
  return out;
}

pugi::xml_document load_xml(const std::string& path) {
  pugi::xml_document doc;
  const pugi::xml_parse_result r = doc.load_file(path.c_str());
  if (!r) {
    throw DataError(path + ": not valid XML at byte " + std::to_string(r.offset) + ": " + r.description());
  }
  return doc;
}

// Picks the tier/track by name: the requested one, else the only one, else the one named like
// "phase".
template <typename Node>
Node pick(const std::vector<std::pair<std::string, Node>>& all, const std::string& want,
          const std::string& path, const char* kind) {
  std::string names;
  for (const auto& [n, node] : all) names += (names.empty() ? "" : ", ") + n;
  if (all.empty()) throw DataError(path + ": has no " + kind);
  if (!want.empty()) {
    for (const auto& [n, node] : all)
      if (n == want) return node;
    throw DataError(path + ": has no " + kind + " '" + want + "' (it has: " + names + ")");
  }
  if (all.size() == 1) return all[0].second;
  Node found;
  int count = 0;
  for (const auto& [n, node] : all) {
    if (normalise(n).find("phase") != std::string::npos) {
      found = node;
      ++count;
    }
  }
  if (count == 1) return found;
  throw DataError(path + ": more than one " + kind + " (" + names + "); say which one holds the phases");
}

std::vector<PhaseSegment> read_eaf(const std::string& path, const std::string& tier) {
  const pugi::xml_document doc = load_xml(path);
  const pugi::xml_node root = doc.child("ANNOTATION_DOCUMENT");
  if (!root) throw DataError(path + ": not an ELAN file (no ANNOTATION_DOCUMENT)");
  std::map<std::string, double> slots;
  for (pugi::xml_node s : root.child("TIME_ORDER").children("TIME_SLOT")) {
    const pugi::xml_attribute v = s.attribute("TIME_VALUE");
    if (!v) continue;  // an unaligned slot; an annotation that uses it is refused below
    // ELAN's schema: TIME_VALUE is a whole number of milliseconds (xsd:unsignedInt). "1.5" or
    // "12ms" would read as 1 or 12 (pugixml's as_double stops at the first bad character).
    const std::string text = v.value();
    if (text.empty() || text.size() > 12 || text.find_first_not_of("0123456789") != std::string::npos) {
      throw DataError(path + ": time slot '" + std::string(s.attribute("TIME_SLOT_ID").value()) + "': TIME_VALUE '" +
                      text + "' is not a whole number of milliseconds");
    }
    slots[s.attribute("TIME_SLOT_ID").value()] = std::stod(text) / 1000.0;
  }
  std::vector<std::pair<std::string, pugi::xml_node>> tiers;
  for (pugi::xml_node t : root.children("TIER")) tiers.emplace_back(t.attribute("TIER_ID").value(), t);
  const pugi::xml_node t = pick(tiers, tier, path, "tier");
  std::vector<PhaseSegment> out;
  for (pugi::xml_node a : t.children("ANNOTATION")) {
    const pugi::xml_node al = a.child("ALIGNABLE_ANNOTATION");
    if (!al) continue;
    const std::string where = path + ": annotation " + al.attribute("ANNOTATION_ID").value();
    const auto slot = [&](const char* ref) {
      auto it = slots.find(al.attribute(ref).value());
      if (it == slots.end()) throw DataError(where + ": time slot '" + al.attribute(ref).value() + "' has no time");
      return it->second;
    };
    out.push_back({slot("TIME_SLOT_REF1"), slot("TIME_SLOT_REF2"),
                   parse_phase_label(al.child_value("ANNOTATION_VALUE"), where), where});
  }
  return out;
}

std::vector<PhaseSegment> read_anvil(const std::string& path, const std::string& tier) {
  const pugi::xml_document doc = load_xml(path);
  const pugi::xml_node body = doc.child("annotation").child("body");
  if (!body) throw DataError(path + ": not an ANVIL file (no annotation/body)");
  std::vector<std::pair<std::string, pugi::xml_node>> tracks;
  for (pugi::xml_node t : body.children("track")) tracks.emplace_back(t.attribute("name").value(), t);
  const pugi::xml_node t = pick(tracks, tier, path, "track");
  std::vector<PhaseSegment> out;
  for (pugi::xml_node el : t.children("el")) {
    const std::string where = path + ": track '" + std::string(t.attribute("name").value()) + "' element " +
                              el.attribute("index").value();
    // The label is an attribute element: the one named phase / type / label, else the first.
    std::string label;
    for (pugi::xml_node a : el.children("attribute")) {
      const std::string n = normalise(a.attribute("name").value());
      if (label.empty() || n == "phase" || n == "type" || n == "label") label = a.child_value();
      if (n == "phase") break;
    }
    if (label.empty()) throw DataError(where + ": has no label attribute");
    out.push_back({parse_seconds(el.attribute("start").value(), where, "start"),
                   parse_seconds(el.attribute("end").value(), where, "end"), parse_phase_label(label, where), where});
  }
  return out;
}

}  // namespace

Phase parse_phase_label(const std::string& label, const std::string& where) {
  static const std::map<std::string, Phase> names = {
      {"preparation", Phase::Preparation}, {"prep", Phase::Preparation}, {"stroke", Phase::Stroke},
      {"prehold", Phase::PreHold}, {"hold", Phase::Hold}, {"posthold", Phase::Hold},
      {"independenthold", Phase::IndependentHold}, {"resthold", Phase::RestHold},
      {"partialretract", Phase::PartialRetract}, {"partialretraction", Phase::PartialRetract},
      {"retract", Phase::Retract}, {"retraction", Phase::Retract}, {"none", Phase::None}};
  auto it = names.find(normalise(label));
  if (it == names.end()) {
    throw DataError(where + ": unknown phase label '" + label +
                    "' (known: preparation, stroke, pre-hold, hold, independent hold, rest hold, "
                    "partial retract, retract, none)");
  }
  return it->second;
}

const char* phase_name(Phase p) {
  static const char* names[] = {"preparation", "stroke", "pre-hold", "hold", "independent hold",
                                "rest hold", "partial retract", "retract", "none"};
  return names[static_cast<int>(p)];
}

int phase_class(Phase p, int classes) {
  static const int six[] = {0, 1, 2, 2, 2, 2, 3, 4, 5};
  static const int four[] = {0, 1, 2, 2, 2, 2, 3, 3, 3};
  if (classes == 6) return six[static_cast<int>(p)];
  if (classes == 4) return four[static_cast<int>(p)];
  throw DataError("phase classes must be 4 or 6, got " + std::to_string(classes));
}

std::vector<PhaseSegment> read_phases(const std::string& path, const std::string& tier) {
  if (!std::filesystem::exists(path)) throw DataError(path + ": no such annotation file");
  if (!std::filesystem::is_regular_file(path)) throw DataError(path + ": not a regular file");
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".anvil") return read_anvil(path, tier);
  if (ext == ".eaf") return read_eaf(path, tier);
  return read_tsv(path);
}

std::vector<int> frame_labels(const std::vector<PhaseSegment>& segments, int frames, double fps,
                              int classes, double seconds) {
  const double frame = 1.0 / fps;
  std::vector<PhaseSegment> sorted = segments;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.start < b.start; });
  for (size_t i = 0; i < sorted.size(); ++i) {
    const PhaseSegment& s = sorted[i];
    if (!(s.end > s.start)) {
      throw DataError(s.where + ": the segment ends (" + io::number(s.end) + " s) before it starts (" +
                      io::number(s.start) + " s)");
    }
    if (s.start < -frame || s.end > seconds + frame) {
      throw DataError(s.where + ": the segment " + io::number(s.start) + "-" + io::number(s.end) +
                      " s is outside its take (0-" + io::number(seconds) + " s)");
    }
    if (i > 0 && sorted[i - 1].end - s.start > frame) {
      throw DataError(s.where + ": overlaps " + sorted[i - 1].where + " by " +
                      io::number(sorted[i - 1].end - s.start) + " s");
    }
  }
  std::vector<int> labels(size_t(frames), kUnannotated);
  for (const PhaseSegment& s : sorted) {  // later segments win the short overlaps
    const int c = phase_class(s.phase, classes);
    const int first = std::max(0, static_cast<int>(std::ceil(s.start * fps - 0.5)));
    for (int i = first; i < frames && (i + 0.5) * frame < s.end; ++i) {
      if ((i + 0.5) * frame >= s.start) labels[size_t(i)] = c;
    }
  }
  return labels;
}

}  // namespace gesturecl::data
