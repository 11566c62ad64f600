"""The ZMP against time with the bounds of the support polygon (``zmp.png``, ``zmp.pdf``).

The paper's stability criterion made visible: the measured ZMP along x and y,
in millimetres in the right-foot frame, between the edges of the support
polygon of each instant (the stance sole in single support, both soles in
double support). The legend sits under the axes, so that it hides no curve.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .plots import _mark_fall, _pyplot, legend_outside, measured_zmp_mm, save
from .units import MM


def support_bounds(
    left_foot: np.ndarray, in_contact: np.ndarray, sole: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """The support polygon's extent along x and y at each instant, right-foot frame [m].

    Args:
        left_foot: (n, 3) left sole centre in the right sole frame [m].
        in_contact: (n, 2) contact flags (left, right).
        sole: sole length and width [m].

    Returns:
        ``(low, high)``, each (n, 2) (x, y); NaN where neither sole touches.
    """
    half = np.array(sole, dtype=float) / 2
    centres = np.stack([left_foot[:, :2], np.zeros((len(left_foot), 2))], axis=1)  # (n, 2, 2)
    down = in_contact[:, :, None] > 0.5
    low = np.where(down, centres - half, np.inf).min(axis=1)
    high = np.where(down, centres + half, -np.inf).max(axis=1)
    none = ~down[:, :, 0].any(axis=1)
    low[none], high[none] = np.nan, np.nan
    return low, high


def plot_zmp(
    a: Mapping[str, np.ndarray],
    directory: Path,
    summary: Mapping[str, Any],
    sole: tuple[float, float],
) -> dict[str, Path]:
    """Write ``zmp.png`` and ``zmp.pdf``; returns them as ``{"zmp": png, "zmp_pdf": pdf}``."""
    plt = _pyplot()
    t = a["t"]
    zmp = measured_zmp_mm(a)
    low, high = support_bounds(a["left_foot_plant"], a["in_contact"], sole)
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 5.6), sharex=True)
    for i, (ax, axis) in enumerate(zip(axes, "xy")):
        ax.fill_between(
            t,
            low[:, i] * MM,
            high[:, i] * MM,
            color="tab:green",
            alpha=0.15,
            lw=0,
            label="support polygon",
        )
        ax.plot(t, zmp[:, i], color="tab:blue", lw=0.8, label="ZMP (measured)")
        _mark_fall(ax, summary)
        ax.set_ylabel(f"ZMP {axis} [mm]")
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("t [s]")
    legend_outside(fig, axes[0], summary)
    return save(fig, Path(directory) / "zmp.png")
