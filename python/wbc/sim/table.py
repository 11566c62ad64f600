"""Comparison of runs: ``comparison.csv`` (one row per run) and ``comparison.md``
(one block per experiment, one column per stabilizer: off, paper, project)."""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .units import fixed, to_mm

COLUMNS = (
    "experiment",
    "stabilizer",
    "fell",
    "fall_time_s",
    "fall_cause",
    "foot_edge_events",
    "plate_contacts",
    "edge_rotations",
    "mx_min_mm",
    "my_min_mm",
    "mx_min_robot_mm",
    "my_min_robot_mm",
    "support_margin_min_mm",
    "commanded_amplitude_at_fall_mm",
    "realized_amplitude_at_fall_mm",
    "duration_s",
    "rtf",
)
"""CSV columns, in order."""

STABILIZER_ORDER = ("off", "paper", "on")
"""Column order of the Markdown table."""
STABILIZER_TITLES = {"off": "off", "paper": "paper (printed law)", "on": "project"}


def row(summary: Mapping[str, Any]) -> dict[str, Any]:
    """One CSV row from a run summary."""
    events = summary.get("foot_edge_events") or {}
    fell = "interrupted" if summary.get("interrupted") else ("yes" if summary.get("fell") else "no")
    variant = summary.get("stabilizer_variant") or ("on" if summary.get("stabilizer") else "off")
    return {
        "experiment": summary.get("experiment"),
        "stabilizer": variant,
        "fell": fell,
        "fall_time_s": summary.get("fall_time"),
        "fall_cause": summary.get("fall_cause"),
        "foot_edge_events": events.get("total"),
        "plate_contacts": sum(events.get("plate_contacts", [])) if events else None,
        "edge_rotations": sum(events.get("edge_rotations", [])) if events else None,
        "mx_min_mm": to_mm(summary.get("mx_min")),
        "my_min_mm": to_mm(summary.get("my_min")),
        "mx_min_robot_mm": to_mm(summary.get("mx_min_robot")),
        "my_min_robot_mm": to_mm(summary.get("my_min_robot")),
        "support_margin_min_mm": to_mm(summary.get("support_margin_min")),
        "commanded_amplitude_at_fall_mm": to_mm(summary.get("com_amplitude_at_fall")),
        "realized_amplitude_at_fall_mm": to_mm(summary.get("realized_com_amplitude_at_fall")),
        "duration_s": summary.get("duration"),
        "rtf": summary.get("real_time_factor"),
    }


def _time_since_start(summary: Mapping[str, Any], key: str) -> float | None:
    t = summary.get(key)
    start = summary.get("reference_start")
    if t is None or start is None:
        return None
    return float(t) - float(start)


def _mm(x: Any) -> str:
    return "-" if x is None else fixed(float(x))


def _cells(summary: Mapping[str, Any] | None) -> dict[str, str]:
    if summary is None:
        return {}
    r = row(summary)
    if r["fell"] == "yes":
        t = _time_since_start(summary, "fall_time")
        fell = f"fell at {t:.2f} s" if t is not None else "fell"
    elif r["fell"] == "no":
        t = _time_since_start(summary, "duration")
        fell = f"up ({t:.0f} s)" if t is not None else "up"
    else:
        fell = r["fell"]
    return {
        "outcome": fell,
        "foot-edge events (plate / edge)": (
            "-"
            if r["foot_edge_events"] is None
            else f"{r['foot_edge_events']} ({r['plate_contacts']} / {r['edge_rotations']})"
        ),
        "Mx_min [mm]": _mm(r["mx_min_mm"]),
        "My_min [mm]": _mm(r["my_min_mm"]),
        "Mx_min, robot's ZMP rule [mm]": _mm(r["mx_min_robot_mm"]),
        "My_min, robot's ZMP rule [mm]": _mm(r["my_min_robot_mm"]),
        "support margin min [mm]": _mm(r["support_margin_min_mm"]),
        "commanded amplitude at fall [mm]": _mm(r["commanded_amplitude_at_fall_mm"]),
        "realized CoM amplitude at fall [mm]": _mm(r["realized_amplitude_at_fall_mm"]),
    }


def markdown(summaries: Sequence[Mapping[str, Any]]) -> str:
    """The Markdown comparison: per experiment, one row per figure, one column per stabilizer."""
    by: dict[str, dict[str, Mapping[str, Any]]] = {}
    for s in summaries:
        by.setdefault(str(s.get("experiment")), {})[row(s)["stabilizer"]] = s
    present = [v for v in STABILIZER_ORDER if any(v in runs for runs in by.values())]
    lines = [
        "| experiment | figure | " + " | ".join(STABILIZER_TITLES[v] for v in present) + " |",
        "|---|---|" + "---|" * len(present),
    ]
    for name, runs in by.items():
        cells = {v: _cells(runs.get(v)) for v in present}
        figures = [f for f in _cells(next(iter(runs.values())))]
        if not any(r.get("commanded_amplitude_at_fall_mm") for r in map(row, runs.values())):
            figures = [f for f in figures if "amplitude" not in f]
        for i, fig in enumerate(figures):
            label = name if i == 0 else ""
            vals = " | ".join(cells[v].get(fig, "-") for v in present)
            lines.append(f"| {label} | {fig} | {vals} |")
    return "\n".join(lines) + "\n"


def _reduced_note(summaries: Sequence[Mapping[str, Any]]) -> list[str]:
    """What differs on the reduced plant, when a run is on it (nothing otherwise)."""
    if not any(s.get("plant") == "reduced" for s in summaries):
        return []
    return [
        "On the reduced plant (`--plant reduced`, docs/plants.md) a fall is the ZMP",
        "leaving the support polygon of the soles, and there are no foot-edge events.",
        "",
    ]


def write_comparison(summaries: Sequence[Mapping[str, Any]], out: str | Path) -> list[Path]:
    """Write ``comparison.csv`` and ``comparison.md`` in ``out``; returns both paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "comparison.csv"
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(COLUMNS))
        w.writeheader()
        for s in summaries:
            w.writerow({k: ("" if v is None else v) for k, v in row(s).items()})
    md_path = out / "comparison.md"
    text = [
        "# Experiments: stabilizer off, the printed law, the project's",
        "",
        "Times from the start of the experiment's reference. A fall is the robot going",
        "down (waist low, trunk tilted past 45 degrees, or a body other than a foot",
        "touching the ground); foot-edge events are onsets of a sole plate touching the",
        "ground or of a loaded foot's centre of pressure on its pad rectangle's edge.",
        "Margins are against the sole rectangle (paper, section 2.2.3); the pads keep",
        "the measured ZMP 12.5 mm (x) and 13.0 mm (y) inside it, so those values mean",
        "the ZMP is at the support's edge. The margins by the robot's ZMP rule count a",
        "foot from the load at which the robot's own ZMP measurement does",
        "(`feet.zmp_min_force`, or the stabilizer's `min_force` if larger), the rows",
        "above them from the stabilizer's `min_force`.",
        "The support margin is the robot's ZMP (the",
        "feet's centres of pressure weighted by their loads) inside the convex hull of",
        "the pads of the feet in contact; 0 means on its edge.",
        "",
        *_reduced_note(summaries),
        markdown(summaries),
    ]
    md_path.write_text("\n".join(text))
    return [md_path, csv_path]
