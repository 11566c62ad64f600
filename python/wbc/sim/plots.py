"""Plots of one run, after the paper's figures (matplotlib, Agg backend).

* ``footprints.png``: CoM (desired and actual) and measured ZMP over the
  footprints, in the right-foot frame (figures 15, 19, 23);

"Actual" is the plant's CoM; the controller's own kinematic CoM (from the
joint positions it was given) is drawn dotted.
* ``margins.png``: stability margins Mx, My over time (figures 16, 20);
* ``com.png``: CoM x, y, z, desired and actual, over time (figures 14, 18, 22).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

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


def _title(summary: Mapping[str, Any]) -> str:
    on = "on" if summary.get("stabilizer") else "off"
    status = f"fell at {summary['fall_time']:.2f} s" if summary.get("fell") else "stayed up"
    if summary.get("interrupted"):
        status = "interrupted"
    return f"{summary.get('experiment', '')} - stabilizer {on} - {status}"


def _mark_fall(ax: Any, summary: Mapping[str, Any]) -> None:
    if summary.get("fell") and summary.get("fall_time") is not None:
        ax.axvline(summary["fall_time"], color="k", ls=":", lw=1.0, label="fall")
    if summary.get("reference_start") is not None:
        ax.axvline(summary["reference_start"], color="0.6", ls="--", lw=0.8)


def plot_footprints(
    a: Mapping[str, np.ndarray],
    path: Path,
    summary: Mapping[str, Any],
    sole: tuple[float, float],
) -> Path:
    """CoM and ZMP trajectories over the sole rectangles ``sole`` (length, width) [m],
    the right foot at the origin."""
    from matplotlib.patches import Rectangle

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    centres = [np.zeros(2), *left_footprints(a["left_foot_plant"], a["in_contact"])]
    for i, c in enumerate(centres):
        ax.add_patch(
            Rectangle(
                (c[0] - 0.5 * sole[0], c[1] - 0.5 * sole[1]),
                sole[0],
                sole[1],
                fill=True,
                fc="0.88",
                ec="0.35",
                lw=1.0,
                label="footprints" if i == 0 else None,
            )
        )
    loaded = a["normal_force"].sum(axis=1) > MIN_FORCE
    zmp = np.where(loaded[:, None], a["zmp"], np.nan)
    ax.plot(zmp[:, 0], zmp[:, 1], color="tab:blue", lw=0.6, alpha=0.8, label="ZMP (measured)")
    ax.plot(
        a["com_desired"][:, 0],
        a["com_desired"][:, 1],
        "--",
        color="tab:red",
        lw=1.0,
        label="CoM desired",
    )
    ax.plot(
        a["com_plant"][:, 0], a["com_plant"][:, 1], color="tab:green", lw=1.2, label="CoM (plant)"
    )
    ax.plot(
        a["com"][:, 0],
        a["com"][:, 1],
        ":",
        color="tab:purple",
        lw=1.0,
        label="CoM (controller's kinematics)",
    )
    ax.set_xlabel("x [m] (right-foot frame)")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(_title(summary), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_margins(a: Mapping[str, np.ndarray], path: Path, summary: Mapping[str, Any]) -> Path:
    """Stability margins Mx and My over time."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    t = a["t"]
    ax.plot(t, 100.0 * a["mx"], label="Mx", color="tab:blue", lw=1.0)
    ax.plot(t, 100.0 * a["my"], label="My", color="tab:orange", lw=1.0)
    ax.axhline(0.0, color="k", lw=0.6)
    _mark_fall(ax, summary)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("margin [cm]")
    mx, my = summary.get("mx_min"), summary.get("my_min")
    if mx is not None and my is not None:
        ax.text(
            0.01,
            0.02,
            f"Mx_min = {100 * mx:.2f} cm, My_min = {100 * my:.2f} cm",
            transform=ax.transAxes,
            fontsize=8,
        )
    ax.grid(True, lw=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(_title(summary), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_com(a: Mapping[str, np.ndarray], path: Path, summary: Mapping[str, Any]) -> Path:
    """CoM components x, y, z, desired and actual, over time."""
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 6.4), sharex=True)
    t = a["t"]
    for k, (ax, name) in enumerate(zip(axes, "xyz")):
        ax.plot(t, a["com_desired"][:, k], "--", color="tab:red", lw=1.0, label="desired")
        ax.plot(t, a["com_plant"][:, k], color="tab:green", lw=1.0, label="actual (plant)")
        ax.plot(t, a["com"][:, k], ":", color="tab:purple", lw=1.0, label="controller's kinematics")
        _mark_fall(ax, summary)
        ax.set_ylabel(f"CoM {name} [m]")
        ax.grid(True, lw=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(_title(summary), fontsize=9)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_run(
    a: Mapping[str, np.ndarray],
    directory: Path,
    summary: Mapping[str, Any],
    sole: tuple[float, float],
) -> dict[str, Path]:
    """Write the three plots of a run into ``directory``; returns them by kind.

    ``sole`` is the sole rectangle (length, width) [m] of the configuration's ``[feet]``.
    """
    directory = Path(directory)
    return {
        "footprints": plot_footprints(a, directory / "footprints.png", summary, sole),
        "margins": plot_margins(a, directory / "margins.png", summary),
        "com": plot_com(a, directory / "com.png", summary),
    }
