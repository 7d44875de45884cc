// Programs and kernels: a tiny kernel computes the right values, a broken kernel gives a
// BuildError holding the compiler's message, programs are cached, launches are checked, and
// GESTURECL_KERNEL_DIR replaces the embedded sources.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "backend/buffer.hpp"
#include "backend/kernel.hpp"
#include "backend/kernel_source.hpp"
#include "backend/profiling.hpp"
#include "tests/scoped_env.hpp"
#include "tests/test_context.hpp"

namespace gesturecl {
namespace {

using testing::ScopedEnv;
using testing::test_context;

class SmokeAxpy : public ::testing::TestWithParam<size_t> {};

TEST_P(SmokeAxpy, ComputesAxPlusYOnTheDevice) {
  const int n = static_cast<int>(GetParam());
  std::vector<float> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = 0.5f * static_cast<float>(i) - 3.0f;
    y[i] = static_cast<float>(i % 5);
  }
  Buffer<float> dx(test_context(), x), dy(test_context(), y);
  Kernel axpy(test_context(), {"smoke.cl"}, "smoke_axpy");
  // local 64: for n = 1, 7 and 1025 the global size is rounded up and the kernel's guard holds.
  axpy.args(n, -2.0f, dx, dy).launch(n, 64);
  const std::vector<float> got = dy.download();
  for (int i = 0; i < n; ++i) ASSERT_EQ(got[i], -2.0f * x[i] + y[i]) << "i = " << i;
}

INSTANTIATE_TEST_SUITE_P(Sizes, SmokeAxpy, ::testing::Values(1, 7, 1025));

TEST(Program, BrokenKernelThrowsWithTheCompilerMessage) {
  const std::string source =
      "__kernel void broken(__global float* y) { y[0] = undeclared_identifier_xyz; }\n";
  try {
    test_context().build_source("broken.cl", source);
    FAIL() << "the build should fail";
  } catch (const BuildError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("broken.cl"), std::string::npos) << msg;
    EXPECT_NE(msg.find("-cl-std=CL1.2"), std::string::npos) << msg;
    // The compiler names the identifier it does not know.
    EXPECT_NE(e.log().find("undeclared_identifier_xyz"), std::string::npos) << e.log();
    EXPECT_NE(msg.find(e.log()), std::string::npos);
  }
}

TEST(Program, BuiltOncePerContextAndOptions) {
  Context& ctx = test_context();
  const cl::Program& a = ctx.program({"smoke.cl"});
  const cl::Program& b = ctx.program({"smoke.cl"});
  const cl::Program& c = ctx.program({"smoke.cl"}, "-DUNUSED_OPTION=1");
  EXPECT_EQ(&a, &b);
  EXPECT_NE(&a, &c);
}

