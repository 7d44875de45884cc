// The layout and reduction helpers of kernels/tensor.cl at the shape of an LSTM's gate gradient
// in a paper-size training step (T = 100, B = 32, 4H = 1024: 3200 x 1024 floats): the
// transpose of a TN product's strided operand and the bias column sums. Both are memory
// traffic: GB/s counts the bytes read and written (transpose 8, sum_rows 4 per element), to
// set beside smoke_axpy's bandwidth.
#include <vector>

#include "bench/bench_util.hpp"
#include "nn/ops/tensor_ops.hpp"

namespace gesturecl::bench {

namespace {
constexpr int kRows = 3200, kCols = 1024;

void transpose_case(benchmark::State& state) {
  Context& ctx = bench_context();
  Buffer<float> in(ctx, std::vector<float>(size_t(kRows) * kCols, 1.0f)), out(ctx, size_t(kRows) * kCols);
  nn::TensorOps ops(ctx);
  run_device_case(state, 8.0 * kRows * kCols, [&] { ops.transpose(out, in, kRows, kCols); }, nullptr, "GB/s");
}

// The same transpose over eight inputs and outputs in turn (208 MB in all), so that each call
// starts from memory rather than from the cache the previous call left: in a training step the
// gate gradient arrives from the backward loop, not from a transpose of itself.
void transpose_cold_case(benchmark::State& state) {
  Context& ctx = bench_context();
  constexpr int kCopies = 8;
  std::vector<Buffer<float>> in, out;
  for (int i = 0; i < kCopies; ++i) {
    in.emplace_back(ctx, std::vector<float>(size_t(kRows) * kCols, 1.0f));
    out.emplace_back(ctx, std::vector<float>(size_t(kRows) * kCols, 0.0f));
  }
  nn::TensorOps ops(ctx);
  int i = 0;
  run_device_case(state, 8.0 * kRows * kCols, [&] {
    ops.transpose(out[i], in[i], kRows, kCols);
    i = (i + 1) % kCopies;
  }, nullptr, "GB/s");
}

void sum_rows_case(benchmark::State& state) {
  Context& ctx = bench_context();
  Buffer<float> in(ctx, std::vector<float>(size_t(kRows) * kCols, 1.0f)), out(ctx, size_t(kCols));
  nn::TensorOps ops(ctx);
  run_device_case(state, 4.0 * kRows * kCols, [&] { ops.sum_rows(out, in, kRows, kCols, 0.0f); }, nullptr, "GB/s");
}
}  // namespace

void register_tensor_ops_benchmarks() {
  const std::string shape = std::to_string(kRows) + "x" + std::to_string(kCols);
  benchmark::RegisterBenchmark(("transpose/" + shape).c_str(), transpose_case)
      ->UseManualTime()->Unit(benchmark::kMicrosecond)->Iterations(short_mode() ? 5 : 50);
  benchmark::RegisterBenchmark(("transpose_cold/" + shape).c_str(), transpose_cold_case)
      ->UseManualTime()->Unit(benchmark::kMicrosecond)->Iterations(short_mode() ? 8 : 48);
  benchmark::RegisterBenchmark(("sum_rows/" + shape).c_str(), sum_rows_case)
      ->UseManualTime()->Unit(benchmark::kMicrosecond)->Iterations(short_mode() ? 5 : 50);
}

}  // namespace gesturecl::bench
