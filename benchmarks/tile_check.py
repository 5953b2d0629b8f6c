"""How long and how much memory the scene check of a large tile takes (issue 15: a 20000 x
20000 px tile took 3.1 GB and 10 s, because the whole raster was read for its CRS).

    .venv/bin/python -m benchmarks.tile_check [--size 20000]

Writes tiled, compressed GeoTIFFs of that size (random 256 px blocks, so they are not all
zeros), RGB and RGBA (an alpha band, as orthophotos have), then measures each in fresh
processes: the scene check (``inspect_satellite``: the header, and a sample of the mask's
blocks where there is a mask) and the full read the placement search does
(``load_satellite``). Appends one record to benchmarks/results/tile_check.jsonl.
"""

import argparse
import datetime
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import rasterio
from rasterio.transform import from_origin
from rasterio.windows import Window

from benchmarks.common import REPO, append_record, machine

MEASURE = """
import resource, sys, time
from wrivinder.satellite import {fn}
t = time.perf_counter(); {fn}(sys.argv[1]); s = time.perf_counter() - t
print(s, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
"""


def write_tile(path: Path, size: int, alpha: bool) -> None:
    rng = np.random.default_rng(0)
    block = rng.integers(0, 255, (4 if alpha else 3, 256, 256), dtype=np.uint8)
    if alpha:
        block[3, :, :64] = 0  # a quarter of every block unseen
        block[3, :, 64:] = 255
    with rasterio.open(path, "w", driver="GTiff", width=size, height=size, count=len(block), dtype="uint8",
                       crs="EPSG:32616", transform=from_origin(600000, 4322000, 0.3, 0.3), tiled=True,
                       blockxsize=256, blockysize=256, compress="deflate", photometric="RGB",
                       **({"alpha": "YES"} if alpha else {})) as ds:
        for row in range(0, size, 256):
            for col in range(0, size, 256):
                w, h = min(256, size - col), min(256, size - row)
                ds.write(block[:, :h, :w], window=Window(col, row, w, h))


def measure(fn: str, path: Path) -> dict:
    done = subprocess.run([sys.executable, "-c", MEASURE.format(fn=fn), str(path)], capture_output=True, text=True,
                          check=True, cwd=REPO, env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"})
    seconds, peak_mib = (float(v) for v in done.stdout.split()[-2:])
    return {"seconds": round(seconds, 2), "peak_rss_mib": round(peak_mib, 1)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=20000)
    args = parser.parse_args()
    record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "machine": machine(),
              "size_px": args.size}
    with tempfile.TemporaryDirectory() as tmp:
        for kind in ("rgb", "rgba"):
            path = Path(tmp) / f"{kind}.tif"
            write_tile(path, args.size, kind == "rgba")
            record[kind] = {"file_mib": round(path.stat().st_size / 2 ** 20, 1),
                            "scene_check": measure("inspect_satellite", path),
                            "full_read": measure("load_satellite", path)}
            path.unlink()
    append_record("tile_check.jsonl", record)
    print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
