// The files of a training run (`gesturecl train CACHE -o RUN_DIR`):
//   config.toml                 the config used, resolved (the file's text, or the defaults')
//   classifier.safetensors      stage 1: the phase classifier (best validation F1), frozen after
//   pretrain.safetensors        stage 2: the generator after MSE pretraining
//   history/h_NNNN.safetensors  stage 2: the training history h0 (initial) .. hK (final), §6.1
//   phase_pretrain.safetensors  stage 3: the phase discriminator
//   motion_pretrain.safetensors stage 4: the motion discriminator
//   adversarial.safetensors     stage 5: all six networks after adversarial training
//   model.safetensors           the final model: generator + frozen classifier + normalisation
//                               (what `generate` reads); metadata stage "adversarial" or "mse_only"
//   resume.safetensors          the last periodic checkpoint of the running stage: its networks,
//                               optimizer state and counters (train_state); removed when the
//                               stage has written its result
//   metrics.jsonl               one JSON object per step: stage, step, losses, accuracies,
//                               learning rates, wall time
// Every file is written atomically (a temporary file, then a rename), so a kill at any moment
// leaves each file either as it was or complete, and a reader of a running run (eval,
// generate, inspect) sees only complete files. The writing process holds the folder's
// FolderLock (io/folder_lock.hpp, .RUN_DIR.lock beside it) exclusively: a second `train` into
// the same folder is refused naming the first.
#pragma once

#include <chrono>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "io/folder_lock.hpp"

#include <nlohmann/json.hpp>

namespace gesturecl::train {

class RunDir {
 public:
  // Creates the folder (and history/); throws naming it when that or a test write fails.
  // writer = false (the ranks other than 0 of data-parallel training): the same paths, and
  // nothing is created or written (write_text, log and truncate_log do nothing).
  explicit RunDir(const std::string& path, bool writer = true);
  bool writer() const { return writer_; }
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const;      // path/name
  std::string stage_result(const std::string& stage) const;  // path/STAGE.safetensors
  std::string history(int k) const;                     // path/history/h_NNNN.safetensors
  int history_count() const;                            // h_0000 .. consecutive ones present
  std::string resume() const { return file("resume.safetensors"); }
  // The files a stage keeps only while it runs (the classifier's best weights so far,
  // classifier_best.safetensors); its end removes them with its checkpoint.
  std::vector<std::string> scratch(const std::string& stage) const;
  std::string model() const { return file("model.safetensors"); }

  // Writes text to path/name atomically.
  void write_text(const std::string& name, const std::string& text) const;
  std::string read_text(const std::string& name) const;  // "" when absent

  // metrics.jsonl: append one object (flushed). On resume from a checkpoint taken after `step`
  // steps, lines of `stage` beyond that step (written after it, before the kill) are dropped.
  void log(const nlohmann::json& line);
  void truncate_log(const std::string& stage, long step);

 private:
  std::optional<io::FolderLock> lock_;  // the writer's, for the run's lifetime
  std::string path_;
  bool writer_;
  std::ofstream log_;
};

// A progress line at most every `every` steps: stage, step/total, the given numbers, steps/s, ETA.
class Progress {
 public:
  Progress(std::string stage, long total, long first, int every);
  bool due(long step) const;  // whether step's line is printed (every N, and the last)
  // Called once per step, after its work: seconds since the stage started in this process.
  // The first step's end is kept apart: it holds the kernels' one-time build.
  double step_seconds(long step);
  // The step's line: the numbers, the rate over the steps since the last line (the first line:
  // since the first step, whose build gets a line of its own) and the time left at that rate.
  void line(long step, const std::string& numbers);

 private:
  double seconds() const;
  std::string stage_;
  long total_, first_;
  int every_;
  std::chrono::steady_clock::time_point start_;
  double first_step_end_ = -1;  // seconds, once the first step of this process has run
  long last_line_step_ = -1;
  double last_line_seconds_ = 0;
};

}  // namespace gesturecl::train
