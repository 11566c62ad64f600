"""The ZMP-against-time plot and the support bounds it draws."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from wbc.sim.zmp_plot import plot_zmp, support_bounds

SOLE = (0.1, 0.06)
LEFT = np.array([[0.02, 0.12, 0.0]] * 4)


def test_support_bounds_follow_the_feet_in_contact() -> None:
    contact = np.array([[1, 1], [0, 1], [1, 0], [0, 0]])
    low, high = support_bounds(LEFT, contact, SOLE)
    # Both soles: from the right sole's back and outer edges to the left sole's front and outer.
    np.testing.assert_allclose(low[0], [-0.05, -0.03])
    np.testing.assert_allclose(high[0], [0.07, 0.15])
    # Right sole only, at the origin.
    np.testing.assert_allclose(low[1], [-0.05, -0.03])
    np.testing.assert_allclose(high[1], [0.05, 0.03])
    # Left sole only.
    np.testing.assert_allclose(low[2], [-0.03, 0.09])
    np.testing.assert_allclose(high[2], [0.07, 0.15])
    # In the air: no bounds.
    assert np.isnan(low[3]).all() and np.isnan(high[3]).all()


def test_plot_writes_png_and_pdf(tmp_path: Path) -> None:
    n = 200
    t = np.arange(n) * 1e-3
    arrays = {
        "t": t,
        "zmp": np.c_[0.01 * np.sin(20 * t), 0.06 * np.ones(n)],
        "normal_force": np.full((n, 2), 40.0),
        "in_contact": np.ones((n, 2)),
        "left_foot_plant": np.repeat(LEFT[:1], n, axis=0),
    }
    summary = {"experiment": "stability", "stabilizer": True, "fell": False}
    files = plot_zmp(arrays, tmp_path, summary, SOLE)
    assert files == {"zmp": tmp_path / "zmp.png", "zmp_pdf": tmp_path / "zmp.pdf"}
    assert files["zmp"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert files["zmp_pdf"].read_bytes()[:5] == b"%PDF-"
