"""What every benchmark needs: the repository, its config and scene registry, the machine it ran
on, the commit, where a scene's run lives and where records go.

Benchmarks run from the repository root as modules (``python -m benchmarks.sfm_benchmark``),
so they import the library as installed or checked out, without touching ``sys.path``."""

import json
import os
import platform
import resource
import subprocess
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
import pycolmap

from wrivinder.config import WorkflowSettings, read_config, workflow_settings
from wrivinder.handoff.run_files import RunFiles
from wrivinder.registry import SceneRegistry
from wrivinder.sfm.features import extraction_options

REPO = Path(__file__).resolve().parents[1]
RECORDS = REPO / "benchmarks" / "results"  # the measured figures, one JSON line per record


def config() -> dict:
    """config.yaml as the workflow reads it when run from the repository root."""
    return read_config(REPO / "config.yaml")


def settings(values: dict | None = None) -> WorkflowSettings:
    """Every stage's settings from ``values`` (default: config.yaml's)."""
    return workflow_settings(config() if values is None else values)


def registry(values: dict | None = None) -> SceneRegistry:
    return SceneRegistry.from_config(config() if values is None else values, REPO)


def scene_dir(scene: str, values: dict | None = None) -> Path:
    """The scene folder as the workflow sees it when run from the repository root."""
    root = registry(values).root(scene)
    return root if root.is_absolute() else REPO / root


def run_files(scene: str) -> RunFiles:
    """The files ``snakemake`` run from the repository root writes for the scene (``results/{scene}``)."""
    return RunFiles(str(REPO / "results" / scene))


def machine() -> dict:
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor())
    mem_gib = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2 ** 30
    return {"cpu": cpu, "cores": os.cpu_count(), "memory_gib": round(mem_gib, 1), "python": platform.python_version(),
            "pycolmap": pycolmap.__version__}


def cpu_clock() -> tuple[float, int, int]:
    """This process's CPU seconds so far (all its threads), and the machine's stolen and total
    CPU ticks (``/proc/stat``), for ``cpu_use``."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    ticks = [int(v) for v in Path("/proc/stat").read_text().splitlines()[0].split()[1:9]]
    return usage.ru_utime + usage.ru_stime, ticks[7], sum(ticks)


def cpu_use(since: tuple[float, int, int]) -> dict:
    """CPU seconds and the share of the machine's time stolen by its host since ``cpu_clock()``
    gave ``since``. On the shared 2-core VM the same run's wall time varies by up to a third: a
    high steal explains a slow run (session 18 saw 33 %), but identical V2 runs with no steal still
    took 462 and 538 CPU seconds (benchmarks/README.md, session 20). Compare runs of one session."""
    cpu, steal, total = cpu_clock()
    return {"cpu_seconds": round(cpu - since[0], 1),
            "steal_fraction": round((steal - since[1]) / max(total - since[2], 1), 3)}


def speed_reference(threads: int = 2, photos: int = 4) -> float:
    """Seconds the SfM stage's SIFT (affine, 8,192 features, ``threads``) takes on ``photos``
    fixed textured 960 x 720 images, now: a yardstick for this machine's speed that day. The same
    V2 features took 57 s on one day and 99 s on another with the same code (benchmarks/README.md,
    session 23); a run's seconds divided by this compare across days."""
    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory(prefix="speed-reference-") as work:
        images = Path(work) / "images"
        images.mkdir()
        for k in range(photos):
            coarse = cv2.resize(rng.random((90, 120)).astype(np.float32), (960, 720))
            fine = cv2.GaussianBlur(rng.random((720, 960)).astype(np.float32), (0, 0), 1.5)
            cv2.imwrite(str(images / f"{k}.png"), cv2.normalize(0.6 * coarse + 0.4 * fine, None, 0, 255,
                                                                 cv2.NORM_MINMAX).astype(np.uint8))
        options = extraction_options(1024, 8192, threads, True)
        start = time.perf_counter()
        pycolmap.extract_features(Path(work) / "database.db", images, extraction_options=options,
                                  device=pycolmap.Device.cpu)
        return round(time.perf_counter() - start, 2)


def git_commit() -> str:
    done = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True)
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO, capture_output=True,
                           text=True).stdout.strip()
    return (done.stdout.strip() or "unknown") + ("+dirty" if dirty else "")


def append_record(name: str, record: dict, out: Path | None = None) -> Path:
    """One JSON line appended to ``benchmarks/results/<name>`` (or ``out``); returns the path."""
    path = out or RECORDS / name
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as fh:
        fh.write(json.dumps(record) + "\n")
    return path
