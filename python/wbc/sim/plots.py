"""Plots of one run, after the paper's figures (matplotlib, Agg backend).

Each plot is written as PNG and PDF, lengths in millimetres (:mod:`.units`),
with its legend under the axes so that it hides no curve.

* ``footprints``: CoM (desired and actual) and measured ZMP over the
  footprints, in the right-foot frame (figures 15, 19, 23). "Actual" is the
  plant's CoM; the controller's own kinematic CoM (from the joint positions it
  was given) is drawn dotted;
* ``margins``: stability margins Mx, My over time (figures 16, 20);
* ``com``: CoM x, y, z, desired and actual, over time (figures 14, 18, 22).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .units import MM

MIN_FORCE = 5.0
"""Total normal force under which the measured ZMP is not drawn [N]."""


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def left_footprints(
    left_foot: np.ndarray, in_contact: np.ndarray, spacing: float = 0.005
) -> np.ndarray:
    """Distinct left-foot positions (x, y) while the left sole is on the ground.

    Args:
        left_foot: (n, 3) left-foot positions in the right-foot frame [m].
        in_contact: (n, 2) contact flags (left, right).
        spacing: positions closer than this to a kept one are merged [m].

    Returns:
        (k, 2) footprint centres, in the order first reached.
    """
    kept: list[np.ndarray] = []
    on = in_contact[:, 0] > 0.5 if len(in_contact) else np.zeros(0, dtype=bool)
    for p in left_foot[on, :2]:
        if not kept or min(float(np.linalg.norm(p - k)) for k in kept) > spacing:
            kept.append(p.copy())
    if not kept and len(left_foot):
        kept.append(left_foot[0, :2].copy())
    return np.array(kept).reshape(-1, 2)


STABILIZER_NAMES = {"off": "off", "paper": "printed law", "on": "project's"}
"""How a title names each stabilizer variant."""


def _title(summary: Mapping[str, Any]) -> str:
    variant = summary.get("stabilizer_variant") or ("on" if summary.get("stabilizer") else "off")
    on = STABILIZER_NAMES.get(str(variant), str(variant))
    status = f"fell at {summary['fall_time']:.2f} s" if summary.get("fell") else "stayed up"
    if summary.get("interrupted"):
        status = "interrupted"
    return f"{summary.get('experiment', '')} - stabilizer {on} - {status}"


def _mark_fall(ax: Any, summary: Mapping[str, Any]) -> None:
    if summary.get("fell") and summary.get("fall_time") is not None:
        ax.axvline(summary["fall_time"], color="k", ls=":", lw=1.0, label="fall")
    if summary.get("reference_start") is not None:
        ax.axvline(
            summary["reference_start"], color="0.6", ls="--", lw=0.8, label="reference starts"
        )


def measured_zmp_mm(a: Mapping[str, np.ndarray]) -> np.ndarray:
    """The measured ZMP [mm], NaN while the feet carry less than :data:`MIN_FORCE`."""
    loaded = a["normal_force"].sum(axis=1) > MIN_FORCE
    return np.where(loaded[:, None], a["zmp"], np.nan) * MM


def legend_outside(fig: Any, ax: Any, summary: Mapping[str, Any]) -> None:
    """The legend of ``ax`` in rows under the figure, outside the axes: it hides no curve."""
    handles, labels = ax.get_legend_handles_labels()
    fig.set_layout_engine("constrained")
    fig.suptitle(_title(summary), fontsize=10)
    fig.legend(
        handles,
        labels,
        loc="outside lower center",
        ncol=min(len(labels), 4) or 1,
        fontsize=8,
        frameon=False,
    )


def save(fig: Any, path: Path) -> dict[str, Path]:
    """Write ``fig`` as ``path`` (PNG) and beside it as PDF; close it; returns both by kind."""
    plt = _pyplot()
    pdf = path.with_suffix(".pdf")
    fig.savefig(path, dpi=120)
    fig.savefig(pdf)
    plt.close(fig)
    return {path.stem: path, f"{path.stem}_pdf": pdf}


def plot_footprints(
    a: Mapping[str, np.ndarray],
    path: Path,
    summary: Mapping[str, Any],
    sole: tuple[float, float],
) -> dict[str, Path]:
    """CoM and ZMP trajectories over the sole rectangles ``sole`` (length, width) [m],
    the right foot at the origin."""
    from matplotlib.patches import Rectangle

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 6.4))
    centres = [np.zeros(2), *left_footprints(a["left_foot_plant"], a["in_contact"])]
    for i, c in enumerate(centres):
        ax.add_patch(
            Rectangle(
                (MM * (c[0] - 0.5 * sole[0]), MM * (c[1] - 0.5 * sole[1])),
                MM * sole[0],
                MM * sole[1],
                fill=True,
                fc="0.88",
                ec="0.35",
                lw=1.0,
                label="footprints" if i == 0 else None,
            )
        )
    zmp = measured_zmp_mm(a)
    ax.plot(zmp[:, 0], zmp[:, 1], color="tab:blue", lw=0.6, alpha=0.8, label="ZMP (measured)")
    ax.plot(
        MM * a["com_desired"][:, 0],
        MM * a["com_desired"][:, 1],
        "--",
        color="tab:red",
        lw=1.0,
        label="CoM desired",
    )
    ax.plot(
        MM * a["com_plant"][:, 0],
        MM * a["com_plant"][:, 1],
        color="tab:green",
        lw=1.2,
        label="CoM (plant)",
    )
    ax.plot(
        MM * a["com"][:, 0],
        MM * a["com"][:, 1],
        ":",
        color="tab:purple",
        lw=1.0,
        label="CoM (controller's kinematics)",
    )
    ax.set_xlabel("x [mm] (right-foot frame)")
    ax.set_ylabel("y [mm]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.3)
    legend_outside(fig, ax, summary)
    return save(fig, path)


def plot_margins(
    a: Mapping[str, np.ndarray], path: Path, summary: Mapping[str, Any]
) -> dict[str, Path]:
    """Stability margins Mx and My over time, and the support margin."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 4.0))
    t = a["t"]
    ax.plot(t, MM * a["mx"], label="Mx", color="tab:blue", lw=1.0)
    ax.plot(t, MM * a["my"], label="My", color="tab:orange", lw=1.0)
    if "support_margin" in a:
        ax.plot(t, MM * a["support_margin"], label="support", color="tab:green", lw=0.8)
    ax.axhline(0.0, color="k", lw=0.6)
    _mark_fall(ax, summary)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("margin [mm]")
    mx, my = summary.get("mx_min"), summary.get("my_min")
    if mx is not None and my is not None:
        label = f"t [s]    (Mx_min = {MM * mx:.1f} mm, My_min = {MM * my:.1f} mm"
        s = summary.get("support_margin_min")
        label += ")" if s is None else f", support_min = {MM * s:.1f} mm)"
        ax.set_xlabel(label)
    ax.grid(True, lw=0.3)
    legend_outside(fig, ax, summary)
    return save(fig, path)


