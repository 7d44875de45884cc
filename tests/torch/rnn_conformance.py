"""PyTorch (float64) side of the LSTM / BiLSTM / GRU conformance test.

usage: /usr/bin/python3 rnn_conformance.py KIND IN.safetensors OUT.safetensors
KIND is lstm, bilstm or gru. IN holds the layer's parameters under PyTorch's names
(weight_ih_l0, ..., *_reverse), x (T, B, I), and the output gradients dout, dh_n (and dc_n);
for lstm and gru also h0 (and c0). OUT receives out, h_n (c_n), dx, dh0 (dc0) and the gradient
of every parameter as grad.<name>. The loss is sum(out * dout) + sum(h_n * dh_n) (+ c_n * dc_n),
so its gradients are the vector-Jacobian products the C++ side computes.
"""
import sys

import torch

sys.path.insert(0, __import__("os").path.join(__import__("os").path.dirname(__file__), "..", "..", "scripts"))
import safetensors_io  # noqa: E402


def main():
    kind, src, dst = sys.argv[1:4]
    t = safetensors_io.load(src)
    x = t["x"].clone().requires_grad_(True)
    _, _, input_size = x.shape
    hidden = t["weight_hh_l0"].shape[1]
    cls = torch.nn.GRU if kind == "gru" else torch.nn.LSTM
    layer = cls(input_size, hidden, bidirectional=(kind == "bilstm")).double()
    with torch.no_grad():
        for name, p in layer.named_parameters():
            p.copy_(t[name])
    result = {}
    if kind == "bilstm":
        out, (h_n, c_n) = layer(x)
        loss = (out * t["dout"]).sum() + (h_n * t["dh_n"]).sum()
    elif kind == "lstm":
        h0 = t["h0"].clone().requires_grad_(True)
        c0 = t["c0"].clone().requires_grad_(True)
        out, (h_n, c_n) = layer(x, (h0, c0))
        loss = (out * t["dout"]).sum() + (h_n * t["dh_n"]).sum() + (c_n * t["dc_n"]).sum()
        result["c_n"] = c_n
    else:
        h0 = t["h0"].clone().requires_grad_(True)
        out, h_n = layer(x, h0)
        loss = (out * t["dout"]).sum() + (h_n * t["dh_n"]).sum()
    loss.backward()
    result.update({"out": out, "h_n": h_n, "dx": x.grad})
    if kind != "bilstm":
        result["dh0"] = h0.grad
    if kind == "lstm":
        result["dc0"] = c0.grad
    for name, p in layer.named_parameters():
        result["grad." + name] = p.grad
    safetensors_io.save(dst, result)


if __name__ == "__main__":
    main()
