// A process-wide record of calls of one kind while a CallLog<Call> lives (one log of a kind at
// a time): the layers call CallLog<Call>::record, which does nothing when no log is live. The
// benchmarks use it to find the shapes a training step runs (GemmCallLog in nn/ops/gemm.hpp,
// RecurrentCallLog in nn/layers/recurrent.hpp) and time a peer library on the same shapes.
#pragma once

#include <vector>

#include "backend/error.hpp"

namespace gesturecl {

template <typename Call>
class CallLog {
 public:
  CallLog() {
    if (live_ != nullptr) throw BackendError("a call log of this kind is already recording");
    live_ = this;
  }
  ~CallLog() { live_ = nullptr; }
  CallLog(const CallLog&) = delete;
  CallLog& operator=(const CallLog&) = delete;

  std::vector<Call> calls;

  // Adds the call to the live log, if there is one.
  static void record(const Call& call) {
    if (live_ != nullptr) live_->calls.push_back(call);
  }

 private:
  static inline CallLog* live_ = nullptr;
};

}  // namespace gesturecl
