// Reference Philox-4x32-10 (Salmon, Moraes, Dror, Shaw 2011), written from the paper's
// definition: 10 rounds of two 32x32->64 multiplies with a Weyl-sequence key schedule.
#pragma once

#include <array>
#include <cstdint>

namespace gesturecl::reference {

using Philox4 = std::array<std::uint32_t, 4>;

inline Philox4 philox4x32_10(Philox4 c, std::array<std::uint32_t, 2> k) {
  constexpr std::uint32_t M0 = 0xD2511F53u, M1 = 0xCD9E8D57u;
  constexpr std::uint32_t W0 = 0x9E3779B9u, W1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k[0] += W0;
      k[1] += W1;
    }
    const std::uint64_t p0 = static_cast<std::uint64_t>(M0) * c[0];
    const std::uint64_t p1 = static_cast<std::uint64_t>(M1) * c[2];
    const std::uint32_t hi0 = static_cast<std::uint32_t>(p0 >> 32), lo0 = static_cast<std::uint32_t>(p0);
    const std::uint32_t hi1 = static_cast<std::uint32_t>(p1 >> 32), lo1 = static_cast<std::uint32_t>(p1);
    c = {hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0};
  }
  return c;
}

// The uniform of kernels/philox.cl's philox_uniform: element `index` takes word (index % 64) / 16
// of counter ((index / 64) * 16 + index % 16, 0, step, tensor), 24 bits of it.
inline float philox_uniform(std::uint32_t index, std::uint32_t step, std::uint32_t tensor,
                            std::uint64_t seed) {
  const Philox4 r = philox4x32_10({(index / 64u) * 16u + index % 16u, 0u, step, tensor},
                                  {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)});
  return static_cast<float>(r[(index % 64u) / 16u] >> 8) * (1.0f / 16777216.0f);
}

}  // namespace gesturecl::reference
