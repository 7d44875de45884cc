// Conformance with PyTorch (Debian's python3-torch, float64, run with /usr/bin/python3): the
// same weights and inputs give the same outputs, final states, input gradients and weight
// gradients for LSTM, BiLSTM and GRU. Tensors pass through safetensors files; the PyTorch side
// is tests/torch/rnn_conformance.py. Skipped, with the reason, where python3-torch is missing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "nn/layers/gru.hpp"
#include "nn/layers/lstm.hpp"
#include "io/safetensors.hpp"
#include "tests/rnn_test_util.hpp"
#include "tests/test_context.hpp"
#include "tests/test_files.hpp"


namespace gesturecl {
namespace {

using namespace testing;
using reference::RnnShape;

const char* kPython = "/usr/bin/python3";

bool torch_available() {
  const std::string cmd = std::string(kPython) + " -c 'import torch' >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

io::Tensor tensor(std::vector<long> shape, const std::vector<double>& v) { return {std::move(shape), v, "F64"}; }
std::vector<double> grab(const Buffer<float>& b, size_t n) {
  std::vector<double> v = to_double(b.download());
  v.resize(n);
  return v;
}

// Runs the PyTorch side on `in` and returns its results.
io::TensorFile run_torch(const std::string& kind, const io::TensorFile& in) {
  char dir_template[] = "/tmp/gesturecl_torch_XXXXXX";
  if (mkdtemp(dir_template) == nullptr) throw std::runtime_error("mkdtemp failed");
  const std::string dir = dir_template, in_path = dir + "/in.safetensors", out_path = dir + "/out.safetensors";
  io::write_safetensors(in_path, in);
  const std::string cmd = std::string(kPython) + " " + GESTURECL_SOURCE_DIR +
                          "/tests/torch/rnn_conformance.py " + kind + " " + in_path + " " + out_path;
  const int rc = std::system(cmd.c_str());
  if (rc != 0) throw std::runtime_error("the PyTorch script failed (" + std::to_string(rc) + "): " + cmd);
  io::TensorFile out = io::read_safetensors(out_path);
  std::remove(in_path.c_str());
  std::remove(out_path.c_str());
  std::remove(dir.c_str());
  return out;
}

void add_params(io::TensorFile& f, const std::string& suffix, const reference::RnnParams& p, int G, const RnnShape& s) {
  f.tensors["weight_ih_l0" + suffix] = tensor({G * s.H, s.I}, p.w_ih);
  f.tensors["weight_hh_l0" + suffix] = tensor({G * s.H, s.H}, p.w_hh);
  f.tensors["bias_ih_l0" + suffix] = tensor({G * s.H}, p.b_ih);
  f.tensors["bias_hh_l0" + suffix] = tensor({G * s.H}, p.b_hh);
}

void expect_grads(const io::TensorFile& torch, const std::string& suffix, const nn::Recurrent& layer, Tolerance tol) {
  const auto& t = torch.tensors;
  EXPECT_TRUE(all_close("weight_ih" + suffix, layer.weight_ih.grad.download(), t.at("grad.weight_ih_l0" + suffix).values, tol));
  EXPECT_TRUE(all_close("weight_hh" + suffix, layer.weight_hh.grad.download(), t.at("grad.weight_hh_l0" + suffix).values, tol));
  EXPECT_TRUE(all_close("bias_ih" + suffix, layer.bias_ih.grad.download(), t.at("grad.bias_ih_l0" + suffix).values, tol));
  EXPECT_TRUE(all_close("bias_hh" + suffix, layer.bias_hh.grad.download(), t.at("grad.bias_hh_l0" + suffix).values, tol));
}

const std::vector<RnnShape> kShapes = {{20, 3, 7, 33}, {100, 4, 16, 24}};

class TorchConformance : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!torch_available()) GTEST_SKIP() << "python3-torch is not installed for /usr/bin/python3 (scripts/install-deps.sh installs it)";
  }
};

