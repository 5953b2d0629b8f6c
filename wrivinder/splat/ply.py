"""The standard 3DGS PLY layout, read and written with numpy (binary little-endian).

x y z nx ny nz f_dc_0..2 f_rest_0..(3K-4) opacity scale_0..2 rot_0..3: logit opacity,
log scales, wxyz quaternion, f_rest stored channel-major as the reference code does, so
common splat viewers load the file."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io import atomic_path


@dataclass
class GaussianCloud:
    means: np.ndarray  # (N, 3)
    sh: np.ndarray  # (N, K, 3), K = (degree + 1)^2; sh[:, 0] is f_dc
    logit_opacities: np.ndarray  # (N,)
    log_scales: np.ndarray  # (N, 3)
    quats: np.ndarray  # (N, 4) wxyz

    def __len__(self):
        return len(self.means)


def _fields(k: int) -> list[str]:
    return (["x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"]
            + [f"f_rest_{i}" for i in range(3 * (k - 1))]
            + ["opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"])


def write_ply(path, cloud: GaussianCloud) -> None:
    n, k, _ = cloud.sh.shape
    names = _fields(k)
    data = np.zeros(n, dtype=[(name, "<f4") for name in names])
    for i, axis in enumerate("xyz"):
        data[axis] = cloud.means[:, i]
    for c in range(3):
        data[f"f_dc_{c}"] = cloud.sh[:, 0, c]
    rest = np.transpose(cloud.sh[:, 1:, :], (0, 2, 1)).reshape(n, -1)  # channel-major
    for i in range(rest.shape[1]):
        data[f"f_rest_{i}"] = rest[:, i]
    data["opacity"] = cloud.logit_opacities
    for i in range(3):
        data[f"scale_{i}"] = cloud.log_scales[:, i]
    for i in range(4):
        data[f"rot_{i}"] = cloud.quats[:, i]
    header = "ply\nformat binary_little_endian 1.0\n" + f"element vertex {n}\n" + "".join(
        f"property float {name}\n" for name in names) + "end_header\n"
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fh.write(header.encode("ascii"))
        fh.write(data.tobytes())


def read_ply(path) -> GaussianCloud:
    path = Path(path)
    raw = path.read_bytes()
    end = raw.find(b"end_header\n")
    if not raw.startswith(b"ply") or end < 0:
        raise InputError(path, "not a PLY file")
    lines = raw[:end].decode("ascii", "replace").splitlines()
    if "format binary_little_endian 1.0" not in lines:
        raise InputError(path, "only binary little-endian PLY splats are supported")
    n = next(int(line.split()[2]) for line in lines if line.startswith("element vertex"))
    types = {"float": "<f4", "double": "<f8", "uchar": "u1", "int": "<i4"}
    props = [(line.split()[2], types[line.split()[1]]) for line in lines if line.startswith("property")]
    data = np.frombuffer(raw, dtype=props, count=n, offset=end + len(b"end_header\n"))
    names = set(data.dtype.names)
    missing = [f for f in ("x", "f_dc_0", "opacity", "scale_0", "rot_0") if f not in names]
    if missing:
        raise InputError(path, f"not a 3DGS splat PLY: no {missing}")
    n_rest = sum(1 for f in names if f.startswith("f_rest_"))
    k = 1 + n_rest // 3
    sh = np.zeros((n, k, 3), np.float32)
    sh[:, 0] = np.stack([data[f"f_dc_{c}"] for c in range(3)], -1)
    if n_rest:
        rest = np.stack([data[f"f_rest_{i}"] for i in range(n_rest)], -1).reshape(n, 3, k - 1)
        sh[:, 1:] = np.transpose(rest, (0, 2, 1))
    return GaussianCloud(
        means=np.stack([data[a] for a in "xyz"], -1).astype(np.float32), sh=sh,
        logit_opacities=np.asarray(data["opacity"], np.float32),
        log_scales=np.stack([data[f"scale_{i}"] for i in range(3)], -1).astype(np.float32),
        quats=np.stack([data[f"rot_{i}"] for i in range(4)], -1).astype(np.float32))
