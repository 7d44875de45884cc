// Minibatch discrimination (Salimans et al. 2016; paper eq. 2) over a batch of N samples of A
// features (kernels/minibatch.cl + gemm.cl):
//   M = x W, W (A, K*C) viewed as K kernels of C dimensions;
//   o[i,k] = sum_{j != i} exp(-||M[i,k,:] - M[j,k,:]||_1);
//   out (N, A + K) = concat(x, o).
// The parameter is "<prefix>.weight" of shape (A, K, C).
// With replicas (data-parallel training, nn/replicas.hpp) each replica holds N of the global
// batch's samples and o[i,k] sums over every sample j of the global batch: the replicas' M rows
// are gathered (and, backward, their g = dL/do), so eq. 2 compares within the same batch as one
// process does, not within a replica's share.
#pragma once

#include "nn/ops/gemm.hpp"
#include "nn/layers/param.hpp"
#include "nn/replicas.hpp"
#include "nn/ops/tensor_ops.hpp"

namespace gesturecl::nn {

class MinibatchDiscrimination {
 public:
  MinibatchDiscrimination(Context& ctx, const std::string& prefix, int in_features, int kernels,
                          int dims);
  int in_features() const { return A_; }
  int out_features() const { return A_ + K_; }
  std::vector<Param*> params() { return {&weight}; }
  // Compare with every replica's samples (null: this process's batch alone).
  void set_replicas(Replicas* r) { replicas_ = r; }

  // x (N, A) -> out (N, A + K). Keeps a reference to x for backward. groups G: the N rows are
  // G groups of N / G consecutive rows, and a sample is compared with its own group alone (with
  // replicas, with its group in every replica's rows); N must be a multiple of G.
  void forward(const Buffer<float>& x, int N, Buffer<float>& out, int groups = 1);
  // dout (N, A + K) -> weight.grad += ..., dx (N, A) written (or added to).
  void backward(const Buffer<float>& dout, Buffer<float>* dx, bool accumulate_dx = false);

  Param weight;
  // Each pair's distance and exp once, sixteen kernels a work-item (minibatch_*_pairs: the same
  // bits) on the CPU family's devices, where one process compares groups of at most
  // kMaxPairGroup rows and a kernel has at most kMaxPairDims dimensions (a work-item holds its
  // group's values, up to 64 KB, in private memory, which a GPU's lanes do not have: there the
  // row kernels' many work-items stay); false forces the row kernels (tests).
  bool pairs = true;
  static constexpr int kMaxPairGroup = 64;  // MBD_PAIR_MAX_GROUP in minibatch.cl
  static constexpr int kMaxPairDims = 8;    // MBD_PAIR_MAX_DIMS

 private:
  bool use_pairs(int S) const {
    return pairs && !distributed(replicas_) && S <= kMaxPairGroup && C_ <= kMaxPairDims &&
           ctx_.kernel_family() == Context::KernelFamily::Cpu;
  }
  Context& ctx_;
  Gemm gemm_;
  TensorOps ops_;
  Kernel forward_, backward_, forward_pairs_, backward_pairs_;
  int A_, K_, C_;
  int N_ = 0, G_ = 1;
  const Buffer<float>* x_ = nullptr;
  Buffer<float> m_, dm_;          // (N, K*C)
  Buffer<float> dm_t_, dx_t_, dx_tmp_;  // dm^T (K*C, N), dx^T (A, N), dx (N, A) when accumulating
  Replicas* replicas_ = nullptr;
  Buffer<float> m_all_, g_, g_all_;  // with replicas: every replica's M rows, this one's g, all g
};

}  // namespace gesturecl::nn
