"""Tables and the bar chart of one or more benchmark runs (``results/<run>/*.json``).

``python report.py RUN_DIR [RUN_DIR ...] [--figure PNG] [--markdown MD]`` prints, for
several runs, the timing table over them (each figure the median over the runs, with
their range) and whether their tracking agrees; then, per run, the timing table (ratios
to wbc first), the tracking errors at the end of the walk and the features table; the
figure shows every run's median and p99 side by side.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

ORDER = [
    "wbc",
    "wbc (stabilizer off)",
    "placo",
    "mink (daqp)",
    "mink (quadprog)",
    "pink (daqp)",
    "pink (quadprog)",
]

FEATURES = {
    "strict priority": {
        "wbc": "4 levels, each in the null space of those above",
        "placo": "2 levels: hard tasks (equalities), then weighted soft tasks",
        "mink": "2 levels: `constraints` (equalities), then weighted tasks",
        "pink": "2 levels: `constraints` (equalities), then weighted tasks",
    },
    "ZMP / balance stabilizer from force sensors": {
        "wbc": "yes (NPID on the measured ZMP, spherical projection, foot damping)",
        "placo": "no (CoM-in-polygon constraint; a separate inverse-dynamics solver)",
        "mink": "no",
        "pink": "no",
    },
    "joint limits": {
        "wbc": "velocity dampers; the worst joint locked at its bound, stack solved again",
        "placo": "QP inequalities",
        "mink": "QP inequalities (`ConfigurationLimit`)",
        "pink": "QP inequalities (`ConfigurationLimit`)",
    },
    "velocity limit": {
        "wbc": "speed bound, by the same locking",
        "placo": "QP inequalities",
        "mink": "QP inequalities (`VelocityLimit`)",
        "pink": "QP inequalities (`VelocityLimit`)",
    },
    "general inequality tasks (contact polygons, collisions)": {
        "wbc": "no",
        "placo": "yes",
        "mink": "yes (collision avoidance limit)",
        "pink": "yes (barriers)",
    },
    "where the step runs": {
        "wbc": "Rust, no allocation, fixed base in the right-foot frame",
        "placo": "C++ (Pinocchio, eiquadprog), floating base",
        "mink": "Python (MuJoCo kinematics, qpsolvers), floating base",
        "pink": "Python (Pinocchio kinematics, qpsolvers), floating base",
    },
}


def load(run: Path) -> dict[str, dict[str, Any]]:
    """The results of one run directory, by controller name."""
    out = {}
    for path in sorted(run.glob("*.json")):
        if path.name == "machine.json":
            continue
        data = json.loads(path.read_text())
        out[data["name"]] = data
    return out


ROBOT_TITLES = {"hoap3": "HOAP-3", "g1": "Unitree G1"}


def robot_title(runs: list[dict[str, dict[str, Any]]]) -> str:
    """The robot of the runs, as the figure names it (one robot per figure).

    Raises:
        ValueError: the runs are of different robots.
    """
    robots = {r.get("robot", "hoap3") for results in runs for r in results.values()}
    if len(robots) != 1:
        raise ValueError(f"one figure shows one robot; these runs are of {sorted(robots)}")
    (robot,) = robots
    return ROBOT_TITLES.get(robot, robot)


def walk_seconds(runs: list[dict[str, dict[str, Any]]]) -> float:
    """The length of the walk the runs replayed [s] (their longest)."""
    return max(r["steps"] for results in runs for r in results.values()) * 1e-3


def ordered(results: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """The results in the table's order (unknown names last)."""
    names = sorted(results, key=lambda n: (ORDER.index(n) if n in ORDER else len(ORDER), n))
    return [results[n] for n in names]


def fmt(x: float | None, digits: int = 1) -> str:
    """A number, or a dash when unknown."""
    return "-" if x is None else f"{x:.{digits}f}"


