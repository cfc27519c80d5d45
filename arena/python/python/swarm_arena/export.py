"""Exporting a policy for the ``mlp`` strategy plugin: safetensors weights plus a JSON manifest.

Numpy only (no torch, no safetensors package): the safetensors format is an 8-byte little-endian
header length, a JSON header naming each tensor's dtype, shape and byte range, then the raw
little-endian data. A PyTorch ``nn.Linear`` stack exports with
``export_mlp(path, [(l.weight.detach().numpy(), l.bias.detach().numpy()) for l in linears])``.
"""

from __future__ import annotations

import json
import os
import struct
from typing import Sequence

import numpy as np

from ._core import ACTION_DIM, OBS_DIM, OBS_LAYOUT_VERSION

FORMAT = "swarm-arena-mlp"
FORMAT_VERSION = 1
HIDDEN = ("relu", "tanh", "identity")
OUTPUT = ("tanh", "identity")


def _manifest_path(path: str | os.PathLike) -> str:
    root, _ = os.path.splitext(os.fspath(path))
    return root + ".json"


def _write_safetensors(path: str, tensors: dict[str, np.ndarray]) -> None:
    header: dict = {}
    offset = 0
    blobs = []
    for name, t in tensors.items():
        data = np.ascontiguousarray(t, dtype="<f4").tobytes()
        header[name] = {
            "dtype": "F32",
            "shape": list(t.shape),
            "data_offsets": [offset, offset + len(data)],
        }
        offset += len(data)
        blobs.append(data)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for b in blobs:
            f.write(b)


def _read_safetensors(path: str) -> dict[str, np.ndarray]:
    with open(path, "rb") as f:
        raw = f.read()
    (n,) = struct.unpack("<Q", raw[:8])
    header = json.loads(raw[8 : 8 + n])
    body = raw[8 + n :]
    out = {}
    for name, spec in header.items():
        if name == "__metadata__":
            continue
        if spec["dtype"] != "F32":
            raise ValueError(f"{path}: tensor {name} is {spec['dtype']}; only F32 is read here")
        a, b = spec["data_offsets"]
        out[name] = np.frombuffer(body[a:b], dtype="<f4").reshape(spec["shape"]).copy()
    return out


def export_mlp(
    path: str | os.PathLike,
    layers: Sequence[tuple[np.ndarray, np.ndarray]],
    activation: str = "relu",
    output_activation: str = "tanh",
) -> str:
    """Writes ``layers`` — ``(W, b)`` pairs, ``W`` of shape ``(out, in)`` as in PyTorch's
    ``nn.Linear`` — to ``path`` (``.safetensors``) and the manifest beside it (``.json``), and
    returns the manifest's path. The first layer takes ``OBS_DIM`` inputs, the last gives
    ``ACTION_DIM`` outputs; ``activation`` follows every layer but the last, ``output_activation``
    the last. Play it with ``arena match --blue mlp --blue-config 'model = "PATH"'``."""
    if activation not in HIDDEN:
        raise ValueError(f"activation must be one of {HIDDEN}, not {activation!r}")
    if output_activation not in OUTPUT:
        raise ValueError(f"output_activation must be one of {OUTPUT}, not {output_activation!r}")
    if not layers:
        raise ValueError("a policy needs at least one layer")
    path = os.fspath(path)
    tensors: dict[str, np.ndarray] = {}
    specs = []
    width = OBS_DIM
    for i, (w, b) in enumerate(layers):
        w = np.asarray(w, dtype=np.float32)
        b = np.asarray(b, dtype=np.float32)
        if w.ndim != 2 or w.shape[1] != width or b.shape != (w.shape[0],):
            raise ValueError(
                f"layer {i}: W must be (out, {width}) and b (out,), got {w.shape} and {b.shape}"
            )
        width = w.shape[0]
        tensors[f"layers.{i}.weight"] = w
        tensors[f"layers.{i}.bias"] = b
        specs.append(
            {"weight": f"layers.{i}.weight", "bias": f"layers.{i}.bias", "shape": list(w.shape)}
        )
    if width != ACTION_DIM:
        raise ValueError(f"the last layer must output {ACTION_DIM} values, not {width}")
    _write_safetensors(path, tensors)
    manifest = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "obs_layout_version": OBS_LAYOUT_VERSION,
        "input_dim": OBS_DIM,
        "output_dim": ACTION_DIM,
        "activation": activation,
        "output_activation": output_activation,
        "layers": specs,
    }
    mpath = _manifest_path(path)
    with open(mpath, "w") as f:
        json.dump(manifest, f, indent=2)
    return mpath


def _act(name: str, x: np.ndarray) -> np.ndarray:
    if name == "relu":
        return np.maximum(x, np.float32(0.0))
    if name == "tanh":
        return np.tanh(x)
    return x


class MlpPolicy:
    """An exported policy read back: ``policy(obs)`` maps ``(..., OBS_DIM)`` observations to
    ``(..., ACTION_DIM)`` actions with numpy matrix products; ``policy.exact(obs)`` computes the
    way the ``mlp`` plugin does (float32, bias first, then the products in input order), which
    gives the plugin's bits for ``relu``/``identity`` activations."""

    def __init__(self, layers, activation: str, output_activation: str):
        self.layers = [(np.asarray(w, np.float32), np.asarray(b, np.float32)) for w, b in layers]
        self.activation = activation
        self.output_activation = output_activation

    def _name(self, i: int) -> str:
        return self.output_activation if i + 1 == len(self.layers) else self.activation

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float32)
        for i, (w, b) in enumerate(self.layers):
            x = _act(self._name(i), x @ w.T + b)
        return x

    def exact(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float32)
        for i, (w, b) in enumerate(self.layers):
            acc = np.broadcast_to(b, x.shape[:-1] + b.shape).copy()
            for j in range(w.shape[1]):
                acc += w[:, j] * x[..., j : j + 1]
            x = _act(self._name(i), acc)
        return x


def load_mlp(path: str | os.PathLike) -> MlpPolicy:
    """Reads a policy written by :func:`export_mlp` (or any tool writing the same manifest)."""
    path = os.fspath(path)
    with open(_manifest_path(path)) as f:
        m = json.load(f)
    if m.get("format") != FORMAT or m.get("obs_layout_version") != OBS_LAYOUT_VERSION:
        raise ValueError(
            f"{path}: not a {FORMAT} model for observation layout v{OBS_LAYOUT_VERSION}"
        )
    t = _read_safetensors(path)
    layers = [(t[s["weight"]], t[s["bias"]]) for s in m["layers"]]
    return MlpPolicy(layers, m["activation"], m["output_activation"])