TEST(Kernel, UnknownKernelNameIsNamedInTheError) {
  try {
    Kernel k(test_context(), {"smoke.cl"}, "no_such_kernel");
    FAIL() << "clCreateKernel should fail";
  } catch (const ClError& e) {
    EXPECT_NE(std::string(e.what()).find("CL_INVALID_KERNEL_NAME"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no_such_kernel"), std::string::npos) << e.what();
  }
}

// The kernel family follows $GESTURECL_KERNEL_FAMILY when set, refuses any other value, and
// otherwise comes from the device's properties: PoCL's CPU device (local memory in global
// memory, work-groups preferred in multiples of 8) gets the CPU shape.
TEST(KernelFamily, TheEnvironmentPicksEitherAndABadValueIsRefused) {
  {
    ScopedEnv simt("GESTURECL_KERNEL_FAMILY", "simt");
    Context ctx(select_device_from_env());
    EXPECT_EQ(ctx.kernel_family(), Context::KernelFamily::Simt);
  }
  {
    ScopedEnv cpu("GESTURECL_KERNEL_FAMILY", "cpu");
    Context ctx(select_device_from_env());
    EXPECT_EQ(ctx.kernel_family(), Context::KernelFamily::Cpu);
  }
  ScopedEnv bad("GESTURECL_KERNEL_FAMILY", "gpu");
  Context ctx(select_device_from_env());
  try {
    ctx.kernel_family();
    FAIL() << "'gpu' is not a family";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("GESTURECL_KERNEL_FAMILY='gpu': expected 'cpu' or 'simt'"), std::string::npos)
        << e.what();
  }
}

// A tuning's values shape the kernels where the environment does not: the family, each
// layer's register tile on its own, and the SIMT GEMM's shape; the environment still wins.
TEST(Tuning, ItsValuesReachTheKernelsAndTheEnvironmentOverridesThem) {
  ScopedEnv no_family("GESTURECL_KERNEL_FAMILY", nullptr);
  ScopedEnv no_tile("GESTURECL_REGISTER_TILE", nullptr);
  Tuning t;
  t.set("gemm.family", "simt");
  t.set("gemm.simt_group", "8");
  t.set("gemm.simt_outputs", "2");
  t.set("gemm.simt_local", "1");
  t.set("gemm.simt_depth", "32");
  t.set("lstm.register_tile", "wide");
  t.set("gru.register_tile", "passes");
  t.source = "a test";
  {
    Tuning bn;
    bn.set("batchnorm.features_per_item", "1");
    EXPECT_EQ(Context(select_device_from_env(), bn).batchnorm_features_per_item(), 1);
  }
  Context ctx(select_device_from_env(), t);
  EXPECT_EQ(ctx.gemm_family(), Context::KernelFamily::Simt);
  EXPECT_EQ(ctx.batchnorm_features_per_item(), ctx.kernel_family() == Context::KernelFamily::Simt ? 1 : 16)
      << "not tuned: the device's family decides";
  EXPECT_EQ(ctx.gemm_simt().group, 8);
  EXPECT_EQ(ctx.gemm_simt().outputs, 2);
  EXPECT_EQ(ctx.gemm_simt().depth, 32);
  EXPECT_TRUE(ctx.gemm_simt().local);
  EXPECT_TRUE(ctx.wide_tile(Context::TileUser::Lstm));
  EXPECT_FALSE(ctx.wide_tile(Context::TileUser::Gru));
  EXPECT_EQ(ctx.wide_tile(Context::TileUser::Gemm), ctx.wide_vectors()) << "not tuned: the device's default";
  {
    ScopedEnv cpu("GESTURECL_KERNEL_FAMILY", "cpu");
    ScopedEnv passes("GESTURECL_REGISTER_TILE", "passes");
    Context forced(select_device_from_env(), t);
    EXPECT_EQ(forced.gemm_family(), Context::KernelFamily::Cpu);
    EXPECT_EQ(forced.batchnorm_features_per_item(), 16);
    EXPECT_FALSE(forced.wide_tile(Context::TileUser::Lstm));
  }
  Context defaults(select_device_from_env());
  EXPECT_EQ(defaults.gemm_simt().group, 16);
  EXPECT_EQ(defaults.gemm_simt().outputs, 4);
  EXPECT_EQ(defaults.gemm_simt().local, defaults.device().local_mem_dedicated);
  EXPECT_TRUE(defaults.tuning().empty());
}

TEST(Tuning, AnUnknownParameterOrValueIsRefusedByName) {
  Tuning t;
  try {
    t.set("gemm.simt_group", "12");
    FAIL() << "12 is not a work-group side";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gemm.simt_group = '12': expected one of 8, 16"), std::string::npos) << e.what();
  }
  try {
    t.set("gemm.tile", "8");
    FAIL() << "gemm.tile is not a parameter";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown tuning parameter 'gemm.tile'"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(t.empty());
  EXPECT_EQ(t.describe(), "defaults");
}

TEST(KernelFamily, PoclsCpuDeviceGetsTheCpuShapeAndADedicatedLocalMemoryTheSimtOne) {
  ScopedEnv none("GESTURECL_KERNEL_FAMILY", nullptr);
  Context ctx(select_device_from_env());
  const DeviceInfo& d = ctx.device();
  if (d.type == "GPU" || d.local_mem_dedicated) {
    EXPECT_EQ(ctx.kernel_family(), Context::KernelFamily::Simt) << d.label();
  } else if (d.platform_name == "Portable Computing Language" && d.type == "CPU") {
    EXPECT_EQ(ctx.kernel_family(), Context::KernelFamily::Cpu) << d.label();
  } else {
    GTEST_SKIP() << d.label() << ": decided by its preferred work-group multiple";
  }
}

// Arguments are checked against the kernel: the count (CL_KERNEL_NUM_ARGS), the range a group
// of them is set in, that every one was set before a launch, and their names.
TEST(KernelArguments, ACountThatDiffersFromTheKernelsIsRefusedNamingBoth) {
  Kernel axpy(test_context(), {"smoke.cl"}, "smoke_axpy");  // (n, a, x, y)
  ASSERT_EQ(axpy.num_args(), 4u);
  Buffer<float> x(test_context(), 4), y(test_context(), 4);
  try {
    axpy.args(4, 2.0f, x);
    FAIL() << "three values for four arguments";
  } catch (const BackendError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("smoke_axpy takes 4 arguments"), std::string::npos) << m;
    EXPECT_NE(m.find("the host gives 3"), std::string::npos) << m;
  }
  EXPECT_THROW(axpy.args_from(2, x, y, 1), BackendError) << "arguments 2 .. 4 of 0 .. 3";
  EXPECT_NO_THROW(axpy.args_from(2, x, y));
}

TEST(KernelArguments, ALaunchWithAnArgumentNeverSetNamesIt) {
  Kernel axpy(test_context(), {"smoke.cl"}, "smoke_axpy");
  Buffer<float> x(test_context(), 4), y(test_context(), 4);
  axpy.args_from(2, x, y);
  try {
    axpy.launch(4, 1);
    FAIL() << "n and a were never set";
  } catch (const BackendError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("argument 0"), std::string::npos) << m;
    EXPECT_NE(m.find("never set (2 unset)"), std::string::npos) << m;
    if (!axpy.arg_names().empty()) {
      EXPECT_NE(m.find("argument 0 (n)"), std::string::npos) << m;
    }
  }
}

