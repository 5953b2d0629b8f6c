"""The results table across scenes: the paper's Table 2 columns, our figures, and the paper's
figures beside them for the MC-Sat scenes (the registry's ``paper:`` entries).

``results/table.csv`` holds numbers (ours and ``paper_*`` in separate columns, empty where
not available); ``table.md`` and ``table.tex`` hold Table 2's ten columns with an MC-Sat cell
reading ``ours (paper)``. "NaN" is the paper's mark for a World2Model not reported because
fewer than 67 % of the photos registered; "–" is a figure that does not exist (no ground
truth, no satellite tile, the stage failed)."""

import math
from pathlib import Path

import pandas as pd

from .handoff import read_record
from .io import atomic_path

# (column, header, decimals of our figure)
FIGURES = [("run_time_min", "Run time (min)", 1), ("world2model_m", "World2Model (m)", 2),
           ("p67_m", "Geolocation p67 (m)", 2), ("mean_m", "Geolocation mean (m)", 2),
           ("centroid_m", "Centroid error (m)", 2)]
DESCRIPTIVE = [("name", "Scene"), ("dataset_type", "Dataset type"), ("source", "Source dataset"),
               ("satellite_source", "Satellite source"), ("image_count", "Images")]
COLUMNS = (["scene"] + [c for c, _ in DESCRIPTIVE] + ["images_registered", "ground_truth"]
           + [c for c, _, _ in FIGURES] + ["verdict", "confidence", "paper_image_count"]
           + [f"paper_{c}" for c, _, _ in FIGURES]
           + ["world2model_below_registration_rule", "notes"])
NOT_AVAILABLE = "–"
CAPTION = ("Wrivinder results per scene (Table 2's columns). Geolocation errors are ground distances on "
           "the WGS84 ellipsoid. Cells of MC-Sat scenes read ours (paper's Table 2). NaN: World2Model not "
           "reported, fewer than 67 % of the photos registered; –: not available.")


def _number(value) -> float:
    if value is None:
        return math.nan
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def table_row(metrics: dict, entry: dict) -> dict:
    """One row from a scene's metrics.json and its registry entry."""
    summary = metrics.get("summary", {})
    geo = metrics.get("geolocation", {})
    w2m = metrics.get("world2model", {})
    paper = entry.get("paper") or {}
    row = {"scene": metrics["scene"],
           "name": entry.get("display_name", metrics["scene"]),
           "dataset_type": entry.get("dataset_type", ""),
           "source": entry.get("source", ""),
           "satellite_source": entry.get("satellite_source", ""),
           "image_count": metrics.get("images_given", entry.get("image_count")),
           "images_registered": metrics.get("images_registered"),
           "ground_truth": bool(metrics.get("ground_truth", False)),
           "paper_image_count": entry.get("image_count") if paper else None,
           "world2model_below_registration_rule": bool(w2m.get("below_registration_rule", False))}
    row["verdict"] = summary.get("verdict") or ""
    row["confidence"] = _number(summary.get("confidence"))
    for column, _, _ in FIGURES:
        row[column] = _number(summary.get(column))
        row[f"paper_{column}"] = _number(paper.get(column)) if paper else math.nan
    notes = [reason for reason in (geo.get("reason"), w2m.get("reason")) if reason]
    row["notes"] = "; ".join(dict.fromkeys(notes))
    return row


def build_table(metrics_list: list[dict], entries: dict) -> pd.DataFrame:
    """One row per metrics dict (in the given order); ``entries``: scene -> registry entry."""
    rows = [table_row(m, entries.get(m["scene"], {})) for m in metrics_list]
    table = pd.DataFrame(rows, columns=COLUMNS)
    for column in ("image_count", "images_registered", "paper_image_count"):
        table[column] = pd.to_numeric(table[column]).astype("Int64")
    return table


def _cell(value, decimals: int, nan_mark: str = NOT_AVAILABLE) -> str:
    return nan_mark if not math.isfinite(value) else f"{value:.{decimals}f}"


def _paper_cell(value) -> str:
    return "NaN" if not math.isfinite(value) else f"{value:g}"  # as printed in the paper


def display_table(table: pd.DataFrame, notes: bool = True) -> pd.DataFrame:
    """Table 2's columns as text: ``ours (paper)`` for scenes with the paper's figures."""
    out = {}
    for column, header in DESCRIPTIVE:
        out[header] = [str(v) if v is not None and v == v else "" for v in table[column]]
    counts = []
    for ours, paper in zip(table["image_count"], table["paper_image_count"]):
        text = "" if pd.isna(ours) else f"{int(ours)}"
        if not pd.isna(paper) and (pd.isna(ours) or int(paper) != int(ours)):
            text = f"{text} ({int(paper)})".strip()
        counts.append(text)
    out["Images"] = counts
    has_paper = table["paper_image_count"].notna()
    for column, header, decimals in FIGURES:
        cells = []
        for i, value in enumerate(table[column]):
            nan_mark = ("NaN" if column == "world2model_m" and table["world2model_below_registration_rule"].iloc[i]
                        else NOT_AVAILABLE)
            text = _cell(value, decimals, nan_mark)
            if has_paper.iloc[i]:
                text += f" ({_paper_cell(table[f'paper_{column}'].iloc[i])})"
            cells.append(text)
        out[header] = cells
    out["Verdict"] = [f"{v} ({c:.2f})" if v and math.isfinite(c) else NOT_AVAILABLE
                      for v, c in zip(table["verdict"], table["confidence"])]
    if notes:
        out["Notes"] = list(table["notes"])
    return pd.DataFrame(out)


def write_csv(table: pd.DataFrame, path) -> None:
    with atomic_path(path) as tmp:
        table.to_csv(tmp, index=False, float_format="%.4f")


def write_markdown(table: pd.DataFrame, path) -> None:
    text = "# Wrivinder results\n\n" + CAPTION + "\n\n" + display_table(table).to_markdown(index=False) + "\n"
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def write_latex(table: pd.DataFrame, path) -> None:
    """A ``table`` float (booktabs rules, as pandas writes them)."""
    shown = display_table(table, notes=False)
    shown = shown.apply(lambda col: col.str.replace(NOT_AVAILABLE, "--", regex=False))  # LaTeX's en dash
    caption = CAPTION.replace("%", r"\%").replace(NOT_AVAILABLE, "--")
    tex = shown.to_latex(index=False, escape=True, column_format="l" + "c" * (shown.shape[1] - 1),
                         caption=caption, label="tab:wrivinder_results", position="!htbp")
    with atomic_path(path) as tmp:
        tmp.write_text(tex)


def write_tables(table: pd.DataFrame, csv_path, md_path, tex_path) -> None:
    write_csv(table, csv_path)
    write_markdown(table, md_path)
    write_latex(table, tex_path)


def run_results_table(metrics_paths, entries: dict, csv_path, md_path, tex_path) -> pd.DataFrame:
    table = build_table([read_record(p, "metrics", ("scene", "summary")) for p in metrics_paths], entries)
    write_tables(table, Path(csv_path), Path(md_path), Path(tex_path))
    return table


def registry_entry_for_params(entry: dict) -> dict:
    """A registry entry with NaN as None, so Snakemake params compare equal between runs."""
    if isinstance(entry, dict):
        return {k: registry_entry_for_params(v) for k, v in entry.items()}
    if isinstance(entry, float) and not math.isfinite(entry):
        return None
    return entry
