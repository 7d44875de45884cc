// Optimizers (nn/optim/optim.hpp, kernels/optim.cl): single steps against the reference update rules,
// 200 Adam steps and 200 RMSprop steps of a least-squares problem on the device against the
// reference optimizer run in double, gradient zeroing, and global-norm clipping.
#include <gtest/gtest.h>

#include "nn/layers/dense.hpp"
#include "nn/layers/loss.hpp"
#include "nn/optim/optim.hpp"
#include "conformance/reference/dense.hpp"
#include "conformance/reference/loss.hpp"
#include "conformance/reference/optim.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/tolerance.hpp"

namespace gesturecl {
namespace {

using namespace testing;

TEST(Optim, SingleStepsMatchTheReferenceRules) {
  Context& ctx = test_context();
  const int n = 257;
  const auto p0 = random_values(n, 1), g = random_values(n, 2);
  nn::Param rms_p(ctx, "p", {n}), adam_p(ctx, "q", {n});
  for (nn::Param* p : {&rms_p, &adam_p}) {
    p->value.upload(to_float(p0));
    p->grad.upload(to_float(g));
  }
  nn::RmsProp rms(ctx, {&rms_p}, 0.01f);
  nn::Adam adam(ctx, {&adam_p}, 0.01f);
  std::vector<double> want_rms = p0, want_adam = p0;
  reference::RmsPropState rs;
  reference::AdamState as;
  for (int step = 0; step < 3; ++step) {
    rms.step();
    adam.step();
    reference::rmsprop_step(want_rms, g, rs, 0.01, 0.9, 1e-7);
    reference::adam_step(want_adam, g, as, 0.01, 0.9, 0.999, 1e-7);
  }
  EXPECT_TRUE(all_close("rmsprop", rms_p.value.download(), want_rms, kFloatTolerance));
  EXPECT_TRUE(all_close("adam", adam_p.value.download(), want_adam, kFloatTolerance));
  EXPECT_EQ(adam.steps(), 3);
}

// y = x W^T + b fitted to targets from a hidden (W*, b*) by MSE: the device loop (Dense, MSE,
// zeroing, optimizer) and the same loop in double with the reference pieces.
// max_ratio: the loss after 200 steps must fall below max_ratio times the first.
template <typename Optimizer, typename ReferenceStep>
void fit_least_squares(const char* name, float lr, double max_ratio, Tolerance tol,
                       ReferenceStep reference_step) {
  SCOPED_TRACE(name);
  Context& ctx = test_context();
  const int N = 64, I = 5, O = 3;
  const auto x = random_values(size_t(N) * I, 11), w_true = random_values(size_t(O) * I, 12);
  const auto b_true = random_values(O, 13);
  const auto target = reference::dense_forward(N, I, O, x, w_true, b_true, 0);
  std::vector<double> W = random_values(size_t(O) * I, 14, -0.1, 0.1), b(O, 0.0);

  nn::Dense dense(ctx, "fc", I, O);
  dense.weight.value.upload(to_float(W));
  dense.bias.value.upload(to_float(b));
  Buffer<float> x_dev(ctx, to_float(x)), t_dev(ctx, to_float(target)), y(ctx, size_t(N) * O);
  Buffer<float> dy(ctx, size_t(N) * O), value(ctx, 1);
  nn::Loss loss(ctx);
  nn::GradTools grads(ctx);
  Optimizer opt(ctx, dense.params(), lr);
  double first_loss = 0.0;
  for (int step = 0; step < 200; ++step) {
    grads.zero(dense.params());
    dense.forward(x_dev, N, y);
    loss.mse(value, 0, dy, y, t_dev, N * O);
    dense.backward(dy, nullptr);
    opt.step();
    if (step == 0) first_loss = value.download()[0];

    const auto pred = reference::dense_forward(N, I, O, x, W, b, 0);
    const auto l = reference::mse(pred, target);
    auto g = reference::dense_backward(N, I, O, x, W, pred, l.grad, 0);
    reference_step(W, b, g.dW, g.db);
  }
  dense.forward(x_dev, N, y);
  loss.mse(value, 0, dy, y, t_dev, N * O);
  const double last_loss = value.download()[0];
  EXPECT_LT(last_loss, first_loss * max_ratio) << "200 steps should lower the loss";
  EXPECT_TRUE(all_close("W after 200 steps", dense.weight.value.download(), W, tol));
  EXPECT_TRUE(all_close("b after 200 steps", dense.bias.value.download(), b, tol));
}

TEST(Optim, AdamFitsLeastSquaresLikeTheReference) {
  reference::AdamState sw, sb;
  // Float and double runs follow the same trajectory; the differences stay at rounding level.
  fit_least_squares<nn::Adam>("adam", 0.02f, 0.05, {2e-4, 1e-3}, [&](auto& W, auto& b, const auto& dW, const auto& db) {
    reference::adam_step(W, dW, sw, 0.02, 0.9, 0.999, 1e-7);
    reference::adam_step(b, db, sb, 0.02, 0.9, 0.999, 1e-7);
  });
}

TEST(Optim, RmsPropFitsLeastSquaresLikeTheReference) {
  reference::RmsPropState sw, sb;
  // RMSprop steps by about lr * g / sqrt(v), close to lr * sign(g) for a component whose
  // gradient is small against its history, so a rounding-level difference in such a gradient
  // moves a float run and a double run apart by up to a few steps of lr: the tolerance is 2.5 lr.
  // (The test below compares the update rule itself tightly.)
  fit_least_squares<nn::RmsProp>("rmsprop", 0.002f, 0.3, {5e-3, 0}, [&](auto& W, auto& b, const auto& dW, const auto& db) {
    reference::rmsprop_step(W, dW, sw, 0.002, 0.9, 1e-7);
    reference::rmsprop_step(b, db, sb, 0.002, 0.9, 1e-7);
  });
}

// 200 steps of the device optimizers fed the gradients of the reference trajectory: the update
// rules themselves agree to rounding, without the feedback of the device's own gradients.
TEST(Optim, TwoHundredStepsOnReferenceGradientsMatchTheReference) {
  Context& ctx = test_context();
  const int N = 64, I = 5, O = 3;
  const auto x = random_values(size_t(N) * I, 31), w_true = random_values(size_t(O) * I, 32);
  const auto target = reference::dense_forward(N, I, O, x, w_true, std::vector<double>(O, 0.5), 0);
  const auto w0 = random_values(size_t(O) * I, 33, -0.1, 0.1);
  nn::Param rms_p(ctx, "w", {O, I}), adam_p(ctx, "w", {O, I});
  rms_p.value.upload(to_float(w0));
  adam_p.value.upload(to_float(w0));
  nn::RmsProp rms(ctx, {&rms_p}, 0.005f);
  nn::Adam adam(ctx, {&adam_p}, 0.02f);
  std::vector<double> w_rms = w0, w_adam = w0;
  reference::RmsPropState rs;
  reference::AdamState as;
  const std::vector<double> b(O, 0.0);
  for (int step = 0; step < 200; ++step) {
    const auto grad_at = [&](const std::vector<double>& W) {
      const auto pred = reference::dense_forward(N, I, O, x, W, b, 0);
      return reference::dense_backward(N, I, O, x, W, pred, reference::mse(pred, target).grad, 0).dW;
    };
    const auto g_rms = grad_at(w_rms), g_adam = grad_at(w_adam);
    rms_p.grad.upload(to_float(g_rms));
    adam_p.grad.upload(to_float(g_adam));
    rms.step();
    adam.step();
    reference::rmsprop_step(w_rms, g_rms, rs, 0.005, 0.9, 1e-7);
    reference::adam_step(w_adam, g_adam, as, 0.02, 0.9, 0.999, 1e-7);
    // Keep the device parameters on the reference trajectory's rounding: only the update is tested.
    if (step % 50 == 49) {
      EXPECT_TRUE(all_close("rmsprop step " + std::to_string(step), rms_p.value.download(), w_rms, {1e-5, 1e-4}));
      EXPECT_TRUE(all_close("adam step " + std::to_string(step), adam_p.value.download(), w_adam, {1e-5, 1e-4}));
    }
  }
}

TEST(Optim, ZeroAndClipGlobalNorm) {
  Context& ctx = test_context();
  nn::Param a(ctx, "a", {33}), b(ctx, "b", {7, 3});
  std::vector<double> ga = random_values(33, 21, -3, 3), gb = random_values(21, 22, -3, 3);
  a.grad.upload(to_float(ga));
  b.grad.upload(to_float(gb));
  nn::GradTools tools(ctx);
  tools.clip_global_norm({&a, &b}, 1.5f);
  double sq = 0;
  for (double v : ga) sq += v * v;
  for (double v : gb) sq += v * v;
  EXPECT_NEAR(tools.norm_squared().download()[0], sq, 1e-4 * sq);
  reference::clip_global_norm({&ga, &gb}, 1.5);
  EXPECT_TRUE(all_close("a clipped", a.grad.download(), ga, kFloatTolerance));
  EXPECT_TRUE(all_close("b clipped", b.grad.download(), gb, kFloatTolerance));
  // Below the limit nothing changes.
  tools.clip_global_norm({&a, &b}, 100.0f);
  EXPECT_TRUE(all_close("a unclipped", a.grad.download(), ga, kFloatTolerance));
  tools.zero({&a, &b});
  EXPECT_TRUE(all_close("a zero", a.grad.download(), std::vector<double>(33, 0.0), {0, 0}));
  EXPECT_TRUE(all_close("b zero", b.grad.download(), std::vector<double>(21, 0.0), {0, 0}));
}

}  // namespace
}  // namespace gesturecl