TEST(KernelArguments, NamesAreTheSourcesAndAHostOutOfStepWithThemIsRefused) {
  Kernel axpy(test_context(), {"smoke.cl"}, "smoke_axpy");
  if (axpy.arg_names().empty()) GTEST_SKIP() << "this driver reports no argument names";
  EXPECT_EQ(axpy.arg_names(), (std::vector<std::string>{"n", "a", "x", "y"}));
  EXPECT_TRUE(axpy.expect_arg_names(0, {"n", "a", "x", "y"}));
  EXPECT_TRUE(axpy.expect_arg_names(2, {"x", "y"}));
  try {
    axpy.expect_arg_names(1, {"a", "y"});
    FAIL() << "argument 2 is x";
  } catch (const BackendError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("smoke_axpy: argument 2 is 'x' in the kernel source, the host binds 'y' there"), std::string::npos)
        << m;
  }
  EXPECT_THROW(axpy.expect_arg_names(3, {"y", "z"}), BackendError) << "past the last argument";
}

TEST(Kernel, LocalSizeAboveTheKernelLimitIsFittedToItAndTheResultIsUnchanged) {
  Kernel axpy(test_context(), {"smoke.cl"}, "smoke_axpy");
  const size_t limit = axpy.max_work_group_size();
  ASSERT_GT(limit, 0u);
  ASSERT_LE(limit, test_context().device().max_work_group_size);
  const Range fitted = axpy.fit_local(Range(limit * 2));
  EXPECT_LE(fitted.total(), limit);
  EXPECT_GE(fitted.total(), 1u);
  EXPECT_EQ(axpy.fit_local(Range(1)).total(), 1u);
  // A 2-D preference shrinks its largest dimension first.
  const Range fitted2 = axpy.fit_local(Range(limit, 4));
  EXPECT_LE(fitted2.total(), limit);
  EXPECT_EQ(fitted2.size[1], std::min<size_t>(4, limit));

  // 37 items in work-groups of twice the limit: fitted, the global rounded up, the tail guarded.
  const int n = 37;
  std::vector<float> xs(n), ys(n);
  for (int i = 0; i < n; ++i) { xs[i] = float(i); ys[i] = 1.0f; }
  Buffer<float> x(test_context(), xs), y(test_context(), ys);
  axpy.args(n, 2.0f, x, y).launch(n, limit * 2);
  const std::vector<float> out = y.download();
  for (int i = 0; i < n; ++i) EXPECT_EQ(out[i], 1.0f + 2.0f * float(i)) << "item " << i;
}

