// The sums and gathers over MPI ranks (train/distributed.hpp), run by the mpi label under
// `mpirun -np 3` (an odd count: chunks of unequal length, and a ring longer than a pair): for
// vectors of 0, 1, 2, 3, 7, 1000 and 100,003 values,
//   - the sum of integer-valued floats is exact, and scaled by 0.5;
//   - the sum of random floats is, bit for bit, the documented order (chunk c of the ring summed
//     as rank c, c+1, ..., c-1), recomputed here from every rank's vector, on every rank;
//   - a gather lays the ranks' vectors out in rank order.
// Exit 0: pass; 1: a mismatch; 2: not started by mpirun with at least 2 ranks.
#include <cstring>
#include <iostream>
#include <random>
#include <vector>

#include "train/distributed.hpp"

using namespace gesturecl;

namespace {
std::vector<float> values(int rank, size_t n, bool integers) {
  std::mt19937 rng(unsigned(1000 + rank));
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = integers ? float((int(i) * (rank + 3)) % 101 - 50) : u(rng);
  return x;
}
}  // namespace

int main() {
  try {
    train::Distributed dist;
    const int P = dist.world().size, r = dist.world().rank;
    if (P < 2) {
      std::cerr << "replicas_test: run it with mpirun -np 3\n";
      return 2;
    }
    nn::Replicas& rep = *dist.replicas();
    int failures = 0;
    const auto fail = [&](const std::string& what, size_t n, size_t i, float got, float want) {
      if (failures++ < 10)
        std::cerr << "FAIL rank " << r << " " << what << " n=" << n << " [" << i << "]: " << got << ", want " << want << "\n";
    };
    for (size_t n : {size_t(0), size_t(1), size_t(2), size_t(3), size_t(7), size_t(1000), size_t(100003)}) {
      std::vector<float> x = values(r, n, true), half = x;
      rep.sum(x, 1.0f);
      rep.sum(half, 0.5f);
      std::vector<std::vector<float>> ints;
      for (int q = 0; q < P; ++q) ints.push_back(values(q, n, true));
      for (size_t i = 0; i < n; ++i) {
        float want = 0;
        for (int q = 0; q < P; ++q) want += ints[size_t(q)][i];
        if (x[i] != want) fail("integer sum", n, i, x[i], want);
        if (half[i] != 0.5f * want) fail("scaled sum", n, i, half[i], 0.5f * want);
      }
      std::vector<float> y = values(r, n, false);
      rep.sum(y, 1.0f);
      std::vector<std::vector<float>> all;
      for (int q = 0; q < P; ++q) all.push_back(values(q, n, false));
      for (int c = 0; c < P; ++c) {
        for (size_t i = n * size_t(c) / size_t(P); i < n * size_t(c + 1) / size_t(P); ++i) {
          float want = all[size_t(c)][i];
          for (int k = 1; k < P; ++k) want = all[size_t((c + k) % P)][i] + want;
          if (std::memcmp(&y[i], &want, sizeof want) != 0) fail("ring order", n, i, y[i], want);
        }
      }
      std::vector<float> gathered;
      rep.gather(values(r, n, false), gathered);
      for (int q = 0; q < P; ++q)
        for (size_t i = 0; i < n; ++i)
          if (gathered[size_t(q) * n + i] != all[size_t(q)][i]) fail("gather", n, i, gathered[size_t(q) * n + i], all[size_t(q)][i]);
    }
    rep.barrier();
    if (r == 0) std::cout << "replicas_test: " << P << " ranks, 7 lengths: " << failures << " mismatches on rank 0\n";
    return failures == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "replicas_test: " << e.what() << "\n";
    return 1;
  }
}
