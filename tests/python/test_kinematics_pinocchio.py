"""wbc's kinematics through its Python API, against Pinocchio and against the HOAP-3 data of docs/design.md.

Pinocchio (PyPI ``pin``) loads the same URDF file with a fixed base. Joints are
matched by name and frames by link name (Pinocchio BODY frames); a continuous joint
is a (cos, sin) pair in Pinocchio's q and one column of its Jacobians. Pinocchio's
fixed-base centre of mass leaves out the inertia it attaches to the universe (the
root link and links fixed to it); the reference side adds it back.

Relative Jacobians on Pinocchio's side are built from its LOCAL_WORLD_ALIGNED frame
Jacobians and placements:
J_rel = blockdiag(R_r^T, R_r^T) [Jv_f - Jv_r + [p_f - p_r]x Jw_r ; Jw_f - Jw_r],
and for the CoM: R_r^T (Jc - Jv_r + [c - p_r]x Jw_r).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import wbc
from conftest import HOAP3_URDF, MaxErrors
from random_urdf import RandomTree, random_configuration, random_tree

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover - the test extra installs it
    pin = None

needs_pinocchio = pytest.mark.skipif(pin is None, reason="Pinocchio (pip install pin) is missing")

TOL = 1e-9
N_RANDOM_CONFIGURATIONS = 20
N_RANDOM_TREES = 25
CONFIGURATIONS_PER_TREE = 4


def skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class PinocchioSide:
    """Pinocchio's answers to the questions wbc.Model answers, in wbc's joint order."""

    def __init__(self, urdf: Path, model: wbc.Model) -> None:
        self.model = pin.buildModelFromUrdf(str(urdf))
        self.data = self.model.createData()
        assert self.model.nv == model.nq
        self.q_slots = []  # (idx_q, nq) in Pinocchio's q, per wbc joint
        self.columns = []  # idx_v in Pinocchio's velocity, per wbc joint
        for name in model.joint_names:
            assert self.model.existJointName(name), name
            joint = self.model.joints[self.model.getJointId(name)]
            assert joint.nv == 1, name
            self.q_slots.append((joint.idx_q, joint.nq))
            self.columns.append(joint.idx_v)
        assert sorted(self.columns) == list(range(model.nq))
        # Fixed-base Pinocchio keeps the root link (and what is fixed to it) as the
        # universe's inertia, outside its centre-of-mass sums.
        self.universe = self.model.inertias[0]

    def frame_id(self, name: str) -> int:
        assert self.model.existFrame(name, pin.BODY), name
        return self.model.getFrameId(name, pin.BODY)

    def q(self, q: np.ndarray) -> np.ndarray:
        qp = pin.neutral(self.model)
        for value, (idx, nq) in zip(q, self.q_slots):
            if nq == 2:  # continuous joint: (cos, sin)
                qp[idx], qp[idx + 1] = np.cos(value), np.sin(value)
            else:
                qp[idx] = value
        return qp

    def update(self, q: np.ndarray) -> None:
        qp = self.q(q)
        pin.forwardKinematics(self.model, self.data, qp)
        pin.computeJointJacobians(self.model, self.data, qp)
        pin.updateFramePlacements(self.model, self.data)
        jc = pin.jacobianCenterOfMass(self.model, self.data, qp, False)
        m_moving = self.data.mass[0]
        m0 = self.universe.mass
        self.total_mass = m_moving + m0
        self.com_world = (m_moving * self.data.com[0] + m0 * self.universe.lever) / self.total_mass
        self.com_jac_world = (m_moving / self.total_mass) * jc[:, self.columns]

    def placement(self, frame: str) -> np.ndarray:
        return self.data.oMf[self.frame_id(frame)].homogeneous.copy()

    def world_jacobian(self, frame: str) -> np.ndarray:
        j = pin.getFrameJacobian(
            self.model, self.data, self.frame_id(frame), pin.LOCAL_WORLD_ALIGNED
        )
        return j[:, self.columns]

    def relative_placement(self, frame: str, reference: str) -> np.ndarray:
        return np.linalg.inv(self.placement(reference)) @ self.placement(frame)

    def relative_jacobian(self, frame: str, reference: str) -> np.ndarray:
        jf, jr = self.world_jacobian(frame), self.world_jacobian(reference)
        tf, tr = self.placement(frame), self.placement(reference)
        rt = tr[:3, :3].T
        lin = jf[:3] - jr[:3] + skew(tf[:3, 3] - tr[:3, 3]) @ jr[3:]
        ang = jf[3:] - jr[3:]
        return np.vstack([rt @ lin, rt @ ang])

    def relative_com(self, reference: str) -> np.ndarray:
        tr = self.placement(reference)
        return tr[:3, :3].T @ (self.com_world - tr[:3, 3])

    def relative_com_jacobian(self, reference: str) -> np.ndarray:
        jr = self.world_jacobian(reference)
        tr = self.placement(reference)
        d = self.com_world - tr[:3, 3]
        return tr[:3, :3].T @ (self.com_jac_world - jr[:3] + skew(d) @ jr[3:])


def compare(
    model: wbc.Model,
    ref: PinocchioSide,
    q: np.ndarray,
    reference: str,
    errors: MaxErrors,
    label: str,
) -> None:
    """Every placement, frame Jacobian (absolute and relative), CoM and CoM Jacobian."""

    def check(quantity: str, ours: np.ndarray, theirs: np.ndarray, what: str) -> None:
        assert ours.shape == theirs.shape, (quantity, what)
        err = float(np.max(np.abs(ours - theirs))) if ours.size else 0.0
        errors.record(f"{label}: {quantity}", err)
        assert err <= TOL, f"{quantity} of {what}: max difference {err:.3e}"

    ref.update(q)
    assert model.total_mass == pytest.approx(ref.total_mass, abs=1e-12)
    for frame in model.frame_names:
        check("placement", model.frame_placement(q, frame), ref.placement(frame), frame)
        check(
            "placement relative",
            model.frame_placement(q, frame, reference),
            ref.relative_placement(frame, reference),
            frame,
        )
        check("frame Jacobian", model.frame_jacobian(q, frame), ref.world_jacobian(frame), frame)
        check(
            "frame Jacobian relative",
            model.frame_jacobian(q, frame, reference),
            ref.relative_jacobian(frame, reference),
            frame,
        )
    check("CoM", model.com(q), ref.com_world, "CoM")
    check("CoM relative", model.com(q, reference), ref.relative_com(reference), "CoM")
    check("CoM Jacobian", model.com_jacobian(q), ref.com_jac_world, "CoM")
    check(
        "CoM Jacobian relative",
        model.com_jacobian(q, reference),
        ref.relative_com_jacobian(reference),
        "CoM",
    )


# --- HOAP-3 ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def hoap3_pin(hoap3: wbc.Model) -> PinocchioSide:
    if pin is None:
        pytest.skip("Pinocchio (pip install pin) is missing")
    return PinocchioSide(HOAP3_URDF, hoap3)


def hoap3_random_configurations(model: wbc.Model) -> list[np.ndarray]:
    rng = np.random.default_rng(20210614)
    lo, hi = model.lower_limits, model.upper_limits
    return [rng.uniform(lo, hi) for _ in range(N_RANDOM_CONFIGURATIONS)]


@needs_pinocchio
def test_hoap3_joints_and_limits_match_pinocchio(hoap3: wbc.Model, hoap3_pin: PinocchioSide):
    assert hoap3.nq == 26
    assert hoap3.name == hoap3_pin.model.name
    assert set(hoap3.joint_names) == set(hoap3_pin.model.names[1:])
    slots = [idx for idx, _ in hoap3_pin.q_slots]
    np.testing.assert_array_equal(hoap3.lower_limits, hoap3_pin.model.lowerPositionLimit[slots])
    np.testing.assert_array_equal(hoap3.upper_limits, hoap3_pin.model.upperPositionLimit[slots])
    body_frames = {f.name for f in hoap3_pin.model.frames if f.type == pin.BODY}
    assert set(hoap3.frame_names) == body_frames


@needs_pinocchio
@pytest.mark.parametrize(
    "which", ["zero", "rest", *[f"random-{i}" for i in range(N_RANDOM_CONFIGURATIONS)]]
)
def test_hoap3_matches_pinocchio(
    which: str,
    hoap3: wbc.Model,
    hoap3_rest: np.ndarray,
    hoap3_pin: PinocchioSide,
    max_errors: MaxErrors,
):
    if which == "zero":
        q = np.zeros(hoap3.nq)
    elif which == "rest":
        q = hoap3_rest
    else:
        q = hoap3_random_configurations(hoap3)[int(which.split("-")[1])]
    compare(hoap3, hoap3_pin, q, "R_FOOT", max_errors, "HOAP-3")


# --- Unitree G1 (example-robot-data), with the frames its configuration declares --------


def _g1() -> object:
    import wbc.robot

    try:
        return wbc.robot.load("g1")
    except wbc.robot.RobotError as e:  # pragma: no cover - the test extra installs it
        pytest.skip(str(e))


@pytest.fixture(scope="module")
def g1_pin() -> tuple[wbc.Model, PinocchioSide, object]:
    if pin is None:
        pytest.skip("Pinocchio (pip install pin) is missing")
    robot = _g1()
    model = robot.model()  # type: ignore[attr-defined]
    ref = PinocchioSide(robot.urdf, model)  # type: ignore[attr-defined]
    # The configuration's extra frames, declared on Pinocchio's side too.
    for frame in robot.frames.extra:  # type: ignore[attr-defined]
        parent = ref.model.frames[ref.frame_id(frame["parent"])]
        joint = parent.parentJoint if hasattr(parent, "parentJoint") else parent.parent
        offset = pin.SE3(
            pin.rpy.rpyToMatrix(*frame.get("rpy", (0.0, 0.0, 0.0))), np.array(frame["xyz"])
        )
        ref.model.addFrame(
            pin.Frame(
                frame["name"],
                joint,
                ref.frame_id(frame["parent"]),
                parent.placement * offset,
                pin.BODY,
            )
        )
    ref.data = ref.model.createData()
    return model, ref, robot


@needs_pinocchio
def test_g1_joints_frames_and_limits_match_pinocchio(g1_pin) -> None:
    model, ref, _ = g1_pin
    assert model.nq == 29
    assert model.total_mass == pytest.approx(33.34114202, abs=1e-8)
    slots = [idx for idx, _ in ref.q_slots]
    np.testing.assert_array_equal(model.lower_limits, ref.model.lowerPositionLimit[slots])
    np.testing.assert_array_equal(model.upper_limits, ref.model.upperPositionLimit[slots])
    body_frames = {f.name for f in ref.model.frames if f.type == pin.BODY}
    assert set(model.frame_names) == body_frames
    assert {"left_sole", "right_sole"} <= set(model.frame_names)


@needs_pinocchio
@pytest.mark.parametrize("which", ["zero", "start", "random-0", "random-1", "random-2"])
def test_g1_matches_pinocchio(which: str, g1_pin, max_errors: MaxErrors) -> None:
    model, ref, robot = g1_pin
    if which == "zero":
        q = np.zeros(model.nq)
    elif which == "start":
        q = robot.posture(model.joint_names, "start")
    else:
        rng = np.random.default_rng(int(which.split("-")[1]))
        q = rng.uniform(model.lower_limits, model.upper_limits)
    compare(model, ref, q, "right_sole", max_errors, "G1")


@needs_pinocchio
def test_g1_soles_lie_on_the_urdf_contact_points(g1_pin) -> None:
    """The declared sole frames are 0.035 m under the ankle-roll links, on the plane of
    the four contact spheres (radius 5 mm, centres 0.03 m under the link) of the URDF."""
    model = g1_pin[0]
    q = np.zeros(model.nq)
    for side in ("left", "right"):
        sole = model.frame_placement(q, f"{side}_sole", f"{side}_ankle_roll_link")
        np.testing.assert_allclose(sole[:3, 3], [0.035, 0.0, -0.035], atol=1e-15)
        np.testing.assert_allclose(sole[:3, :3], np.eye(3), atol=1e-15)


# --- random trees ---------------------------------------------------------------------


@pytest.fixture(scope="module", params=range(N_RANDOM_TREES), ids=lambda s: f"tree-{s}")
def tree(request: pytest.FixtureRequest, tmp_path_factory) -> tuple[RandomTree, Path]:
    generated = random_tree(int(request.param))
    path = tmp_path_factory.mktemp("urdf") / f"random_{request.param}.urdf"
    path.write_text(generated.urdf)
    return generated, path


def test_random_tree_shape(tree: tuple[RandomTree, Path]):
    generated, path = tree
    model = wbc.Model.from_urdf(path)
    assert 8 <= len(model.frame_names) <= 15
    assert set(model.frame_names) == set(generated.link_names)
    assert set(model.joint_names) == set(generated.movable_joints)
    lo = [generated.lower[n] for n in model.joint_names]
    hi = [generated.upper[n] for n in model.joint_names]
    np.testing.assert_array_equal(model.lower_limits, lo)
    np.testing.assert_array_equal(model.upper_limits, hi)


def test_random_trees_cover_every_joint_type():
    kinds = set()
    for seed in range(N_RANDOM_TREES):
        kinds |= set(random_tree(seed).movable_joints.values())
        assert "fixed" in random_tree(seed).urdf
    assert kinds == {"revolute", "continuous", "prismatic"}


@needs_pinocchio
def test_random_tree_matches_pinocchio(tree: tuple[RandomTree, Path], max_errors: MaxErrors):
    generated, path = tree
    model = wbc.Model.from_urdf(path)
    ref = PinocchioSide(path, model)
    rng = np.random.default_rng(len(generated.urdf))
    # Relative quantities in a link deep in the tree (the last in wbc's order).
    reference = model.frame_names[-1]
    configurations = [np.zeros(model.nq)] + [
        random_configuration(generated, model.joint_names, rng)
        for _ in range(CONFIGURATIONS_PER_TREE - 1)
    ]
    for q in configurations:
        compare(model, ref, q, reference, max_errors, "random trees")
    # And in another link picked at random.
    other = str(rng.choice(model.frame_names))
    compare(model, ref, configurations[-1], other, max_errors, "random trees")


# --- docs/design.md, "HOAP-3 data", through wbc's own API ------------------------------------------------


def test_hoap3_total_mass(hoap3: wbc.Model):
    assert hoap3.total_mass == pytest.approx(8.8024, abs=1e-9)


@pytest.mark.parametrize(
    ("frame", "expected"),
    [
        ("R_FOOT", (-0.021, -0.044, -0.305)),
        ("L_FOOT", (-0.021, 0.044, -0.305)),
        ("R_HAND", (0.1788, -0.111, 0.125)),
        ("L_HAND", (0.1788, 0.111, 0.125)),
        ("HEAD", (-0.020, 0.0, 0.298)),
    ],
)
def test_hoap3_frames_at_zero(hoap3: wbc.Model, frame: str, expected: tuple[float, ...]):
    placement = hoap3.frame_placement(np.zeros(hoap3.nq), frame)
    np.testing.assert_allclose(placement[:3, 3], expected, rtol=0, atol=1e-9)
    # Every link frame is parallel to the root frame at q = 0.
    np.testing.assert_allclose(placement[:3, :3], np.eye(3), rtol=0, atol=1e-12)


def test_hoap3_soles_at_rest(hoap3: wbc.Model, hoap3_rest: np.ndarray):
    # docs/design.md gives these to 4 digits.
    for frame, side in (("R_FOOT", -1.0), ("L_FOOT", 1.0)):
        p = hoap3.frame_placement(hoap3_rest, frame)[:3, 3]
        np.testing.assert_allclose(p, (-0.0251, side * 0.0634, -0.3011), rtol=0, atol=1e-4)


def test_hoap3_com_height_above_soles(hoap3: wbc.Model, hoap3_rest: np.ndarray):
    q0 = np.zeros(hoap3.nq)
    assert hoap3.com(q0, "R_FOOT")[2] == pytest.approx(0.317, abs=1e-3)
    assert hoap3.com(q0, "L_FOOT")[2] == pytest.approx(0.317, abs=1e-3)
    # In the sole frame at q = 0 (soles parallel to the waist), the same number.
    assert hoap3.com(q0)[2] - hoap3.frame_placement(q0, "R_FOOT")[2, 3] == pytest.approx(
        0.317, abs=1e-3
    )
    np.testing.assert_allclose(hoap3.com(q0), (-0.0218, 0.0003, 0.0124), rtol=0, atol=1e-4)
    # At rest, 0.306 m above the soles along the waist's vertical.
    height = hoap3.com(hoap3_rest)[2] - hoap3.frame_placement(hoap3_rest, "R_FOOT")[2, 3]
    assert height == pytest.approx(0.306, abs=1e-3)