TEST(Kernel, TheWorkGroupCapFromTheEnvironmentLimitsEveryKernelMadeWhileItIsSet) {
  {
    ScopedEnv cap("GESTURECL_MAX_WORK_GROUP_SIZE", "8");
    Kernel axpy(test_context(), {"smoke.cl"}, "smoke_axpy");
    EXPECT_EQ(axpy.max_work_group_size(), 8u);
    EXPECT_EQ(axpy.fit_local(Range(64)).total(), 8u);
    EXPECT_EQ(axpy.fit_local(Range(16, 4)).size[0], 2u);  // 16 x 4 -> 8 x 4 -> 4 x 4 -> 2 x 4
    EXPECT_EQ(axpy.fit_local(Range(16, 4)).size[1], 4u);
    EXPECT_EQ(axpy.fit_local(Range(16, 4)).total(), 8u);
  }
  for (const char* bad : {"0", "-4", "lots", "8x"}) {
    ScopedEnv cap("GESTURECL_MAX_WORK_GROUP_SIZE", bad);
    try {
      Kernel axpy(test_context(), {"smoke.cl"}, "smoke_axpy");
      ADD_FAILURE() << "a cap of '" << bad << "' should be refused";
    } catch (const BackendError& e) {
      EXPECT_NE(std::string(e.what()).find("GESTURECL_MAX_WORK_GROUP_SIZE"), std::string::npos)
          << e.what();
    }
  }
}

TEST(KernelSource, EmbeddedByDefaultAndFromGesturecLKernelDirWhenSet) {
  {
    ScopedEnv no_dir("GESTURECL_KERNEL_DIR", nullptr);
    EXPECT_NE(kernel_source("smoke.cl").find("smoke_axpy"), std::string::npos);
    EXPECT_THROW(kernel_source("no_such_file.cl"), BackendError);
  }
  char dir_template[] = "/tmp/gesturecl_kernels_XXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template;
  { std::ofstream(dir + "/smoke.cl") << "// replaced\n__kernel void other(){}\n"; }
  {
    ScopedEnv with_dir("GESTURECL_KERNEL_DIR", dir.c_str());
    EXPECT_EQ(kernel_source("smoke.cl"), "// replaced\n__kernel void other(){}\n");
    try {
      kernel_source("missing.cl");
      ADD_FAILURE() << "a missing file in GESTURECL_KERNEL_DIR should throw";
    } catch (const BackendError& e) {
      EXPECT_NE(std::string(e.what()).find(dir + "/missing.cl"), std::string::npos) << e.what();
    }
  }
  std::remove((dir + "/smoke.cl").c_str());
  std::remove(dir.c_str());
}

}  // namespace
}  // namespace gesturecl

