// Parameter initialisation as Keras' defaults, from a seed (host side; the values are uploaded
// once). Keras initialises the kernels of its own layout, (in, out); ours are PyTorch's (out, in),
// so the fans are the same and only the transpose differs:
//   - glorot_uniform: U(-l, l), l = sqrt(6 / (fan_in + fan_out)); Dense kernels, the input
//     weights of recurrent layers (fan_out = G*H: Keras draws the gates' kernels as one matrix),
//     and the minibatch-discrimination tensor (fan_in = A, fan_out = K*C);
//   - orthogonal: the recurrent weights (G*H, H) get orthonormal columns (Keras' (H, G*H)
//     recurrent kernel with orthonormal rows, transposed), from the QR decomposition of a
//     standard normal matrix with the signs of R's diagonal folded in (Saxe et al. 2014);
//   - zeros for biases, except the LSTM forget gate's, which is 1 (Keras unit_forget_bias). Keras
//     has one LSTM bias; we put the 1 in bias_ih and keep bias_hh at 0, so their sum is Keras'.
//   - batch norm: gamma 1, beta 0 (set by nn/layers/batchnorm).
// Every tensor draws from its own stream, seeded by (seed, tensor name): the values of one
// tensor do not depend on which other tensors exist or in which order they are built. The
// generator is std::mt19937_64 (its output is fixed by the C++ standard) with our own uniform
// and Box-Muller conversions, so a seed gives the same weights with any standard library.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "nn/layers/batchnorm.hpp"
#include "nn/layers/dense.hpp"
#include "nn/layers/gru.hpp"
#include "nn/layers/lstm.hpp"
#include "nn/layers/minibatch.hpp"
#include "nn/layers/param.hpp"

namespace gesturecl::nn {

// Values (host, row-major in the parameter's PyTorch shape).
std::vector<float> glorot_uniform(std::uint64_t seed, const std::string& name, int fan_in,
                                  int fan_out, std::size_t count);
std::vector<float> orthogonal(std::uint64_t seed, const std::string& name, int rows, int cols);

// Uploads into a parameter.
void init_glorot_uniform(Param& p, std::uint64_t seed, int fan_in, int fan_out);
void init_orthogonal(Param& p, std::uint64_t seed);  // p is (rows, cols), rows >= cols or not
void init_constant(Param& p, float value);

// Keras' defaults for a whole layer.
void init_layer(Dense& layer, std::uint64_t seed);
void init_layer(Lstm& layer, std::uint64_t seed);  // forget-gate bias 1
void init_layer(BiLstm& layer, std::uint64_t seed);
void init_layer(Gru& layer, std::uint64_t seed);
void init_layer(BatchNorm& layer);  // gamma 1, beta 0, running mean 0, running variance 1
void init_layer(MinibatchDiscrimination& layer, std::uint64_t seed);

}  // namespace gesturecl::nn
