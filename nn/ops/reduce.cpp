#include "nn/ops/reduce.hpp"

#include "nn/layers/param.hpp"

namespace gesturecl::nn {

Reduce::Reduce(Context& ctx)
    : ctx_(ctx),
      partial_(ctx, {"reduce.cl"}, "reduce_partial"),
      final_(ctx, {"reduce.cl"}, "reduce_final"),
      accuracy_(ctx, {"reduce.cl"}, "binary_accuracy_terms"),
      partials_(ctx, kMaxChunks),
      terms_(ctx, 1) {}

int Reduce::chunks(int n) {
  const int chunk = (n + kMaxChunks - 1) / kMaxChunks;
  return (n + chunk - 1) / chunk;
}

void Reduce::sum(Buffer<float>& out, int slot, const Buffer<float>& in, int n, float scale,
                 const Buffer<float>* divisor, bool accumulate, bool square) {
  if (n <= 0) throw BackendError("Reduce::sum of no values");
  const int chunk = (n + kMaxChunks - 1) / kMaxChunks, P = chunks(n);
  partial_.args(partials_, in, n, chunk, P, square ? 1 : 0).launch(P, 64);
  final_.args(out, slot, partials_, P, scale, divisor, accumulate ? 1 : 0).launch(1, 1);
}

void Reduce::binary_accuracy(Buffer<float>& out, int slot, const Buffer<float>& logits, int n,
                             float target) {
  ensure_size(ctx_, terms_, size_t(n));
  accuracy_.args(terms_, logits, target, n).launch(n, 64);
  sum(out, slot, terms_, n, 1.0f / static_cast<float>(n));
}

}  // namespace gesturecl::nn
