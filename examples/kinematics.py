"""Kinematics queries on HOAP-3: frame placements, Jacobians and the centre of mass.

Run: ``python examples/kinematics.py`` (needs only ``pip install .`` from a checkout, no extra).
"""

from __future__ import annotations

import numpy as np
import wbc
import wbc.models
from wbc.hoap3 import REST_POSTURE


def main() -> None:
    """Print where the feet and the CoM are at the rest posture, and a Jacobian's shape."""
    model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
    q = np.array([REST_POSTURE[name] for name in model.joint_names])
    print(f"{model.name}: {model.nq} joints, {model.total_mass:.4f} kg")

    left = model.frame_placement(q, "L_FOOT", reference="R_FOOT")
    print(f"left sole in the right sole frame [m]: {np.round(left[:3, 3], 4)}")
    com = model.com(q, reference="R_FOOT")
    print(f"CoM in the right sole frame [m]:       {np.round(com, 4)}")

    jac = model.frame_jacobian(q, "L_FOOT", reference="R_FOOT")
    print(f"left-foot Jacobian: {jac.shape[0]} x {jac.shape[1]} (linear rows, then angular)")
    # A small joint step moves the foot by the Jacobian times the step, to first order.
    dq = 1e-6 * np.ones(model.nq)
    moved = model.frame_placement(q + dq, "L_FOOT", reference="R_FOOT")[:3, 3]
    print(f"first-order error of J dq: {np.linalg.norm(moved - left[:3, 3] - jac[:3] @ dq):.1e} m")


if __name__ == "__main__":
    main()