namespace gesturecl {
namespace {

// The launch profile counts every launch made while it records, per kernel (and per global
// range when asked), with device times that add up to no more than the span; launches before
// and after it are not counted, and a second profile on the same context is refused.
TEST(LaunchProfile, CountsTheLaunchesItRecordsPerKernelAndRange) {
  Context& ctx = test_context();
  const int n = 4096;
  Buffer<float> x(ctx, std::vector<float>(n, 1.0f)), y(ctx, std::vector<float>(n, 0.0f));
  Kernel axpy(ctx, {"smoke.cl"}, "smoke_axpy");
  axpy.args(n, 2.0f, x, y).launch(n, 64);  // before: not counted
  LaunchProfile::Summary by_name, by_range;
  {
    LaunchProfile profile(ctx);
    EXPECT_THROW(LaunchProfile second(ctx), BackendError);
    for (int i = 0; i < 3; ++i) axpy.args(n, 2.0f, x, y).launch(n, 64);
    axpy.args(n / 2, 2.0f, x, y).launch(n / 2, 64);
    by_name = profile.summary();
  }
  axpy.args(n, 2.0f, x, y).launch(n, 64);  // after: not counted
  {
    LaunchProfile profile(ctx, true);
    axpy.args(n, 2.0f, x, y).launch(n, 64);
    axpy.args(n / 2, 2.0f, x, y).launch(n / 2, 64);
    by_range = profile.summary();
  }
  ASSERT_EQ(by_name.kernels.size(), 1u);
  EXPECT_EQ(by_name.kernels[0].name, "smoke_axpy");
  EXPECT_EQ(by_name.kernels[0].launches, 4u);
  EXPECT_EQ(by_name.launches, 4u);
  EXPECT_EQ(by_name.timed, ctx.timestamps_usable());
  if (by_name.timed) {
    EXPECT_GT(by_name.kernel_seconds, 0.0);
    EXPECT_LE(by_name.kernel_seconds, by_name.span_seconds * (1 + 1e-9));
    // Of four launches d0 <= .. <= d3, the median (d1 + d2) / 2 is at least d0 and at most the
    // mean of d1 .. d3 (taking the slowest or the sum would break the second).
    const LaunchProfile::Kernel& k = by_name.kernels[0];
    EXPECT_GT(k.min_seconds, 0.0);
    EXPECT_LE(k.min_seconds, k.median_seconds);
    EXPECT_LE(k.median_seconds * 3, (k.seconds - k.min_seconds) * (1 + 1e-9));
    EXPECT_NE(format_launch_profile(by_name).find("median us"), std::string::npos);
  } else {
    EXPECT_EQ(by_name.kernel_seconds, 0.0);
    EXPECT_NE(format_launch_profile(by_name).find("unusable"), std::string::npos);
  }
  ASSERT_EQ(by_range.kernels.size(), 2u);
  EXPECT_NE(by_range.kernels[0].name, by_range.kernels[1].name);
  EXPECT_NE(format_launch_profile(by_name).find("smoke_axpy"), std::string::npos);
  // y was updated 1 + 4 + 1 + 2 times on its first half: the profile did not change the work.
  EXPECT_EQ(y.download()[0], 16.0f);
}

TEST(Timestamps, UsableOnlyWhenNonZeroOrderedAndTakingTime) {
  EXPECT_TRUE(timestamps_usable(100, 200, 200, 300));
  EXPECT_TRUE(timestamps_usable(100, 200, 250, 250));
  EXPECT_FALSE(timestamps_usable(0, 0, 0, 0));          // rusticl 22.3
  EXPECT_FALSE(timestamps_usable(0, 200, 250, 300));    // one zero
  EXPECT_FALSE(timestamps_usable(100, 90, 200, 300));   // ends before it starts
  EXPECT_FALSE(timestamps_usable(100, 200, 150, 300));  // the second starts before the first ends
  EXPECT_FALSE(timestamps_usable(100, 100, 100, 100));  // no time at all
}

TEST(Timestamps, TheTimerFallsBackToWallTimeWhenTheyAreUnusable) {
  Context& shared = test_context();
  const int n = 1 << 16;
  Buffer<float> x(shared, std::vector<float>(n, 1.0f)), y(shared, std::vector<float>(n, 0.0f));
  Kernel axpy(shared, {"smoke.cl"}, "smoke_axpy");
  const double seconds = measure_seconds(shared, [&] { axpy.args(n, 2.0f, x, y).launch(n, 64); });
  EXPECT_GT(seconds, 0.0);
  EXPECT_LT(seconds, 60.0);

  ScopedEnv ignore("GESTURECL_IGNORE_TIMESTAMPS", "1");
  Context ctx(shared.device());
  EXPECT_FALSE(ctx.timestamps_usable());
  Buffer<float> a(ctx, std::vector<float>(n, 1.0f)), b(ctx, std::vector<float>(n, 0.0f));
  Kernel k(ctx, {"smoke.cl"}, "smoke_axpy");
  const double wall = measure_seconds(ctx, [&] { k.args(n, 2.0f, a, b).launch(n, 64); });
  EXPECT_GT(wall, 0.0);
  EXPECT_EQ(b.download()[n - 1], 2.0f);  // the work ran, and had finished when the timer stopped
  LaunchProfile profile(ctx);
  k.args(n, 2.0f, a, b).launch(n, 64);
  const LaunchProfile::Summary s = profile.summary();
  EXPECT_FALSE(s.timed);
  EXPECT_EQ(s.launches, 1u);
}

// The build-option probes below: kernel `probe(y, x)` of `program`, one work-item per element
// of kProbeInput; returns y.
const std::vector<float> kProbeInput{0.0f, 1.0f, -2.0f, 0.25f};
std::vector<float> run_probe(Context& ctx, const cl::Program& program) {
  Kernel k = Kernel::from_program(ctx, program, "probe");
  Buffer<float> xb(ctx, kProbeInput), yb(ctx, kProbeInput.size());
  k.args(yb, xb).launch(kProbeInput.size(), 1);
  return yb.download();
}

// The kernels' multiply-adds are fma() where the device reports fused multiply-add, mad() where
// fma() would be emulated (context.cpp), and GESTURECL_FMA computes a * b + c either way.
TEST(FusedMultiplyAdd, FollowsTheDeviceFpConfig) {
  Context& ctx = test_context();
  const cl_device_fp_config config =
      ctx.device().device.getInfo<CL_DEVICE_SINGLE_FP_CONFIG>();
  EXPECT_EQ(ctx.device().fp32_fma, (config & CL_FP_FMA) != 0);
  const std::string expected = ctx.device().fp32_fma ? "-DGESTURECL_FMA=fma" : "-DGESTURECL_FMA=mad";
  EXPECT_NE(ctx.build_options().find(expected), std::string::npos) << ctx.build_options();

  cl::Program program = ctx.build_source(
      "fma probe", "__kernel void probe(__global float* y, __global const float* x) {\n"
                   "  const int i = get_global_id(0);\n"
                   "  y[i] = GESTURECL_FMA(x[i], 3.0f, 0.5f);\n"
                   "}\n");
  const std::vector<float> x = kProbeInput, y = run_probe(ctx, program);
  for (size_t i = 0; i < x.size(); ++i) EXPECT_EQ(y[i], x[i] * 3.0f + 0.5f) << i;
}

// The LSTM's steps prefetch with __builtin_prefetch only on PoCL's CPU device, where clang
// compiles to native code (rnn.cl, RNN_PREFETCH); a hint never changes what a kernel computes.
TEST(NativePrefetch, FollowsThePlatform) {
  Context& ctx = test_context();
  const DeviceInfo& d = ctx.device();
  EXPECT_EQ(d.native_prefetch, d.platform_name == "Portable Computing Language" && d.type == "CPU");
  const std::string expected =
      d.native_prefetch ? "-DGESTURECL_NATIVE_PREFETCH=1" : "-DGESTURECL_NATIVE_PREFETCH=0";
  EXPECT_NE(ctx.build_options().find(expected), std::string::npos) << ctx.build_options();

  cl::Program program = ctx.build_source(
      "prefetch probe", "__kernel void probe(__global float* y, __global const float* x) {\n"
                        "  const int i = get_global_id(0);\n"
                        "#if GESTURECL_NATIVE_PREFETCH\n"
                        "  __builtin_prefetch(x + i);\n"
                        "#endif\n"
                        "  y[i] = 2.0f * x[i];\n"
                        "}\n");
  const std::vector<float> x = kProbeInput, y = run_probe(ctx, program);
  for (size_t i = 0; i < x.size(); ++i) EXPECT_EQ(y[i], 2.0f * x[i]) << i;
}

TEST(RegisterTile, FollowsTheDeviceWidthUnlessOverridden) {
  const DeviceInfo& device = test_context().device();
  {
    ScopedEnv unset("GESTURECL_REGISTER_TILE", nullptr);
    Context ctx(device);
    EXPECT_EQ(ctx.wide_vectors(), device.native_float_width >= 16) << device.native_float_width;
  }
  {
    ScopedEnv wide("GESTURECL_REGISTER_TILE", "wide");
    Context ctx(device);
    EXPECT_TRUE(ctx.wide_vectors());
    for (auto user : {Context::TileUser::Gemm, Context::TileUser::Lstm, Context::TileUser::Gru}) {
      EXPECT_TRUE(ctx.wide_tile(user));
      EXPECT_EQ(ctx.tile_option(user), "-DGESTURECL_WIDE_VECTORS=1");
    }
  }
  {
    ScopedEnv passes("GESTURECL_REGISTER_TILE", "passes");
    Context ctx(device);
    EXPECT_FALSE(ctx.wide_vectors());
    for (auto user : {Context::TileUser::Gemm, Context::TileUser::Lstm, Context::TileUser::Gru}) {
      EXPECT_FALSE(ctx.wide_tile(user));
      EXPECT_EQ(ctx.tile_option(user), "-DGESTURECL_WIDE_VECTORS=0");
    }
  }
  ScopedEnv bad("GESTURECL_REGISTER_TILE", "narrow");
  try {
    Context ctx(device);
    FAIL() << "GESTURECL_REGISTER_TILE=narrow was accepted";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("GESTURECL_REGISTER_TILE='narrow'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gesturecl
