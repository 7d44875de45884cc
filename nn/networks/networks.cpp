#include "nn/networks/networks.hpp"

#include <cstdio>

#include "backend/error.hpp"

namespace gesturecl::nn {

namespace {

using u64 = std::uint64_t;
u64 dense(u64 in, u64 out) { return out * in + out; }
u64 lstm(u64 in, u64 h) { return 4 * h * in + 4 * h * h + 8 * h; }
u64 gru(u64 in, u64 h) { return 3 * h * in + 3 * h * h + 6 * h; }
u64 batchnorm(u64 n) { return 2 * n; }

}  // namespace

std::uint64_t planned_parameter_count(const config::NetworksConfig& c) {
  const auto& g = c.generator;
  const u64 generator = dense(u64(g.speech_features), u64(g.dense)) + batchnorm(u64(g.dense)) +
                        gru(u64(g.dense), u64(g.gru)) + dense(u64(g.gru), 3 * u64(g.joints));
  const auto& p = c.phase_classifier;
  const u64 classifier = dense(u64(p.inputs), u64(p.dense)) + lstm(u64(p.dense), u64(p.lstm)) +
                         2 * lstm(u64(p.lstm), u64(p.bilstm)) + batchnorm(2 * u64(p.bilstm)) +
                         dense(2 * u64(p.bilstm), u64(p.classes));
  const auto& pd = c.phase_discriminator;
  const u64 phase = dense(u64(p.classes) + 1, u64(pd.dense)) + 2 * lstm(u64(pd.dense), u64(pd.bilstm)) +
                    dense(2 * u64(pd.bilstm), 1);
  u64 motion = 0;
  for (const auto* m : {&c.motion_discriminator, &c.displacement_discriminator}) {
    motion += dense(u64(m->inputs), u64(m->dense)) + lstm(u64(m->dense), u64(m->lstm)) + dense(u64(m->lstm), 1);
  }
  const auto& mb = c.minibatch_discriminator;
  const u64 sample = u64(config::minibatch_sample_values(mb, c.frames));
  const u64 minibatch = sample * u64(mb.kernels) * u64(mb.dims) +
                        dense((mb.raw_input ? sample : 0) + u64(mb.kernels), u64(mb.dense)) +
                        dense(u64(mb.dense), u64(mb.hidden)) + dense(u64(mb.hidden), 1);
  return generator + classifier + phase + motion + minibatch;
}

void check_networks_fit(const Context& ctx, const config::NetworksConfig& config) {
  const u64 params = planned_parameter_count(config), need = params * 16;
  const u64 have = ctx.device().global_mem_bytes / 2;
  if (have != 0 && need > have) {
    char text[512];
    std::snprintf(text, sizeof text,
                  "the config's networks hold %.0f million parameters; training them needs at least %.2f GiB of device "
                  "memory (16 bytes a parameter: the value, its gradient and two optimizer moments), more than half of "
                  "%s's %.2f GiB: make the layers smaller",
                  double(params) / 1e6, double(need) / double(1ull << 30), ctx.device().device_name.c_str(),
                  double(ctx.device().global_mem_bytes) / double(1ull << 30));
    throw BackendError(text);
  }
}

}  // namespace gesturecl::nn
