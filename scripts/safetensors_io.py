"""Minimal safetensors reader/writer for gesturecl's scripts (F32 and F64 only).

Debian 12 has no python3-safetensors; the format is small enough to read with struct and json:
an 8-byte little-endian header length, a JSON header, then the raw tensor bytes.
"""
import json
import os
import struct

import torch

_DTYPES = {"F32": (torch.float32, 4), "F64": (torch.float64, 8)}


def load(path):
    """The tensors of a file, as float64, by name."""
    return load_with_metadata(path)[0]


def load_with_metadata(path):
    """(tensors as float64 by name, the string metadata)."""
    with open(path, "rb") as f:
        data = f.read()
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8:8 + n])
    metadata = header.pop("__metadata__", None) or {}
    body = data[8 + n:]
    out = {}
    for name, entry in header.items():
        dtype, _ = _DTYPES[entry["dtype"]]
        begin, end = entry["data_offsets"]
        t = torch.frombuffer(bytearray(body[begin:end]), dtype=dtype)
        out[name] = t.reshape(entry["shape"]).to(torch.float64)
    return out, metadata


def save(path, tensors):
    header, blobs, offset = {}, [], 0
    for name, t in tensors.items():
        raw = t.detach().to(torch.float64).contiguous().numpy().tobytes()
        header[name] = {"dtype": "F64", "shape": list(t.shape), "data_offsets": [offset, offset + len(raw)]}
        blobs.append(raw)
        offset += len(raw)
    text = json.dumps(header).encode()
    text += b" " * ((8 - len(text) % 8) % 8)
    with open(path + ".tmp", "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for raw in blobs:
            f.write(raw)
    os.replace(path + ".tmp", path)
