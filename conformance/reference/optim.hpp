// Reference optimizer steps in double precision (the update rules of nn/optim/optim.hpp).
#pragma once

#include <cmath>
#include <vector>

namespace gesturecl::reference {

struct RmsPropState {
  std::vector<double> v;
};

inline void rmsprop_step(std::vector<double>& p, const std::vector<double>& g, RmsPropState& s,
                         double lr, double rho, double eps) {
  if (s.v.empty()) s.v.assign(p.size(), 0.0);
  for (size_t i = 0; i < p.size(); ++i) {
    s.v[i] = rho * s.v[i] + (1 - rho) * g[i] * g[i];
    p[i] -= lr * g[i] / (std::sqrt(s.v[i]) + eps);
  }
}

struct AdamState {
  std::vector<double> m, v;
  int t = 0;
};

inline void adam_step(std::vector<double>& p, const std::vector<double>& g, AdamState& s,
                      double lr, double b1, double b2, double eps) {
  if (s.m.empty()) {
    s.m.assign(p.size(), 0.0);
    s.v.assign(p.size(), 0.0);
  }
  ++s.t;
  for (size_t i = 0; i < p.size(); ++i) {
    s.m[i] = b1 * s.m[i] + (1 - b1) * g[i];
    s.v[i] = b2 * s.v[i] + (1 - b2) * g[i] * g[i];
    const double m_hat = s.m[i] / (1 - std::pow(b1, s.t)), v_hat = s.v[i] / (1 - std::pow(b2, s.t));
    p[i] -= lr * m_hat / (std::sqrt(v_hat) + eps);
  }
}

// Scales g by max_norm / ||g|| when the global norm exceeds max_norm.
inline void clip_global_norm(std::vector<std::vector<double>*> grads, double max_norm) {
  double s = 0.0;
  for (const auto* g : grads) for (double v : *g) s += v * v;
  const double norm = std::sqrt(s);
  if (norm <= max_norm) return;
  for (auto* g : grads) for (double& v : *g) v *= max_norm / norm;
}

}  // namespace gesturecl::reference
