"""The CSV, the plot and the table of ``benches/scale/run.sh``.

``python scale.py header`` prints the CSV's header; ``python scale.py row --round R
WBC_JSON PINOCCHIO_JSON`` one row from the JSON of ``wbc bench-scale --only NAME --json``
and of ``fk_scale``; ``python scale.py plot CSV --figure PATH --summary MD`` draws time
against joints (log-log) from the medians over the rounds, fits each series' exponent
by least squares on the logarithms, and writes the figure (PATH.png, PATH.pdf) and the
table of medians (Markdown). A median above the p99 of single calls of the same work
(possible only when the scheduler cut the batches of a loaded machine) is shown hollow,
marked in the table, and left out of the fit.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import statistics
import sys
from pathlib import Path

COLUMNS = [
    "round",
    "name",
    "family",
    "joints",
    "links",
    "wbc_kinematics_ns",
    "wbc_kinematics_p99_ns",
    "wbc_step_ns",
    "wbc_step_p99_ns",
    "wbc_step_config",
    "wbc_resolutions_mean",
    "pin_nv",
    "pin_fixed_ns",
    "pin_fixed_p99_ns",
    "pin_free_flyer_ns",
    "pin_free_flyer_p99_ns",
]

# (column, label, colour): the four series of the plot.
SERIES = [
    ("wbc_kinematics_ns", "wbc kinematics", "tab:blue"),
    ("wbc_step_ns", "wbc whole step", "tab:red"),
    ("pin_fixed_ns", "Pinocchio kinematics, fixed base", "tab:green"),
    ("pin_free_flyer_ns", "Pinocchio kinematics, free flyer", "tab:olive"),
]

MARKERS = {"chain": "o", "tree": "^", "humanoid": "s", "robot": "*"}

# The p99 column of each series' median, for the check above.
P99 = {
    "wbc_kinematics_ns": "wbc_kinematics_p99_ns",
    "wbc_step_ns": "wbc_step_p99_ns",
    "pin_fixed_ns": "pin_fixed_p99_ns",
    "pin_free_flyer_ns": "pin_free_flyer_p99_ns",
}


def cut(m: dict[str, object], column: str) -> bool:
    """Whether the median of `column` exceeds its single-call p99."""
    p = m.get(P99[column])
    return m[column] is not None and p is not None and float(m[column]) > float(p)


def header() -> None:
    csv.writer(sys.stdout).writerow(COLUMNS)


def row(round_: int, wbc_json: str, pin_json: str) -> None:
    report = json.loads(wbc_json)
    (w,) = report["models"]
    p = json.loads(pin_json)
    step = w.get("step") or {}
    fixed, flyer = p["fixed"], p["free_flyer"]
    if fixed["nv"] != w["joints"]:
        print(
            f"scale.py: {w['name']}: Pinocchio has {fixed['nv']} joints, wbc {w['joints']}",
            file=sys.stderr,
        )
    values = {
        "round": round_,
        "name": w["name"],
        "family": w["family"],
        "joints": w["joints"],
        "links": w["links"],
        "wbc_kinematics_ns": w["kinematics_ns"],
        "wbc_kinematics_p99_ns": w["kinematics_p99_ns"],
        "wbc_step_ns": step.get("median_ns", ""),
        "wbc_step_p99_ns": step.get("p99_ns", ""),
        "wbc_step_config": step.get("config", ""),
        "wbc_resolutions_mean": step.get("resolutions_mean", ""),
        "pin_nv": fixed["nv"],
        "pin_fixed_ns": fixed["kinematics_ns"],
        "pin_fixed_p99_ns": fixed["kinematics_p99_ns"],
        "pin_free_flyer_ns": flyer["kinematics_ns"],
        "pin_free_flyer_p99_ns": flyer["kinematics_p99_ns"],
    }
    csv.writer(sys.stdout).writerow([values[c] for c in COLUMNS])


def medians(path: Path) -> list[dict[str, object]]:
    """One record per model, in the CSV's order: each timing the median over the rounds."""
    rows: dict[str, list[dict[str, str]]] = {}
    with path.open(newline="") as f:
        for r in csv.DictReader(f):
            rows.setdefault(r["name"], []).append(r)
    out = []
    for name, rs in rows.items():
        m: dict[str, object] = {
            "name": name,
            "family": rs[0]["family"],
            "joints": int(rs[0]["joints"]),
            "config": rs[0]["wbc_step_config"],
            "rounds": len(rs),
        }
        for c in COLUMNS[5:]:
            if c in ("wbc_step_config", "pin_nv"):
                continue
            xs = [float(r[c]) for r in rs if r[c] != ""]
            m[c] = statistics.median(xs) if xs else None
        out.append(m)
    return out


