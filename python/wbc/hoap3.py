"""HOAP-3's postures, read from its robot description ``models/hoap3.robot.toml``.

For the benches, the examples and the tests that name HOAP-3; everything else
takes its robot from :mod:`wbc.robot`.
"""

from __future__ import annotations

from .robot import load

_HOAP3 = load("hoap3")

REST_POSTURE: dict[str, float] = dict(_HOAP3.rest)
"""HOAP-3 rest ("zero") posture [rad] by joint name."""

STANDING_POSTURE: dict[str, float] = dict(_HOAP3.start)
"""The start posture of the simulated runs [rad] by joint name: the rest posture with
hip yaw, hip roll and ankle roll at zero (parallel feet flat on the ground)."""
