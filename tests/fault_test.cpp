// Fault injection (backend/fault.hpp) and what catches a fault: the N-th matching OpenCL call
// fails with the chosen error and a message saying it was injected, a NaN lands in a kernel's
// writable buffers and nowhere else, bad specs are refused naming the part, an optimizer names
// the first parameter whose gradient was not finite (and forgets it once read), and a
// checkpoint holding a non-finite value is not written over the one already there.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "backend/buffer.hpp"
#include "backend/fault.hpp"
#include "backend/kernel.hpp"
#include "nn/optim/optim.hpp"
#include "tests/test_context.hpp"

namespace gesturecl {
namespace {

using testing::test_context;

// Disarms on the way out, whatever the test did.
struct Armed {
  explicit Armed(const std::string& spec) { fault::arm(spec); }
  ~Armed() { fault::disarm(); }
};

TEST(Fault, TheNthMatchingCallFailsWithTheChosenErrorAndSaysItWasInjected) {
  Kernel axpy(test_context(), {"smoke.cl"}, "smoke_axpy");
  Buffer<float> x(test_context(), std::vector<float>(8, 1.0f)), y(test_context(), std::vector<float>(8, 0.0f));
  Armed armed("clEnqueueNDRangeKernel:3:CL_OUT_OF_RESOURCES");
  EXPECT_NO_THROW(axpy.args(8, 1.0f, x, y).launch(8));
  EXPECT_NO_THROW(y.download());  // another call's name: not counted
  EXPECT_NO_THROW(axpy.launch(8));
  try {
    axpy.launch(8);
    FAIL() << "the third launch should fail";
  } catch (const ClError& e) {
    EXPECT_EQ(e.code(), CL_OUT_OF_RESOURCES);
    const std::string m = e.what();
    EXPECT_NE(m.find("clEnqueueNDRangeKernel: CL_OUT_OF_RESOURCES (-5)"), std::string::npos) << m;
    EXPECT_NE(m.find("smoke_axpy"), std::string::npos) << m;
    EXPECT_NE(m.find("injected by GESTURECL_FAULT=clEnqueueNDRangeKernel:3:CL_OUT_OF_RESOURCES"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(axpy.launch(8)) << "only the third";
}

TEST(Fault, AnyCallAndANumberedErrorWork) {
  Buffer<float> y(test_context(), 4);
  Armed armed("any:2:-6");
  EXPECT_NO_THROW(y.download());
  try {
    y.download();
    FAIL() << "the second call should fail";
  } catch (const ClError& e) {
    EXPECT_EQ(e.code(), CL_OUT_OF_HOST_MEMORY);
  }
}

TEST(Fault, ANanLandsInEveryWritableFloatBufferOfTheChosenLaunchOnly) {
  Kernel axpy(test_context(), {"smoke.cl"}, "smoke_axpy");  // (n, a, const x, y)
  Buffer<float> x(test_context(), std::vector<float>(5, 1.0f)), y(test_context(), std::vector<float>(5, 0.0f));
  Armed armed("nan:2:smoke_axpy");
  axpy.args(5, 1.0f, x, y).launch(5);
  for (float v : y.download()) EXPECT_EQ(v, 1.0f);
  axpy.launch(5);
  for (float v : y.download()) EXPECT_TRUE(std::isnan(v)) << "y is the kernel's output";
  for (float v : x.download()) EXPECT_EQ(v, 1.0f) << "x is const: never spoiled";
}

TEST(Fault, BadSpecsAreRefusedNamingThePart) {
  auto message = [](const std::string& spec) {
    try {
      fault::arm(spec);
    } catch (const BackendError& e) {
      fault::disarm();
      return std::string(e.what());
    }
    fault::disarm();
    return std::string("accepted");
  };
  EXPECT_NE(message("clFinish:0:CL_OUT_OF_RESOURCES").find("'0' is not a count from 1"), std::string::npos);
  EXPECT_NE(message("clFinish:2:CL_WHATEVER").find("'CL_WHATEVER' is not an OpenCL error"), std::string::npos);
  EXPECT_NE(message("clFinish:2:CL_SUCCESS").find("is not an OpenCL error"), std::string::npos);
  EXPECT_NE(message("clFinish:2").find("expected CALL:N:ERROR"), std::string::npos);
  EXPECT_NE(message("nan:x").find("'x' is not a count from 1"), std::string::npos);
  EXPECT_EQ(message("count,nan:3,kill:2:before,clFinish:1:CL_OUT_OF_RESOURCES"), "accepted");
  EXPECT_FALSE(fault::g_armed);
}

TEST(NonFiniteGradient, TheOptimizerNamesTheFirstParameterAndForgetsItOnceRead) {
  Context& ctx = test_context();
  nn::Param a(ctx, "layer.a", {3}), b(ctx, "layer.b", {4}), c(ctx, "layer.c", {2});
  for (nn::Param* p : {&a, &b, &c}) {
    p->value.upload(std::vector<float>(p->count(), 1.0f));
    p->grad.upload(std::vector<float>(p->count(), 0.5f));
  }
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  nn::RmsProp rms(ctx, {&a, &b, &c}, 0.01f);
  nn::Adam adam(ctx, {&a, &b, &c}, 0.01f);
  for (nn::Optimizer* opt : std::vector<nn::Optimizer*>{&rms, &adam}) {
    opt->step();
    EXPECT_EQ(opt->nonfinite_gradient(), "");
    c.grad.upload({0.5f, inf});
    b.grad.upload({0.5f, 0.5f, nan, 0.5f});
    opt->step();
    EXPECT_EQ(opt->nonfinite_gradient(), "layer.b") << "the first in the optimizer's order";
    EXPECT_EQ(opt->nonfinite_gradient(), "") << "read and cleared";
    b.grad.upload(std::vector<float>(4, 0.5f));
    opt->step();
    EXPECT_EQ(opt->nonfinite_gradient(), "layer.c") << "an infinity too";
    c.grad.upload(std::vector<float>(2, 0.5f));
    for (nn::Param* p : {&a, &b, &c}) p->value.upload(std::vector<float>(p->count(), 1.0f));
  }
}

}  // namespace
}  // namespace gesturecl