def plot_com(
    a: Mapping[str, np.ndarray], path: Path, summary: Mapping[str, Any]
) -> dict[str, Path]:
    """CoM components x, y, z, desired and actual, over time."""
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 6.8), sharex=True)
    t = a["t"]
    for k, (ax, name) in enumerate(zip(axes, "xyz")):
        ax.plot(t, MM * a["com_desired"][:, k], "--", color="tab:red", lw=1.0, label="desired")
        ax.plot(t, MM * a["com_plant"][:, k], color="tab:green", lw=1.0, label="actual (plant)")
        ax.plot(
            t, MM * a["com"][:, k], ":", color="tab:purple", lw=1.0, label="controller's kinematics"
        )
        _mark_fall(ax, summary)
        ax.set_ylabel(f"CoM {name} [mm]")
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("t [s]")
    legend_outside(fig, axes[0], summary)
    return save(fig, path)


def plot_run(
    a: Mapping[str, np.ndarray],
    directory: Path,
    summary: Mapping[str, Any],
    sole: tuple[float, float],
) -> dict[str, Path]:
    """Write the three plots of a run into ``directory`` (PNG and PDF); returns them by kind.

    ``sole`` is the sole rectangle (length, width) [m] of the configuration's ``[feet]``.
    """
    directory = Path(directory)
    return {
        **plot_footprints(a, directory / "footprints.png", summary, sole),
        **plot_margins(a, directory / "margins.png", summary),
        **plot_com(a, directory / "com.png", summary),
    }