def fit(points: list[tuple[float, float]]) -> tuple[float, float]:
    """Least squares on log-log: (exponent, prefactor) of t = a * n^b."""
    xs = [math.log(n) for n, _ in points]
    ys = [math.log(t) for _, t in points]
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return b, math.exp(my - b * mx)


def us(ns: object, flagged: bool = False) -> str:
    return "-" if ns is None else f"{float(ns) / 1000:.2f}{' *' if flagged else ''}"


def plot(path: Path, figure: Path, summary: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    models = medians(path)
    exponents: dict[str, float] = {}
    fig, ax = plt.subplots(figsize=(9.5, 5.5))
    for column, label, colour in SERIES:
        points = [
            (float(m["joints"]), float(m[column]))
            for m in models
            if m[column] and not cut(m, column)
        ]
        if len(points) < 2:
            continue
        b, a = fit(points)
        exponents[column] = b
        for family, marker in MARKERS.items():
            for hollow in (False, True):
                sub = [
                    (float(m["joints"]), float(m[column]) / 1000)
                    for m in models
                    if m[column] and m["family"] == family and cut(m, column) == hollow
                ]
                if sub:
                    ax.scatter(
                        *zip(*sub),
                        marker=marker,
                        facecolors="none" if hollow else colour,
                        edgecolors=colour,
                        s=70 if marker == "*" else 28,
                        zorder=3,
                    )
        lo, hi = min(n for n, _ in points), max(n for n, _ in points)
        ns = [lo * (hi / lo) ** (k / 50) for k in range(51)]
        ax.plot(
            ns,
            [a * n**b / 1000 for n in ns],
            color=colour,
            label=f"{label}: exponent {b:.2f}",
        )
    for family, marker in MARKERS.items():
        name = "real robots" if family == "robot" else f"synthetic {family}s"
        ax.scatter([], [], marker=marker, color="grey", label=name)
    ax.scatter([], [], marker="o", facecolors="none", edgecolors="grey", label="cut (median > p99)")
    for m in models:
        if m["family"] == "robot":
            ax.annotate(
                str(m["name"]),
                (float(m["joints"]), float(m["wbc_kinematics_ns"]) / 1000),
                textcoords="offset points",
                xytext=(4, -10),
                fontsize=8,
            )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("revolute joints")
    ax.set_ylabel("time per call, us (median over the rounds)")
    ax.set_title("Cost against robot size: wbc beside Pinocchio (benches/scale/run.sh)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    fig.tight_layout()
    figure.parent.mkdir(parents=True, exist_ok=True)
    for ext in ("png", "pdf"):
        fig.savefig(figure.with_suffix(f".{ext}"), dpi=120)

    head = (
        "| model | joints | wbc kinematics | wbc step | step config | solves/step "
        "| Pinocchio fixed | Pinocchio free flyer |"
    )
    lines = [
        head,
        "|---|---:|---:|---:|---|---:|---:|---:|",
    ]
    for m in models:
        solves = m["wbc_resolutions_mean"]
        lines.append(
            f"| {m['name']} | {m['joints']} "
            f"| {us(m['wbc_kinematics_ns'], cut(m, 'wbc_kinematics_ns'))} "
            f"| {us(m['wbc_step_ns'], cut(m, 'wbc_step_ns'))} | {m['config'] or '-'} "
            f"| {'-' if solves is None else f'{float(solves):.2f}'} "
            f"| {us(m['pin_fixed_ns'], cut(m, 'pin_fixed_ns'))} "
            f"| {us(m['pin_free_flyer_ns'], cut(m, 'pin_free_flyer_ns'))} |"
        )
    lines.append("")
    lines.append(
        "Times in us, medians over the rounds; * a median above the single-call p99 "
        "(batches cut by the scheduler), left out of the fit. Fitted exponents (t ~ joints^b):"
    )
    lines.append("")
    for column, label, _ in SERIES:
        if column in exponents:
            lines.append(f"- {label}: b = {exponents[column]:.2f}")
    summary.parent.mkdir(parents=True, exist_ok=True)
    summary.write_text("\n".join(lines) + "\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("header")
    r = sub.add_parser("row")
    r.add_argument("--round", type=int, required=True)
    r.add_argument("wbc_json")
    r.add_argument("pin_json")
    p = sub.add_parser("plot")
    p.add_argument("csv", type=Path)
    p.add_argument("--figure", type=Path, required=True, help="path without extension")
    p.add_argument("--summary", type=Path, required=True)
    args = parser.parse_args()
    if args.command == "header":
        header()
    elif args.command == "row":
        row(args.round, args.wbc_json, args.pin_json)
    else:
        plot(args.csv, args.figure, args.summary)


if __name__ == "__main__":
    main()
