#include "train/run_dir.hpp"

#include "io/atomic_file.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace gesturecl::train {

namespace fs = std::filesystem;

RunDir::RunDir(const std::string& path, bool writer) : path_(path), writer_(writer) {
  if (path.empty()) throw std::runtime_error("the run folder is empty ('')");
  if (!writer_) return;
  lock_.emplace(path, io::FolderLock::Mode::Exclusive, "gesturecl train");
  std::error_code ec;
  fs::create_directories(fs::path(path) / "history", ec);
  if (ec) throw std::runtime_error(path + ": cannot create the run folder (" + ec.message() + ")");
  const std::string probe = file(".write_test");
  {
    std::ofstream out(probe);
    if (!out || !(out << "ok") || !out.flush()) throw std::runtime_error(path + ": the run folder is not writable");
  }
  fs::remove(probe, ec);
  log_.open(file("metrics.jsonl"), std::ios::app);
  if (!log_) throw std::runtime_error(file("metrics.jsonl") + ": cannot open the metrics log");
}

std::string RunDir::file(const std::string& name) const { return (fs::path(path_) / name).string(); }

std::string RunDir::stage_result(const std::string& stage) const { return file(stage + ".safetensors"); }

std::vector<std::string> RunDir::scratch(const std::string& stage) const {
  if (stage == "classifier") return {file("classifier_best.safetensors")};
  return {};
}

std::string RunDir::history(int k) const {
  char name[64];
  std::snprintf(name, sizeof name, "history/h_%04d.safetensors", k);
  return file(name);
}

int RunDir::history_count() const {
  int k = 0;
  while (fs::exists(history(k))) ++k;
  return k;
}

void RunDir::write_text(const std::string& name, const std::string& text) const {
  if (!writer_) return;
  io::write_file_atomic(file(name), text);
}

std::string RunDir::read_text(const std::string& name) const {
  std::error_code ec;
  if (!std::filesystem::exists(file(name), ec)) return "";
  return io::read_small_file(file(name), "a run folder's " + name, 1u << 30);
}

void RunDir::log(const nlohmann::json& line) {
  if (!writer_) return;
  log_ << line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  log_.flush();
  if (!log_) throw std::runtime_error(file("metrics.jsonl") + ": cannot append (disk full?)");
}

void RunDir::truncate_log(const std::string& stage, long step) {
  if (!writer_) return;
  log_.close();
  std::vector<std::string> keep;
  {
    std::ifstream in(file("metrics.jsonl"));
    for (std::string l; std::getline(in, l);) {
      try {
        const auto j = nlohmann::json::parse(l);
        if (j.value("stage", "") == stage && j.value("step", -1L) > step) continue;
      } catch (const std::exception&) {
        continue;  // a line torn by a kill
      }
      keep.push_back(l);
    }
  }
  std::string text;
  for (const std::string& l : keep) text += l + "\n";
  write_text("metrics.jsonl", text);
  log_.open(file("metrics.jsonl"), std::ios::app);
}

Progress::Progress(std::string stage, long total, long first, int every)
    : stage_(std::move(stage)), total_(total), first_(first), every_(every), start_(std::chrono::steady_clock::now()) {}

bool Progress::due(long step) const { return (step + 1) % every_ == 0 || step + 1 == total_; }

double Progress::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double Progress::step_seconds(long step) {
  const double s = seconds();
  if (step == first_) first_step_end_ = s;
  return s;
}

namespace {
// "42 s", "3 min 20 s", "1 h 05 min": a time as a person reads it.
std::string duration_text(double s) {
  char text[48];
  if (s < 90) {
    std::snprintf(text, sizeof text, "%.0f s", s);
  } else if (s < 3600) {
    std::snprintf(text, sizeof text, "%d min %02d s", int(s) / 60, int(s) % 60);
  } else {
    std::snprintf(text, sizeof text, "%d h %02d min", int(s) / 3600, int(s) % 3600 / 60);
  }
  return text;
}
}  // namespace

void Progress::line(long step, const std::string& numbers) {
  const double now = seconds();
  long steps = 0;
  double span = 0;
  if (last_line_step_ < 0) {
    // The first line of this process: the rate leaves out the first step, which built the
    // kernels (PoCL compiles a kernel at its first launch); that time gets its own line.
    const double first = first_step_end_ >= 0 ? first_step_end_ : 0;
    steps = step - first_;
    span = now - first;
    const double rest = steps > 0 ? span / double(steps) : 0;
    if (first > 1.0 && first > 5 * rest) {
      std::cout << "[" << stage_ << "] the first step took " << duration_text(first)
                << ": building the kernels, once per process (later steps reuse them)" << std::endl;
    }
    if (steps <= 0) {  // a line at the first step itself
      steps = 1;
      span = now;
    }
  } else {
    steps = step - last_line_step_;
    span = now - last_line_seconds_;
  }
  last_line_step_ = step;
  last_line_seconds_ = now;
  const double rate = double(steps) / std::max(span, 1e-9);
  const double eta = double(total_ - step - 1) / std::max(rate, 1e-9);
  char head[160];
  std::snprintf(head, sizeof head, "[%s] step %ld/%ld  ", stage_.c_str(), step + 1, total_);
  char tail[96];
  std::snprintf(tail, sizeof tail, "  %.*f steps/s  ETA %s", rate < 10 ? 2 : 1, rate, duration_text(eta).c_str());
  std::cout << head << numbers << tail << std::endl;
}

}  // namespace gesturecl::train
