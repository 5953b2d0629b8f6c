"""The nightly trend: each scene's camera error and run time, run by run (date and commit),
from the history the nightly table appends to (``benchmarks/results/table.jsonl``)."""

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from .errors import InputError  # noqa: E402
from .io import atomic_path  # noqa: E402

PANELS = (("mean_m", "mean camera error (m)", True), ("run_time_min", "run time (min)", False))


def read_history(path) -> pd.DataFrame:
    """One row per scene per nightly run: date, commit, scene and its figures."""
    path = Path(path)
    try:
        rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    except (OSError, json.JSONDecodeError) as err:
        raise InputError(path, f"not a readable history of JSON lines ({err})") from err
    history = pd.DataFrame(rows)
    missing = {"date", "commit", "scene"} - set(history.columns)
    if history.empty or missing:
        raise InputError(path, f"no nightly runs recorded (missing {sorted(missing) or 'rows'})")
    return history


def plot_trend(history: pd.DataFrame, png) -> None:
    """Error (log scale) and run time per scene against the runs, labelled by date and commit."""
    runs = history[["date", "commit"]].drop_duplicates().sort_values("date").reset_index(drop=True)
    index = {tuple(r): i for i, r in runs.iterrows()}
    fig, axes = plt.subplots(len(PANELS), 1, figsize=(10, 7), sharex=True)
    for ax, (column, label, log_scale) in zip(axes, PANELS):
        colours = plt.get_cmap("tab20")
        for i, (scene, rows) in enumerate(history.sort_values("date").groupby("scene", sort=True)):
            if column not in rows:
                continue
            values = pd.to_numeric(rows[column], errors="coerce")
            if values.isna().all():
                continue
            x = [index[(d, c)] for d, c in zip(rows["date"], rows["commit"])]
            ax.plot(x, values, marker="os^D"[i // 20 % 4], color=colours(i % 20), label=scene)
        ax.set_ylabel(label)
        if log_scale:
            ax.set_yscale("log")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xticks(range(len(runs)), [f"{d[:10]}\n{c}" for d, c in zip(runs["date"], runs["commit"])],
                       fontsize=7)
    axes[0].legend(fontsize=7, ncol=3, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    axes[0].set_title("wrivinder nightly: every scene with data, by run")
    fig.tight_layout()
    with atomic_path(png) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