TEST_F(TorchConformance, Lstm) {
  Context& ctx = test_context();
  for (const RnnShape& s : kShapes) {
    const size_t TBH = size_t(s.T) * s.B * s.H, BH = size_t(s.B) * s.H, TBI = size_t(s.T) * s.B * s.I;
    const auto p = random_rnn_params(s, 4, 61);
    const auto x = random_values(TBI, 62), h0 = random_values(BH, 63), c0 = random_values(BH, 64);
    const auto dout = random_values(TBH, 65), dh_n = random_values(BH, 66), dc_n = random_values(BH, 67);
    nn::Lstm lstm(ctx, "lstm", s.I, s.H);
    upload_params(lstm, p);
    Buffer<float> xd(ctx, to_float(x)), h0d(ctx, to_float(h0)), c0d(ctx, to_float(c0)), out(ctx, TBH);
    Buffer<float> doutd(ctx, to_float(dout)), dhnd(ctx, to_float(dh_n)), dcnd(ctx, to_float(dc_n));
    Buffer<float> dx(ctx, TBI), dh0(ctx, BH), dc0(ctx, BH);
    lstm.forward(xd, s.T, s.B, {&out, s.H, 0}, &h0d, &c0d, false);
    lstm.backward({&doutd, s.H, 0}, &dhnd, &dcnd, &dx, false, &dh0, &dc0);

    io::TensorFile in;
    add_params(in, "", p, 4, s);
    in.tensors["x"] = tensor({s.T, s.B, s.I}, x);
    in.tensors["h0"] = tensor({1, s.B, s.H}, h0);
    in.tensors["c0"] = tensor({1, s.B, s.H}, c0);
    in.tensors["dout"] = tensor({s.T, s.B, s.H}, dout);
    in.tensors["dh_n"] = tensor({1, s.B, s.H}, dh_n);
    in.tensors["dc_n"] = tensor({1, s.B, s.H}, dc_n);
    const io::TensorFile torch = run_torch("lstm", in);
    const Tolerance tol = grad_tolerance(s);
    SCOPED_TRACE("T=" + std::to_string(s.T) + " H=" + std::to_string(s.H));
    EXPECT_TRUE(all_close("out", out.download(), torch.tensors.at("out").values, kFloatTolerance));
    EXPECT_TRUE(all_close("h_n", to_float(grab(lstm.h_n(), BH)), torch.tensors.at("h_n").values, kFloatTolerance));
    EXPECT_TRUE(all_close("c_n", to_float(grab(lstm.c_n(), BH)), torch.tensors.at("c_n").values, kFloatTolerance));
    EXPECT_TRUE(all_close("dx", dx.download(), torch.tensors.at("dx").values, tol));
    EXPECT_TRUE(all_close("dh0", dh0.download(), torch.tensors.at("dh0").values, tol));
    EXPECT_TRUE(all_close("dc0", dc0.download(), torch.tensors.at("dc0").values, tol));
    expect_grads(torch, "", lstm, tol);
  }
}

