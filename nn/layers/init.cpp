#include "nn/layers/init.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <random>

namespace gesturecl::nn {

namespace {

// FNV-1a over the name, mixed with the seed: one independent stream per tensor.
std::mt19937_64 stream_for(std::uint64_t seed, const std::string& name) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : name) h = (h ^ c) * 1099511628211ull;
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(h), static_cast<std::uint32_t>(h >> 32)};
  return std::mt19937_64(seq);
}

// Uniform in [0, 1) from the top 53 bits.
double uniform01(std::mt19937_64& g) { return double(g() >> 11) * (1.0 / 9007199254740992.0); }

double standard_normal(std::mt19937_64& g) {
  const double kTwoPi = 6.283185307179586;
  const double u1 = 1.0 - uniform01(g);  // (0, 1]
  const double u2 = uniform01(g);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

}  // namespace

std::vector<float> glorot_uniform(std::uint64_t seed, const std::string& name, int fan_in,
                                  int fan_out, std::size_t count) {
  auto g = stream_for(seed, name);
  const double limit = std::sqrt(6.0 / double(fan_in + fan_out));
  std::vector<float> v(count);
  for (float& x : v) x = static_cast<float>((2.0 * uniform01(g) - 1.0) * limit);
  return v;
}

std::vector<float> orthogonal(std::uint64_t seed, const std::string& name, int rows, int cols) {
  auto g = stream_for(seed, name);
  // QR of the tall orientation gives orthonormal columns; a wide matrix is the transpose of one.
  const bool tall = rows >= cols;
  const int r = tall ? rows : cols, c = tall ? cols : rows;
  Eigen::MatrixXd a(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) a(i, j) = standard_normal(g);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(r, c);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(c).triangularView<Eigen::Upper>();
  for (int j = 0; j < c; ++j)
    if (R(j, j) < 0) q.col(j) = -q.col(j);
  std::vector<float> v(static_cast<std::size_t>(rows) * cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j)
      v[static_cast<std::size_t>(i) * cols + j] = static_cast<float>(tall ? q(i, j) : q(j, i));
  return v;
}

void init_glorot_uniform(Param& p, std::uint64_t seed, int fan_in, int fan_out) {
  p.value.upload(glorot_uniform(seed, p.name, fan_in, fan_out, p.count()));
}

void init_orthogonal(Param& p, std::uint64_t seed) {
  if (p.shape.size() != 2) throw BackendError(p.name + ": orthogonal init needs a matrix");
  p.value.upload(orthogonal(seed, p.name, p.shape[0], p.shape[1]));
}

void init_constant(Param& p, float value) {
  p.value.upload(std::vector<float>(p.count(), value));
}

void init_layer(Dense& layer, std::uint64_t seed) {
  init_glorot_uniform(layer.weight, seed, layer.in_features(), layer.out_features());
  init_constant(layer.bias, 0.0f);
}

namespace {
void init_recurrent(Recurrent& layer, std::uint64_t seed, int gates) {
  init_glorot_uniform(layer.weight_ih, seed, layer.input_size(), gates * layer.hidden_size());
  init_orthogonal(layer.weight_hh, seed);
  init_constant(layer.bias_ih, 0.0f);
  init_constant(layer.bias_hh, 0.0f);
}
}  // namespace

void init_layer(Lstm& layer, std::uint64_t seed) {
  init_recurrent(layer, seed, 4);
  const int H = layer.hidden_size();
  std::vector<float> b(static_cast<std::size_t>(4) * H, 0.0f);
  std::fill(b.begin() + H, b.begin() + 2 * H, 1.0f);  // gate order i, f, g, o
  layer.bias_ih.value.upload(b);
}

void init_layer(BiLstm& layer, std::uint64_t seed) {
  init_layer(layer.forward_direction(), seed);
  init_layer(layer.reverse_direction(), seed);  // other names, so other values
}

void init_layer(Gru& layer, std::uint64_t seed) { init_recurrent(layer, seed, 3); }

void init_layer(BatchNorm& layer) {
  init_constant(layer.weight, 1.0f);
  init_constant(layer.bias, 0.0f);
  layer.running_mean.upload(std::vector<float>(layer.features(), 0.0f));
  layer.running_var.upload(std::vector<float>(layer.features(), 1.0f));
}

void init_layer(MinibatchDiscrimination& layer, std::uint64_t seed) {
  const int kernels = layer.weight.shape[1], dims = layer.weight.shape[2];
  init_glorot_uniform(layer.weight, seed, layer.in_features(), kernels * dims);
}

}  // namespace gesturecl::nn
