"""Robustness plots of a sweep: survival against each parameter, a 2-D survival map,
and the largest push survived, per experiment and stabilizer.

Numeric parameters with many values (random sweeps) are binned into
:data:`BINS` equal intervals; a bin's survival rate is its share of runs that
stayed up.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .parameters import PARAMETERS
from .results import push_limits

BINS = 8
"""Intervals of a numeric parameter with more distinct values than this."""
COLORS = {"off": "tab:red", "paper": "tab:orange", "on": "tab:blue"}
STYLES = {"off": "s--", "paper": "^-.", "on": "o-"}
"""Line styles: identical curves of two stabilizers stay visible."""
SIZES = {"off": 9, "paper": 7, "on": 5}


def _bins(values: Sequence[Any]) -> tuple[list[Any], list[int]]:
    """Labels (bin centres or the values themselves) and each value's index."""
    distinct = sorted(set(values), key=lambda v: (isinstance(v, str), v))
    if len(distinct) <= BINS or isinstance(distinct[0], str):
        where = {v: i for i, v in enumerate(distinct)}
        return distinct, [where[v] for v in values]
    lo, hi = float(distinct[0]), float(distinct[-1])
    edges = np.linspace(lo, hi, BINS + 1)
    idx = np.clip(
        np.searchsorted(edges, np.asarray(values, dtype=float), side="right") - 1, 0, BINS - 1
    )
    centres = list(0.5 * (edges[:-1] + edges[1:]))
    return centres, [int(i) for i in idx]


def _label(name: str) -> str:
    unit = PARAMETERS[name].unit
    return f"{name} [{unit}]" if unit else name


def plot_survival(
    rows: Sequence[dict[str, Any]], varied: Sequence[str], directory: Path
) -> dict[str, Path]:
    """``survival-<parameter>.png``: survival rate against the parameter, a line per stabilizer."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = {}
    experiments = list(dict.fromkeys(r["experiment"] for r in rows))
    for name in varied:
        fig, axes = plt.subplots(
            1, len(experiments), figsize=(4.5 * len(experiments), 3.4), squeeze=False
        )
        for ax, experiment in zip(axes[0], experiments):
            rs = [r for r in rows if r["experiment"] == experiment]
            labels, idx = _bins([r[name] for r in rs])
            numeric = not isinstance(labels[0], str)
            x = np.asarray(labels, dtype=float) if numeric else np.arange(len(labels))
            for stab in dict.fromkeys(r["stabilizer"] for r in rs):
                up = np.zeros(len(labels))
                n = np.zeros(len(labels))
                for r, i in zip(rs, idx):
                    if r["stabilizer"] == stab:
                        n[i] += 1
                        up[i] += not r["fell"]
                ok = n > 0
                ax.plot(
                    x[ok],
                    up[ok] / n[ok],
                    STYLES.get(stab, "o-"),
                    ms=SIZES.get(stab, 6),
                    color=COLORS.get(stab),
                    label=f"stabilizer {stab}",
                )
            if not numeric:
                ax.set_xticks(x, [str(v) for v in labels])
            ax.set_ylim(-0.05, 1.05)
            ax.set_xlabel(_label(name))
            ax.set_ylabel("survival rate")
            ax.set_title(experiment)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        fig.tight_layout()
        files[f"survival_{name}"] = directory / f"survival-{name}.png"
        fig.savefig(files[f"survival_{name}"], dpi=110)
        plt.close(fig)
    return files


def map_axes(varied: Sequence[str]) -> tuple[str, str] | None:
    """The two parameters of the 2-D map: push magnitude and direction if both vary."""
    if "push_impulse" in varied and "push_direction" in varied:
        return "push_direction", "push_impulse"
    return (varied[0], varied[1]) if len(varied) >= 2 else None


def plot_map(
    rows: Sequence[dict[str, Any]], axes_names: tuple[str, str], directory: Path
) -> dict[str, Path]:
    """``survival-map.png``: survival over two parameters, a panel per experiment and stabilizer."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xn, yn = axes_names
    panels = list(dict.fromkeys((r["experiment"], r["stabilizer"]) for r in rows))
    fig, axes = plt.subplots(1, len(panels), figsize=(3.6 * len(panels), 3.4), squeeze=False)
    xl, xi = _bins([r[xn] for r in rows])
    yl, yi = _bins([r[yn] for r in rows])
    image = None
    for ax, (experiment, stab) in zip(axes[0], panels):
        up = np.zeros((len(yl), len(xl)))
        n = np.zeros((len(yl), len(xl)))
        for r, i, j in zip(rows, xi, yi):
            if r["experiment"] == experiment and r["stabilizer"] == stab:
                n[j, i] += 1
                up[j, i] += not r["fell"]
        rate = np.where(n > 0, up / np.maximum(n, 1), np.nan)
        image = ax.imshow(rate, origin="lower", cmap="RdYlGn", vmin=0.0, vmax=1.0, aspect="auto")
        ax.set_xticks(range(len(xl)), [_tick(v) for v in xl], fontsize=7)
        ax.set_yticks(range(len(yl)), [_tick(v) for v in yl], fontsize=7)
        ax.set_xlabel(_label(xn))
        ax.set_ylabel(_label(yn))
        ax.set_title(f"{experiment}, stabilizer {stab}", fontsize=9)
    if image is not None:
        fig.colorbar(image, ax=list(axes[0]), label="survival rate", shrink=0.9)
    path = directory / "survival-map.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return {"survival_map": path}


def _tick(v: Any) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def plot_largest_push(rows: Sequence[dict[str, Any]], directory: Path) -> dict[str, Path]:
    """``largest-push.png``: largest push survived per experiment and stabilizer (bars:
    in some direction; hatched: in every direction of the sweep)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    experiments = list(dict.fromkeys(r["experiment"] for r in rows))
    stabs = list(dict.fromkeys(r["stabilizer"] for r in rows))
    fig, ax = plt.subplots(figsize=(1.8 + 1.6 * len(experiments) * len(stabs) / 2, 3.4))
    width = 0.8 / len(stabs)
    for k, stab in enumerate(stabs):
        best, every = [], []
        for experiment in experiments:
            b, e = push_limits(
                [r for r in rows if r["experiment"] == experiment and r["stabilizer"] == stab]
            )
            best.append(0.0 if b is None else b)
            every.append(0.0 if e is None else e)
        x = np.arange(len(experiments)) + (k - 0.5 * (len(stabs) - 1)) * width
        ax.bar(x, best, width, color=COLORS.get(stab), alpha=0.45, label=f"{stab}: some direction")
        ax.bar(x, every, width, color=COLORS.get(stab), label=f"{stab}: every direction")
    ax.set_xticks(range(len(experiments)), experiments)
    ax.set_ylabel("largest push survived [N s]")
    ax.legend(fontsize=7)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    path = directory / "largest-push.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return {"largest_push": path}


def plot_sweep(
    rows: Sequence[dict[str, Any]], varied: Sequence[str], directory: Path
) -> dict[str, Path]:
    """Every plot that the sweep's varied parameters allow."""
    rows = [r for r in rows if r is not None]
    if not rows:
        return {}
    files = plot_survival(rows, varied, directory)
    pair = map_axes(varied)
    if pair is not None:
        files.update(plot_map(rows, pair, directory))
    if "push_impulse" in varied:
        files.update(plot_largest_push(rows, directory))
    return files
