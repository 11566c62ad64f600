"""Comparison table of several runs: ``comparison.md`` and ``comparison.csv``."""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

COLUMNS = (
    ("experiment", "experiment"),
    ("stabilizer", "stabilizer"),
    ("fell", "fell"),
    ("fall_time_s", "fall time [s]"),
    ("fall_cause", "cause"),
    ("com_amplitude_at_fall_m", "amplitude at fall [m]"),
    ("max_com_excursion_m", "max CoM x excursion [m]"),
    ("mx_min_m", "Mx_min [m]"),
    ("my_min_m", "My_min [m]"),
    ("duration_s", "simulated [s]"),
    ("rtf", "RTF"),
)
"""(CSV column, Markdown header) pairs, in order."""


def row(summary: Mapping[str, Any]) -> dict[str, Any]:
    """One table row (CSV column names) from a run summary."""
    stab = "on" if summary.get("stabilizer") else "off"
    fell = "interrupted" if summary.get("interrupted") else ("yes" if summary.get("fell") else "no")
    return {
        "experiment": summary.get("experiment"),
        "stabilizer": stab,
        "fell": fell,
        "fall_time_s": summary.get("fall_time"),
        "fall_cause": summary.get("fall_cause"),
        "com_amplitude_at_fall_m": summary.get("com_amplitude_at_fall"),
        "max_com_excursion_m": summary.get("max_com_excursion"),
        "mx_min_m": summary.get("mx_min"),
        "my_min_m": summary.get("my_min"),
        "duration_s": summary.get("duration"),
        "rtf": summary.get("real_time_factor"),
    }


def _cell(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v).replace("|", "/")


def write_comparison(summaries: Sequence[Mapping[str, Any]], out: str | Path) -> list[Path]:
    """Write ``comparison.csv`` and ``comparison.md`` in ``out``; returns both paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = [row(s) for s in summaries]
    csv_path = out / "comparison.csv"
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=[c for c, _ in COLUMNS])
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    md_path = out / "comparison.md"
    lines = [
        "# Experiments with and without the stabilizer",
        "",
        "Margins are the run minima of Mx and My (negative: the ZMP left the",
        "shrunk support area); the amplitude at fall is the commanded CoM sine",
        "amplitude at the fall time (experiment 1). RTF: simulated time over",
        "wall time of the closed loop.",
        "",
        "| " + " | ".join(h for _, h in COLUMNS) + " |",
        "|" + "|".join("---" for _ in COLUMNS) + "|",
    ]
    for r in rows:
        lines.append("| " + " | ".join(_cell(r[c]) for c, _ in COLUMNS) + " |")
    md_path.write_text("\n".join(lines) + "\n")
    return [md_path, csv_path]
