// Classification scores of the phase classifier (paper §4.3, Tables 2 and 3): a confusion
// matrix over frames, per-class F1 and the support-weighted F1 the paper reports ("overall
// weighted F-score"), and the §6.1 history rule of the phase-discriminator pretraining.
#pragma once

#include <string>
#include <vector>

namespace gesturecl::train {

class Confusion {
 public:
  explicit Confusion(int classes) : C_(classes), counts_(size_t(classes) * classes, 0) {}
  // One frame: predicted class, true label (< 0: unannotated, ignored).
  void add(int predicted, int label);
  int classes() const { return C_; }
  long support(int c) const;  // frames whose true label is c
  long total() const;
  double f1(int c) const;     // 0 when the class is neither predicted nor present
  double weighted_f1() const; // sum_c support_c * f1_c / total
  double accuracy() const;

 private:
  int C_;
  std::vector<long> counts_;  // [label * C + predicted]
};

// Table 2's rows for 4 or 6 classes, with the paper's figures beside ours.
std::string f1_table(const Confusion& c);

// §6.1: the generator is upgraded to the next training-history snapshot when the phase
// discriminator's accuracy is >= threshold for `streak` batches in a row; the stage is done when
// the last snapshot has passed the same test.
class HistoryRule {
 public:
  HistoryRule(int snapshots, double threshold, int streak)
      : snapshots_(snapshots), threshold_(threshold), need_(streak) {}
  // Returns true when this batch's accuracy triggers an upgrade (or completion).
  bool update(double accuracy);
  int index() const { return index_; }  // the snapshot in use
  int streak() const { return streak_; }
  bool done() const { return done_; }
  void restore(int index, int streak, bool done) { index_ = index; streak_ = streak; done_ = done; }

 private:
  int snapshots_;
  double threshold_;
  int need_;
  int index_ = 0, streak_ = 0;
  bool done_ = false;
};

}  // namespace gesturecl::train
