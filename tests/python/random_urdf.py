"""Random URDF trees, to compare wbc's kinematics with Pinocchio's on more than one robot.

A tree has 8 to 15 links. Each non-root link hangs from an earlier one by a joint of a
random type (revolute, continuous, prismatic or fixed; every type appears at least
once), with a random origin (xyz and rpy) and a random axis of non-unit length (some
axes along a signed coordinate axis, some oblique). Links have random masses, centres
of mass and positive-definite inertia tensors (principal moments satisfying the
triangle inequality, rotated by a random rotation) behind an inertial origin with its
own rpy; a few links have no <inertial> element at all. Links and joints are written
in a shuffled order, so that a loader's joint order need not match the declaration
order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")


@dataclass(frozen=True)
class RandomTree:
    """A generated URDF document and what a test needs to know about it."""

    urdf: str
    link_names: list[str]
    movable_joints: dict[str, str]  # joint name -> joint type
    lower: dict[str, float]
    upper: dict[str, float]


def _num(x: float) -> str:
    """A float written so that it reads back exactly."""
    return repr(float(x))


def _fmt(v: np.ndarray | list[float]) -> str:
    return " ".join(_num(x) for x in v)


def _rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation matrix."""
    quat = rng.normal(size=4)
    w, x, y, z = quat / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _axis(rng: np.random.Generator) -> np.ndarray:
    length = rng.uniform(0.3, 3.0)
    if rng.random() < 0.4:
        axis = np.zeros(3)
        axis[rng.integers(3)] = rng.choice([-1.0, 1.0])
    else:
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
    return axis * length


def _inertial(rng: np.random.Generator) -> str:
    mass = rng.uniform(0.05, 3.0)
    com = rng.uniform(-0.1, 0.1, size=3)
    rpy = rng.uniform(-np.pi, np.pi, size=3)
    # Principal moments a <= b + c etc.: draw them from the ones of a solid box.
    sx, sy, sz = rng.uniform(0.02, 0.3, size=3)
    moments = mass / 12.0 * np.array([sy**2 + sz**2, sx**2 + sz**2, sx**2 + sy**2])
    r = _rotation(rng)
    inertia = r @ np.diag(moments) @ r.T
    return (
        "    <inertial>\n"
        f'      <origin xyz="{_fmt(com)}" rpy="{_fmt(rpy)}"/>\n'
        f'      <mass value="{_num(mass)}"/>\n'
        f'      <inertia ixx="{_num(inertia[0, 0])}" ixy="{_num(inertia[0, 1])}" '
        f'ixz="{_num(inertia[0, 2])}" iyy="{_num(inertia[1, 1])}" '
        f'iyz="{_num(inertia[1, 2])}" izz="{_num(inertia[2, 2])}"/>\n'
        "    </inertial>\n"
    )


def random_tree(seed: int) -> RandomTree:
    """The random tree of that seed (the same document for the same seed)."""
    rng = np.random.default_rng(seed)
    n_links = int(rng.integers(8, 16))
    names = [f"link_{seed}_{i}" for i in range(n_links)]

    types = list(JOINT_TYPES) + [
        str(rng.choice(JOINT_TYPES)) for _ in range(n_links - 1 - len(JOINT_TYPES))
    ]
    rng.shuffle(types)

    links = []
    for i, name in enumerate(names):
        # Every fifth link (not the root) has no <inertial>: zero mass.
        body = "" if (i % 5 == 4) else _inertial(rng)
        links.append(f'  <link name="{name}">\n{body}  </link>\n')

    joints = []
    movable: dict[str, str] = {}
    lower: dict[str, float] = {}
    upper: dict[str, float] = {}
    for i in range(1, n_links):
        parent = names[int(rng.integers(i))]
        kind = types[i - 1]
        jname = f"joint_{seed}_{i}"
        xyz = rng.uniform(-0.3, 0.3, size=3)
        rpy = rng.uniform(-np.pi, np.pi, size=3)
        lines = [
            f'  <joint name="{jname}" type="{kind}">',
            f'    <parent link="{parent}"/>',
            f'    <child link="{names[i]}"/>',
            f'    <origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/>',
        ]
        if kind != "fixed":
            lines.append(f'    <axis xyz="{_fmt(_axis(rng))}"/>')
            movable[jname] = kind
        if kind == "revolute":
            lo, hi = -float(rng.uniform(0.1, 2.5)), float(rng.uniform(0.1, 2.5))
        elif kind == "prismatic":
            lo, hi = -float(rng.uniform(0.05, 0.3)), float(rng.uniform(0.05, 0.3))
        else:
            lo = hi = None
        if lo is not None:
            lines.append(
                f'    <limit lower="{_num(lo)}" upper="{_num(hi)}" effort="10" velocity="5"/>'
            )
            lower[jname], upper[jname] = float(lo), float(hi)
        elif kind == "continuous":
            lines.append('    <limit effort="10" velocity="5"/>')
            lower[jname], upper[jname] = -np.inf, np.inf
        lines.append("  </joint>\n")
        joints.append("\n".join(lines))

    order = [*links, *joints]
    rng.shuffle(order)
    urdf = f'<?xml version="1.0"?>\n<robot name="random_{seed}">\n{"".join(order)}</robot>\n'
    return RandomTree(urdf, names, movable, lower, upper)


def random_configuration(tree: RandomTree, joint_names: list[str], rng: np.random.Generator):
    """A configuration in the order of ``joint_names``: inside the limits of bounded
    joints, in [-pi, pi] for continuous ones."""
    q = np.empty(len(joint_names))
    for i, name in enumerate(joint_names):
        lo, hi = tree.lower[name], tree.upper[name]
        q[i] = rng.uniform(-np.pi, np.pi) if not np.isfinite(lo) else rng.uniform(lo, hi)
    return q
