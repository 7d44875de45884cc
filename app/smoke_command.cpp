#include <cmath>
#include <iostream>
#include <vector>

#include "app/commands.hpp"
#include "backend/buffer.hpp"
#include "backend/context.hpp"
#include "backend/kernel.hpp"
#include "backend/profiling.hpp"

namespace gesturecl::app {

int run_smoke(const GlobalOptions& global, int count) {
  Context ctx(select_device_from_env(global.device));
  const int n = count;
  const float a = 0.5f;
  std::vector<float> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = static_cast<float>(i % 97) - 48.0f;
    y[i] = 0.25f * static_cast<float>(i % 13);
  }
  Buffer<float> dx(ctx, x), dy(ctx, y);
  Kernel axpy(ctx, {"smoke.cl"}, "smoke_axpy");
  const cl::Event event = axpy.args(n, a, dx, dy).launch(n, 64);
  const double seconds = event_seconds(event, event);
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
            << seconds * 1e6 << " us device time)\n";
  return wrong == 0 ? 0 : 1;
}

}  // namespace gesturecl::app
