// A trainable parameter: its PyTorch-style name, its shape, its value and its gradient, both on
// the device. Layer conventions (every layer in nn/layers/ follows them):
//   - backward() ACCUMULATES parameter gradients (grad += ...), so gradients of several
//     backward passes add up until the optimizer zeroes them;
//   - backward() leaves the gradient of a frozen parameter (Param::frozen) untouched and skips
//     the work that only it needed (the weight-gradient products), as PyTorch does for a tensor
//     with requires_grad false: a network that only passes gradients through (the
//     discriminators and the phase classifier in the generator's step) costs its dx alone;
//   - backward() OVERWRITES activation gradients (dx = ...) unless its accumulate flag says +=;
//   - shapes use one glossary: B batch, T time steps, I input features, H hidden units,
//     G gates, C classes; sequences are time-major, (T, B, F) row-major.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>
#include <utility>

#include "backend/buffer.hpp"

namespace gesturecl::nn {

struct Param {
  Param(Context& ctx, std::string name_, std::vector<int> shape_)
      : name(std::move(name_)), shape(std::move(shape_)), value(ctx, count()), grad(ctx, count()) {
  }
  std::string name;            // "gru.weight_ih_l0"
  std::vector<int> shape;      // PyTorch layout, e.g. (3H, I)
  Buffer<float> value;
  Buffer<float> grad;
  bool frozen = false;         // backward() leaves grad alone (see the conventions above)
  std::size_t count() const {
    std::size_t n = 1;
    for (int d : shape) n *= static_cast<std::size_t>(d);
    return n;
  }
};

// A tensor a checkpoint keeps that the optimizer does not train (batch-norm running statistics).
struct StateTensor {
  std::string name;
  std::vector<int> shape;
  Buffer<float>* buffer;
};

// Freezes params for its lifetime (Param::frozen), then gives each its previous state back.
class FrozenParams {
 public:
  explicit FrozenParams(std::vector<Param*> params) : params_(std::move(params)) {
    for (Param* p : params_) {
      was_.push_back(p->frozen);
      p->frozen = true;
    }
  }
  ~FrozenParams() {
    for (std::size_t i = 0; i < params_.size(); ++i) params_[i]->frozen = was_[i];
  }
  FrozenParams(const FrozenParams&) = delete;
  FrozenParams& operator=(const FrozenParams&) = delete;

 private:
  std::vector<Param*> params_;
  std::vector<bool> was_;
};

// A record of what a layer's derived copy of a weight holds (a transpose, gate blocks, panels:
// the layouts its kernels read) and the weight's Buffer::version it was made from, so that the
// layer lays the weight out again only after the weight was written: the frozen classifier's
// weights never change in adversarial training, and a discriminator's change once per update,
// not once per call. The derived buffer must not be reallocated while the record says it is
// current (forget() after reallocating it). WeightLayout::enabled = false remakes every layout
// at every call, as before this record existed (the tests compare the two bit for bit).
class WeightLayout {
 public:
  static inline bool enabled = true;
  // Whether the derived buffer must be made from w in layout `kind` now; when it must, the
  // record says from here on that it holds that layout of w's current version.
  bool remake(const Buffer<float>& w, int kind) {
    if (enabled && version_ == w.version() && kind_ == kind) return false;
    version_ = w.version();
    kind_ = kind;
    return true;
  }
  void forget() { kind_ = -1; }

 private:
  std::uint64_t version_ = 0;
  int kind_ = -1;
};

// Appends a layer's parameters to a network's list.
inline void append(std::vector<Param*>& all, const std::vector<Param*>& more) {
  all.insert(all.end(), more.begin(), more.end());
}

// Grows a workspace buffer to at least n elements (contents are not kept; a new buffer is zeroed).
inline void ensure_size(Context& ctx, Buffer<float>& buffer, std::size_t n) {
  if (buffer.size() < n) buffer = Buffer<float>(ctx, n);
}

}  // namespace gesturecl::nn
