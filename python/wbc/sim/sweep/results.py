"""A sweep's results table (Parquet and CSV) and its summary per stabilizer.

The table has one row per run in the sweep's order: the run's identity
(``run``, ``key``, ``experiment``, ``stabilizer``, ``point``, ``repetition``,
``seed``), the parameters the sweep sets, and the outcome (``fell``,
``fall_time``, ``cause``, ``foot_edge_events``, ``mx_min``, ``my_min``,
``support_margin_min``, ``sim_time``, ``rtf``, ``wall_s``, ``log``). ``rtf`` and ``wall_s`` measure the
machine: two identical runs differ there and nowhere else.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from .parameters import PARAMETERS

IDENTITY = ("run", "key", "robot", "experiment", "stabilizer", "point", "repetition", "seed")
OUTCOME = (
    "fell",
    "fall_time",
    "cause",
    "foot_edge_events",
    "mx_min",
    "my_min",
    "support_margin_min",
    "sim_time",
    "rtf",
    "wall_s",
    "log",
)


def columns(rows: Sequence[dict[str, Any]]) -> list[str]:
    """The table's columns: identity, the parameters present (in registry order), outcome."""
    present = {k for r in rows for k in r}
    params = [p for p in PARAMETERS if p in present]
    return [*IDENTITY, *params, *OUTCOME]


def write_table(rows: Sequence[dict[str, Any]], directory: Path) -> dict[str, Path]:
    """Write ``results.csv`` and ``results.parquet``; returns the files written."""
    cols = columns(rows)
    files = {"csv": directory / "results.csv", "parquet": directory / "results.parquet"}
    with files["csv"].open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow(["" if r.get(c) is None else r.get(c) for c in cols])
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        del files["parquet"]
        return files
    table = pa.table({c: [r.get(c) for r in rows] for c in cols})
    pq.write_table(table, files["parquet"])
    return files


def read_table(path: str | Path) -> list[dict[str, Any]]:
    """Rows of a ``results.parquet`` (as dicts, in order)."""
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pylist()  # type: ignore[no-any-return]


def _finite(xs: Iterable[Any]) -> list[float]:
    return [float(x) for x in xs if x is not None and math.isfinite(float(x))]


def _median(xs: list[float]) -> float | None:
    if not xs:
        return None
    s = sorted(xs)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def push_limits(rows: Sequence[dict[str, Any]]) -> tuple[float | None, float | None]:
    """Largest push survived in some run, and largest survived below the smallest that felled.

    The second is the push every direction and timing of the sweep survived.
    """
    pushes = [r for r in rows if r.get("push_impulse") is not None]
    up = [float(r["push_impulse"]) for r in pushes if not r["fell"]]
    down = [float(r["push_impulse"]) for r in pushes if r["fell"]]
    if not up:
        return None, None
    floor = min(down) if down else math.inf
    below = [u for u in up if u < floor]
    return max(up), (max(below) if below else None)


def summarize(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One line per experiment and stabilizer: survival, events, margins, pushes."""
    out = []
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["experiment"], r["stabilizer"]), []).append(r)
    for (experiment, stabilizer), rs in groups.items():
        falls = sum(1 for r in rs if r["fell"])
        best, every = push_limits(rs)
        rtf = _finite(r["rtf"] for r in rs)
        out.append(
            {
                "experiment": experiment,
                "stabilizer": stabilizer,
                "runs": len(rs),
                "falls": falls,
                "survival": (len(rs) - falls) / len(rs),
                "foot_edge_events_mean": sum(r["foot_edge_events"] for r in rs) / len(rs),
                "mx_min_median": _median(_finite(r["mx_min"] for r in rs)),
                "my_min_median": _median(_finite(r["my_min"] for r in rs)),
                "support_margin_min_median": _median(
                    _finite(r.get("support_margin_min") for r in rs)
                ),
                "largest_push_survived": best,
                "push_survived_everywhere": every,
                "rtf_mean": sum(rtf) / len(rtf) if rtf else None,
            }
        )
    return out


def _fmt(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def write_summary(
    summary: Sequence[dict[str, Any]], directory: Path, extra: dict[str, Any]
) -> dict[str, Path]:
    """Write ``summary.json``, ``summary.csv`` and ``summary.md``."""
    files = {
        "summary_json": directory / "summary.json",
        "summary_csv": directory / "summary.csv",
        "summary_md": directory / "summary.md",
    }
    files["summary_json"].write_text(
        json.dumps({**extra, "by_stabilizer": list(summary)}, indent=2) + "\n"
    )
    cols = list(summary[0]) if summary else []
    with files["summary_csv"].open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for s in summary:
            w.writerow(["" if s[c] is None else s[c] for c in cols])
    lines = [
        "| " + " | ".join(cols) + " |",
        "|" + "---|" * len(cols),
        *("| " + " | ".join(_fmt(s[c]) for c in cols) + " |" for s in summary),
    ]
    files["summary_md"].write_text("\n".join(lines) + "\n")
    return files