TEST_F(TorchConformance, BiLstm) {
  Context& ctx = test_context();
  for (const RnnShape& s : kShapes) {
    const size_t TB2H = size_t(s.T) * s.B * 2 * s.H, BH = size_t(s.B) * s.H, TBI = size_t(s.T) * s.B * s.I;
    const auto pf = random_rnn_params(s, 4, 71), pr = random_rnn_params(s, 4, 72);
    const auto x = random_values(TBI, 73), dout = random_values(TB2H, 74);
    const auto dh_f = random_values(BH, 75), dh_r = random_values(BH, 76);
    nn::BiLstm bilstm(ctx, "bilstm", s.I, s.H);
    upload_params(bilstm.forward_direction(), pf);
    upload_params(bilstm.reverse_direction(), pr);
    Buffer<float> xd(ctx, to_float(x)), out(ctx, TB2H), doutd(ctx, to_float(dout));
    Buffer<float> dhf(ctx, to_float(dh_f)), dhr(ctx, to_float(dh_r)), dx(ctx, TBI);
    bilstm.forward(xd, s.T, s.B, out, false);
    bilstm.backward(&doutd, &dhf, &dhr, &dx);

    io::TensorFile in;
    add_params(in, "", pf, 4, s);
    add_params(in, "_reverse", pr, 4, s);
    in.tensors["x"] = tensor({s.T, s.B, s.I}, x);
    in.tensors["dout"] = tensor({s.T, s.B, 2 * s.H}, dout);
    std::vector<double> dh_n = dh_f;
    dh_n.insert(dh_n.end(), dh_r.begin(), dh_r.end());  // PyTorch h_n: (2, B, H), forward first
    in.tensors["dh_n"] = tensor({2, s.B, s.H}, dh_n);
    const io::TensorFile torch = run_torch("bilstm", in);
    std::vector<float> h_n = to_float(grab(bilstm.forward_direction().h_n(), BH));
    const std::vector<float> h_r = to_float(grab(bilstm.reverse_direction().h_n(), BH));
    h_n.insert(h_n.end(), h_r.begin(), h_r.end());
    const Tolerance tol = grad_tolerance(s);
    SCOPED_TRACE("T=" + std::to_string(s.T) + " H=" + std::to_string(s.H));
    EXPECT_TRUE(all_close("out", out.download(), torch.tensors.at("out").values, kFloatTolerance));
    EXPECT_TRUE(all_close("h_n", h_n, torch.tensors.at("h_n").values, kFloatTolerance));
    EXPECT_TRUE(all_close("dx", dx.download(), torch.tensors.at("dx").values, tol));
    expect_grads(torch, "", bilstm.forward_direction(), tol);
    expect_grads(torch, "_reverse", bilstm.reverse_direction(), tol);
  }
}

TEST_F(TorchConformance, Gru) {
  Context& ctx = test_context();
  for (const RnnShape& s : kShapes) {
    const size_t TBH = size_t(s.T) * s.B * s.H, BH = size_t(s.B) * s.H, TBI = size_t(s.T) * s.B * s.I;
    const auto p = random_rnn_params(s, 3, 81);
    const auto x = random_values(TBI, 82), h0 = random_values(BH, 83);
    const auto dout = random_values(TBH, 84), dh_n = random_values(BH, 85);
    nn::Gru gru(ctx, "gru", s.I, s.H);
    upload_params(gru, p);
    Buffer<float> xd(ctx, to_float(x)), h0d(ctx, to_float(h0)), out(ctx, TBH);
    Buffer<float> doutd(ctx, to_float(dout)), dhnd(ctx, to_float(dh_n)), dx(ctx, TBI), dh0(ctx, BH);
    gru.forward(xd, s.T, s.B, {&out, s.H, 0}, &h0d, false);
    gru.backward({&doutd, s.H, 0}, &dhnd, &dx, false, &dh0);

    io::TensorFile in;
    add_params(in, "", p, 3, s);
    in.tensors["x"] = tensor({s.T, s.B, s.I}, x);
    in.tensors["h0"] = tensor({1, s.B, s.H}, h0);
    in.tensors["dout"] = tensor({s.T, s.B, s.H}, dout);
    in.tensors["dh_n"] = tensor({1, s.B, s.H}, dh_n);
    const io::TensorFile torch = run_torch("gru", in);
    const Tolerance tol = grad_tolerance(s);
    SCOPED_TRACE("T=" + std::to_string(s.T) + " H=" + std::to_string(s.H));
    EXPECT_TRUE(all_close("out", out.download(), torch.tensors.at("out").values, kFloatTolerance));
    EXPECT_TRUE(all_close("h_n", to_float(grab(gru.h_n(), BH)), torch.tensors.at("h_n").values, kFloatTolerance));
    EXPECT_TRUE(all_close("dx", dx.download(), torch.tensors.at("dx").values, tol));
    EXPECT_TRUE(all_close("dh0", dh0.download(), torch.tensors.at("dh0").values, tol));
    expect_grads(torch, "", gru, tol);
  }
}

}  // namespace
}  // namespace gesturecl
