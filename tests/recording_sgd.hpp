// An optimizer for step tests: plain SGD (p -= lr g) applied on the host, handing each gradient
// it is given to `record` first (the step's call number, the parameter, the gradient). The
// PyTorch step comparison (tests/train_torch_test.cpp) and the data-parallel test
// (tests/mpi/data_parallel_test.cpp) both use it.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "nn/optim/optim.hpp"

namespace gesturecl::testing {

class RecordingSgd : public nn::Optimizer {
 public:
  using Record = std::function<void(int call, const nn::Param& p, const std::vector<float>& grad)>;
  RecordingSgd(std::vector<nn::Param*> params, float lr, Record record)
      : nn::Optimizer(lr), params_(std::move(params)), record_(std::move(record)) {}
  void step() override {
    for (nn::Param* p : params_) {
      const std::vector<float> g = p->grad.download();
      record_(calls_, *p, g);
      std::vector<float> v = p->value.download();
      for (size_t i = 0; i < v.size(); ++i) v[i] -= lr * g[i];
      p->value.upload(v);
    }
    ++calls_;
  }
  std::vector<nn::StateTensor> state(const std::string&) override { return {}; }

 private:
  std::vector<nn::Param*> params_;
  Record record_;
  int calls_ = 0;
};

}  // namespace gesturecl::testing