def timing_table(results: dict[str, dict[str, Any]]) -> str:
    """Markdown: median, p99, ratios to wbc, build and solve shares."""
    base = results["wbc"]["timing"]["median_us"] if "wbc" in results else None
    lines = [
        (
            "| controller | median [us] | / wbc | p99 [us] | build [us] (share) |"
            " solve [us] (share) | versions |"
        ),
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for r in ordered(results):
        t = r["timing"]
        ratio = "-" if base is None else f"{t['median_us'] / base:.1f}x"
        build = (
            "-"
            if t["build_us"] is None
            else f"{t['build_us']:.1f} ({100 * t['build_share']:.0f} %)"
        )
        solve = (
            "-"
            if t["solve_us"] is None
            else f"{t['solve_us']:.1f} ({100 * t['solve_share']:.0f} %)"
        )
        versions = ", ".join(f"{k} {v}" for k, v in r["versions"].items())
        lines.append(
            f"| {r['name']} | {t['median_us']:.1f} | {ratio} | {t['p99_us']:.1f} |"
            f" {build} | {solve} | {versions} |"
        )
    return "\n".join(lines)


def spread(values: list[float], digits: int = 1, unit: str = "") -> str:
    """The median of `values` and, for several, their range: "5.0 (4.9-10.4)"."""
    med = f"{statistics.median(values):.{digits}f}{unit}"
    if len(values) < 2:
        return med
    return f"{med} ({min(values):.{digits}f}-{max(values):.{digits}f})"


def combined_timing_table(runs: list[dict[str, dict[str, Any]]]) -> str:
    """Markdown: the timing table over several runs, each figure the median over
    them with their range; a ratio to wbc is taken within each run."""
    lines = [
        (
            "| controller | median [us] | / wbc | p99 [us] | build [us] (share) |"
            " solve [us] (share) | versions |"
        ),
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for r in ordered(runs[0]):
        name = r["name"]
        present = [results for results in runs if name in results]
        timing = [results[name]["timing"] for results in present]
        ratios = [
            results[name]["timing"]["median_us"] / results["wbc"]["timing"]["median_us"]
            for results in present
            if "wbc" in results
        ]

        def part(key: str, t: list[dict[str, Any]] = timing) -> str:
            if any(x[f"{key}_us"] is None for x in t):
                return "-"
            share = statistics.median(x[f"{key}_share"] for x in t)
            return f"{statistics.median(x[f'{key}_us'] for x in t):.1f} ({100 * share:.0f} %)"

        versions = ", ".join(f"{k} {v}" for k, v in r["versions"].items())
        ratio = spread(ratios, unit="x") if ratios else "-"
        lines.append(
            f"| {name} | {spread([t['median_us'] for t in timing])} | {ratio} |"
            f" {spread([t['p99_us'] for t in timing])} | {part('build')} | {part('solve')} |"
            f" {versions} |"
        )
    return "\n".join(lines)


def error_table(results: dict[str, dict[str, Any]]) -> str:
    """Markdown: each task's error at the end of the walk (and RMS over it), the CoM's
    RMS and the fastest joint after the walk's start."""
    lines = [
        (
            "| controller | feet position [mm] (RMS) | feet orientation [deg] | CoM [mm] (RMS) |"
            " CoM RMS after 0.5 s [mm] | waist orientation [deg] (RMS) |"
            " posture to rest, RMS [deg] | limit excess [rad] |"
            " fastest joint [rad/s] (after 0.5 s) |"
        ),
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in ordered(results):
        e = r["errors"]
        lines.append(
            f"| {r['name']} | {e['feet_position_mm']:.3f} ({e['feet_position_rms_mm']:.3f}) |"
            f" {e['feet_orientation_deg']:.3f} | {e['com_mm']:.3f} ({e['com_rms_mm']:.3f}) |"
            f" {e['com_rms_after_start_mm']:.3f} |"
            f" {e['waist_orientation_deg']:.3f} ({e['waist_orientation_rms_deg']:.3f}) |"
            f" {e['posture_rms_deg']:.2f} | {e['limit_violation_rad']:.1e} |"
            f" {e['max_joint_speed']:.2f} ({e['max_joint_speed_after_start']:.2f}) |"
        )
    return "\n".join(lines)


def features_table() -> str:
    """Markdown: what each controller has and lacks."""
    peers = ["wbc", "placo", "mink", "pink"]
    lines = ["| | " + " | ".join(peers) + " |", "|---" * (len(peers) + 1) + "|"]
    for feature, row in FEATURES.items():
        lines.append(f"| {feature} | " + " | ".join(row[p] for p in peers) + " |")
    return "\n".join(lines)


def figure(runs: list[dict[str, dict[str, Any]]], path: Path, labels: list[str]) -> None:
    """Bar chart: median step time per controller and run, p99 as a tick, log scale."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    title = f"{robot_title(runs)}, {walk_seconds(runs):g} s walk on a kinematic plant"
    names = [r["name"] for r in ordered(runs[0])]
    fig, ax = plt.subplots(figsize=(8, 0.6 * len(names) + 1.2))
    height = 0.8 / len(runs)
    for i, (results, label) in enumerate(zip(runs, labels)):
        ys = [k + i * height for k in range(len(names))]
        med = [results[n]["timing"]["median_us"] if n in results else 0.0 for n in names]
        p99 = [results[n]["timing"]["p99_us"] if n in results else 0.0 for n in names]
        ax.barh(ys, med, height=height, label=f"{label}: median")
        ax.scatter(p99, ys, marker="|", s=120, color="black", zorder=3)
        for y, m in zip(ys, med):
            ax.text(m * 1.05, y, f"{m:.0f}", va="center", fontsize=7)
    ax.scatter([], [], marker="|", s=120, color="black", label="p99")
    ax.set_yticks([k + 0.4 - height / 2 for k in range(len(names))])
    ax.set_yticklabels(names)
    ax.invert_yaxis()
    ax.set_xscale("log")
    ax.set_xlabel("time per 1 ms control step, from Python [us] (log scale)")
    ax.set_title(title)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    """Command line: see the module docstring."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path, nargs="+")
    parser.add_argument("--figure", type=Path, default=None)
    parser.add_argument("--markdown", type=Path, default=None)
    args = parser.parse_args()
    runs = [load(r) for r in args.runs]
    parts = []
    if len(runs) > 1:
        tracking = {error_table(results) for results in runs}
        agree = (
            "the same in every run" if len(tracking) == 1 else "different between runs (see each)"
        )
        parts.append(
            f"### Over the {len(runs)} runs (medians and ranges)\n\n"
            f"{combined_timing_table(runs)}\n\nTracking: {agree}.\n"
        )
    for run, results in zip(args.runs, runs):
        machine_file = run / "machine.json"
        machine = json.loads(machine_file.read_text()) if machine_file.exists() else {}
        head = ", ".join(f"{k}: {v}" for k, v in machine.items())
        parts.append(f"### {run.name}\n\n{head}\n\n{timing_table(results)}\n\n")
        parts.append(f"Tracking at the end of the walk:\n\n{error_table(results)}\n")
    parts.append(f"\nWhat each one has:\n\n{features_table()}\n")
    text = "\n".join(parts)
    print(text)
    if args.markdown is not None:
        args.markdown.write_text(text)
    if args.figure is not None:
        try:
            figure(runs, args.figure, [r.name for r in args.runs])
        except ValueError as e:
            parser.error(str(e))


if __name__ == "__main__":
    main()
