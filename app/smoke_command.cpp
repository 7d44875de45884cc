#include <cmath>
#include <iostream>
#include <memory>
#include <vector>

#include "app/command.hpp"
#include "backend/buffer.hpp"
#include "backend/context.hpp"
#include "backend/kernel.hpp"
#include "backend/profiling.hpp"

namespace gesturecl::app {

namespace {
int run_smoke(const GlobalOptions& global, int count) {
  const DeviceInfo device = select_device_from_env(global.device);
  Context ctx(device, device_tuning(device));
  const int n = count;
  const float a = 0.5f;
  std::vector<float> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = static_cast<float>(i % 97) - 48.0f;
    y[i] = 0.25f * static_cast<float>(i % 13);
  }
  Buffer<float> dx(ctx, x), dy(ctx, y);
  Kernel axpy(ctx, {"smoke.cl"}, "smoke_axpy");
  // The kernel's own device time where the driver's timestamps are usable, else wall time.
  const bool timed = ctx.timestamps_usable();
  cl::Event event;
  const double wall = measure_seconds(ctx, [&] { event = axpy.args(n, a, dx, dy).launch(n, 64); });
  const double seconds = timed ? event_seconds(event, event) : wall;
  const std::vector<float> got = dy.download();

  int wrong = 0;
  for (int i = 0; i < n; ++i) {
    const float want = a * x[i] + y[i];  // exact in float: small integers and quarters
    if (got[i] != want) {
      if (wrong < 5) std::cerr << "  y[" << i << "] = " << got[i] << ", expected " << want << "\n";
      ++wrong;
    }
  }
  std::cout << "smoke: smoke_axpy on " << n << " floats on " << ctx.device().label() << ": "
            << (wrong == 0 ? "correct" : std::to_string(wrong) + " wrong values") << " ("
            << seconds * 1e6
            << (timed ? " us device time)\n"
                      : " us wall time: the driver's profiling timestamps are unusable)\n");
  return wrong == 0 ? 0 : 1;
}
}  // namespace

Command add_smoke_command(CLI::App& cli, const GlobalOptions& global) {
  CLI::App* sub = cli.add_subcommand("smoke", "Run a tiny kernel on the selected device and check its result against the host");
  auto count = std::make_shared<int>(1025);
  sub->add_option("-n,--count", *count, "number of floats (default 1025)")->check(CLI::Range(1, 1 << 26));
  return {sub, [&global, count] { return run_smoke(global, *count); }, true};
}

}  // namespace gesturecl::app
