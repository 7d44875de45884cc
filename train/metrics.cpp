#include "train/metrics.hpp"

#include <cstdio>

namespace gesturecl::train {

void Confusion::add(int predicted, int label) {
  if (label < 0 || label >= C_ || predicted < 0 || predicted >= C_) return;
  ++counts_[size_t(label) * C_ + predicted];
}

long Confusion::support(int c) const {
  long n = 0;
  for (int p = 0; p < C_; ++p) n += counts_[size_t(c) * C_ + p];
  return n;
}

long Confusion::total() const {
  long n = 0;
  for (long v : counts_) n += v;
  return n;
}

double Confusion::f1(int c) const {
  const long tp = counts_[size_t(c) * C_ + c];
  long predicted = 0;
  for (int l = 0; l < C_; ++l) predicted += counts_[size_t(l) * C_ + c];
  const long actual = support(c);
  if (predicted + actual == 0) return 0.0;
  return 2.0 * double(tp) / double(predicted + actual);
}

double Confusion::weighted_f1() const {
  const long n = total();
  if (n == 0) return 0.0;
  double s = 0;
  for (int c = 0; c < C_; ++c) s += double(support(c)) * f1(c);
  return s / double(n);
}

double Confusion::accuracy() const {
  const long n = total();
  if (n == 0) return 0.0;
  long tp = 0;
  for (int c = 0; c < C_; ++c) tp += counts_[size_t(c) * C_ + c];
  return double(tp) / double(n);
}

std::string f1_table(const Confusion& c) {
  // data/phases.hpp's class orders: 6 classes preparation, stroke, hold, partial retract,
  // retract, none; 4 classes preparation, stroke, hold, other. The paper's Table 2 beside.
  const bool six = c.classes() == 6;
  const std::vector<std::string> names = six ? std::vector<std::string>{"Preparation", "Stroke", "Hold",
                                                                        "Partial retract", "Retract", "'None'"}
                                             : std::vector<std::string>{"Preparation", "Stroke", "Hold", "'Other'"};
  const std::vector<double> paper = six ? std::vector<double>{0.65, 0.79, 0.81, 0.47, 0.73, 0.75}
                                        : std::vector<double>{0.64, 0.79, 0.83, 0.64};
  std::string out;
  char line[160];
  std::snprintf(line, sizeof line, "  %-16s %8s %8s %10s\n", "Gesture phase", "F1", "paper", "support");
  out += line;
  for (int k = 0; k < c.classes(); ++k) {
    std::snprintf(line, sizeof line, "  %-16s %8.2f %8.2f %10ld\n", names[size_t(k)].c_str(), c.f1(k), paper[size_t(k)],
                  c.support(k));
    out += line;
  }
  std::snprintf(line, sizeof line, "  %-16s %8.2f %8.2f %10ld\n", "Overall", c.weighted_f1(), 0.76, c.total());
  out += line;
  return out;
}

bool HistoryRule::update(double accuracy) {
  if (done_) return false;
  streak_ = accuracy >= threshold_ ? streak_ + 1 : 0;
  if (streak_ < need_) return false;
  streak_ = 0;
  if (index_ + 1 >= snapshots_) {
    done_ = true;
  } else {
    ++index_;
  }
  return true;
}

}  // namespace gesturecl::train
