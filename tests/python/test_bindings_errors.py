"""What the bindings raise, and what they accept.

Bad robot descriptions raise ``wbc.ModelError`` (a ``ValueError``) whose message
names the element at fault, whether the URDF comes from a file or a string. Bad
queries raise ``KeyError`` (unknown frame), ``ValueError`` (shape, length,
non-finite entries) or ``TypeError`` (not real numbers). No error leaves a model
unusable.
"""

from __future__ import annotations

import re
import threading
from pathlib import Path

import numpy as np
import pytest
import wbc

INERTIAL = (
    '<inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/>'
    '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
)


def link(name: str, inertial: str = INERTIAL) -> str:
    return f'<link name="{name}">{inertial}</link>'


def joint(
    name: str,
    parent: str,
    child: str,
    kind: str = "revolute",
    xyz: str = "0 0 0.2",
    axis: str = "0 0 1",
    limit: str = '<limit lower="-1" upper="1" effort="1" velocity="1"/>',
) -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/>{limit}</joint>'
    )


def robot(*elements: str) -> str:
    return '<?xml version="1.0"?>\n<robot name="bad">' + "".join(elements) + "</robot>"


GOOD = robot(
    link("base"),
    link("upper"),
    link("tip"),
    joint("j1", "base", "upper"),
    joint("j2", "upper", "tip"),
)

BAD_URDFS = {
    "xml error": ("<robot name='bad'><link name='base'></robot>", r"XML"),
    "missing parent link": (
        robot(link("base"), link("upper"), joint("j1", "ghost", "upper")),
        r"joint 'j1'.*parent link 'ghost'",
    ),
    "missing child link": (
        robot(link("base"), joint("j1", "base", "ghost")),
        r"joint 'j1'.*child link 'ghost'",
    ),
    "cycle": (
        robot(link("a"), link("b"), joint("ab", "a", "b"), joint("ba", "b", "a")),
        r"cycle through link '(a|b)'",
    ),
    "cycle beside a root": (
        robot(
            link("root"),
            link("b"),
            link("c"),
            joint("bc", "b", "c"),
            joint("cb", "c", "b"),
        ),
        r"cycle through link '(b|c)'",
    ),
    "several roots": (
        robot(link("base"), link("upper"), link("island")) + "",
        r"several root links: .*base.*upper.*island",
    ),
    "several parents": (
        robot(link("a"), link("b"), link("c"), joint("ac", "a", "c"), joint("bc", "b", "c")),
        r"link 'c' is the child of two joints \('ac' and 'bc'\)",
    ),
    "unknown joint type": (
        robot(link("base"), link("upper"), joint("j1", "base", "upper", kind="hinge")),
        r"joint 'j1'.*unknown joint type 'hinge'",
    ),
    "unsupported joint type": (
        robot(link("base"), link("upper"), joint("j1", "base", "upper", kind="floating")),
        r"joint 'j1'.*'floating' is not supported",
    ),
    "zero axis": (
        robot(link("base"), link("upper"), joint("j1", "base", "upper", axis="0 0 0")),
        r"joint 'j1': axis has zero length",
    ),
    "nan in a joint origin": (
        robot(link("base"), link("upper"), joint("j1", "base", "upper", xyz="0 nan 0.2")),
        r"joint 'j1'.*origin xyz.*not a finite number",
    ),
    "nan in an inertial origin": (
        robot(
            link("base"),
            link("upper", INERTIAL.replace('xyz="0 0 0.1"', 'xyz="0 0 NaN"')),
            joint("j1", "base", "upper"),
        ),
        r"link 'upper' inertial.*origin xyz.*not a finite number",
    ),
    "negative mass": (
        robot(
            link("base"),
            link("upper", INERTIAL.replace('value="1"', 'value="-0.5"')),
            joint("j1", "base", "upper"),
        ),
        r"link 'upper': negative mass -0.5",
    ),
    "inertia not positive semi-definite": (
        robot(
            link("base"),
            link("upper", INERTIAL.replace('ixx="0.01"', 'ixx="-0.02"')),
            joint("j1", "base", "upper"),
        ),
        r"link 'upper': inertia tensor is not positive semi-definite",
    ),
    "lower limit above upper": (
        robot(
            link("base"),
            link("upper"),
            joint(
                "j1",
                "base",
                "upper",
                limit='<limit lower="1" upper="-1" effort="1" velocity="1"/>',
            ),
        ),
        r"joint 'j1': lower limit 1 is above upper limit -1",
    ),
    "duplicate link": (
        robot(link("base"), link("base")),
        r"duplicate link name 'base'",
    ),
}


@pytest.fixture(params=["string", "file"])
def load(request: pytest.FixtureRequest, tmp_path: Path):
    """Loads a URDF document through ``from_urdf_string`` or through a file."""

    def from_text(text: str) -> wbc.Model:
        if request.param == "string":
            return wbc.Model.from_urdf_string(text)
        path = tmp_path / "robot.urdf"
        path.write_text(text)
        return wbc.Model.from_urdf(path)

    return from_text


@pytest.fixture(scope="module")
def model() -> wbc.Model:
    return wbc.Model.from_urdf_string(GOOD)


def test_good_urdf_loads(load):
    m = load(GOOD)
    assert m.name == "bad"
    assert m.nq == 2
    assert m.joint_names == ["j1", "j2"]
    assert m.frame_names == ["base", "upper", "tip"]
    assert m.total_mass == pytest.approx(3.0)
    np.testing.assert_array_equal(m.lower_limits, [-1.0, -1.0])
    np.testing.assert_array_equal(m.upper_limits, [1.0, 1.0])
    assert m.lower_limits.dtype == np.float64
    assert "nq=2" in repr(m)


@pytest.mark.parametrize("case", sorted(BAD_URDFS))
def test_bad_urdf_raises_model_error_naming_the_element(load, case: str):
    text, pattern = BAD_URDFS[case]
    with pytest.raises(wbc.ModelError) as info:
        load(text)
    message = str(info.value)
    assert re.search(pattern, message), f"{case}: {message!r} does not match {pattern!r}"


def test_model_error_is_a_value_error():
    assert issubclass(wbc.ModelError, ValueError)
    assert wbc.ModelError.__module__ == "wbc"
    with pytest.raises(ValueError):
        wbc.Model.from_urdf_string("not xml at all <")


def test_unreadable_file_names_the_path(tmp_path: Path):
    missing = tmp_path / "nowhere" / "robot.urdf"
    with pytest.raises(wbc.ModelError, match=r"cannot read URDF file .*nowhere.*robot\.urdf"):
        wbc.Model.from_urdf(missing)
    with pytest.raises(wbc.ModelError, match="cannot read URDF file"):
        wbc.Model.from_urdf(tmp_path)  # a directory
    with pytest.raises(wbc.ModelError, match="cannot read URDF file"):
        wbc.Model.from_urdf(str(missing))


def test_path_must_be_a_path():
    with pytest.raises(TypeError):
        wbc.Model.from_urdf(42)
    with pytest.raises(TypeError):
        wbc.Model.from_urdf_string(b"<robot/>")


def test_model_has_no_public_constructor():
    with pytest.raises(TypeError):
        wbc.Model()


# --- queries --------------------------------------------------------------------------

QUERIES = {
    "frame_placement": lambda m, q: m.frame_placement(q, "tip"),
    "frame_placement relative": lambda m, q: m.frame_placement(q, "tip", "upper"),
    "frame_jacobian": lambda m, q: m.frame_jacobian(q, "tip"),
    "frame_jacobian relative": lambda m, q: m.frame_jacobian(q, "tip", reference="upper"),
    "com": lambda m, q: m.com(q),
    "com relative": lambda m, q: m.com(q, "tip"),
    "com_jacobian": lambda m, q: m.com_jacobian(q),
    "com_jacobian relative": lambda m, q: m.com_jacobian(q, reference="tip"),
}


@pytest.mark.parametrize(
    "call",
    [
        lambda m, q: m.frame_placement(q, "nosuchframe"),
        lambda m, q: m.frame_placement(q, "tip", "nosuchframe"),
        lambda m, q: m.frame_jacobian(q, "nosuchframe"),
        lambda m, q: m.frame_jacobian(q, "tip", "nosuchframe"),
        lambda m, q: m.com(q, "nosuchframe"),
        lambda m, q: m.com_jacobian(q, "nosuchframe"),
    ],
)
def test_unknown_frame_is_a_key_error_naming_it(model: wbc.Model, call):
    with pytest.raises(KeyError, match="nosuchframe"):
        call(model, np.zeros(2))


BAD_CONFIGURATIONS = {
    "too long": (np.zeros(3), ValueError, r"q has 3 entries, the model has 2 joints"),
    "too short": ([0.0], ValueError, r"q has 1 entries, the model has 2 joints"),
    "empty": (np.zeros(0), ValueError, r"q has 0 entries"),
    "row": (np.zeros((1, 2)), ValueError, r"q must be 1-D, got an array of shape \(1, 2\)"),
    "2-D": (np.zeros((2, 2)), ValueError, r"1-D"),
    "scalar": (0.5, ValueError, r"1-D.*shape \(\)"),
    "ragged": ([[0.0, 1.0], [2.0]], ValueError, r"cannot be read as an array"),
    "nan": (np.array([0.0, np.nan]), ValueError, r"q\[1\] \('j2'\) is not finite"),
    "inf": ([np.inf, 0.0], ValueError, r"q\[0\] \('j1'\) is not finite"),
    "string array": (np.array(["0.1", "0.2"]), TypeError, r"strings"),
    "list of strings": (["a", "b"], TypeError, r"strings"),
    "complex array": (np.zeros(2, dtype=complex), TypeError, r"complex"),
    "complex list": ([1j, 0.0], TypeError, r"complex"),
    "booleans": (np.array([True, False]), TypeError, r"booleans"),
    "None": (None, TypeError, r"real numbers"),
    "list with None": ([None, 0.0], TypeError, r"real numbers"),
    "dict": ({"j1": 0.0}, TypeError, r"real numbers"),
    "datetimes": (np.array(["2024-01-01"] * 2, dtype="datetime64[D]"), TypeError, r"dtype"),
}


@pytest.mark.parametrize("name", sorted(QUERIES))
@pytest.mark.parametrize("case", list(BAD_CONFIGURATIONS))
def test_bad_configuration(model: wbc.Model, name: str, case: str):
    q, error, pattern = BAD_CONFIGURATIONS[case]
    with pytest.raises(error, match=pattern):
        QUERIES[name](model, q)
    # The model is still usable afterwards.
    assert np.all(np.isfinite(QUERIES[name](model, np.zeros(2))))


@pytest.mark.parametrize(
    "q",
    [
        [0.3, -0.7],
        (0.3, -0.7),
        np.array([0.3, -0.7], dtype=np.float32),
        np.array([0.3, -0.7], dtype=">f8"),  # byte-swapped
        np.array([[0.3, 9.0], [-0.7, 9.0]])[:, 0],  # strided view
        np.array([0.3, -0.7], dtype=object),
    ],
    ids=["list", "tuple", "float32", "big-endian", "strided", "object"],
)
def test_array_likes_of_real_numbers_are_accepted(model: wbc.Model, q):
    expected = {
        name: call(model, np.asarray(q, dtype=np.float64)) for name, call in QUERIES.items()
    }
    for name, call in QUERIES.items():
        np.testing.assert_array_equal(call(model, q), expected[name], err_msg=name)


def test_integer_configurations_are_converted(model: wbc.Model):
    np.testing.assert_array_equal(
        model.frame_jacobian([1, 0], "tip"), model.frame_jacobian([1.0, 0.0], "tip")
    )
    np.testing.assert_array_equal(model.com(np.array([1, 0], dtype=np.int8)), model.com([1.0, 0.0]))


def test_outputs_are_fresh_float64_arrays(model: wbc.Model):
    q = np.array([0.3, -0.7])
    shapes = {
        "frame_placement": (4, 4),
        "frame_jacobian": (6, 2),
        "com": (3,),
        "com_jacobian": (3, 2),
    }
    for name, call in QUERIES.items():
        out = call(model, q)
        assert isinstance(out, np.ndarray)
        assert out.dtype == np.float64, name
        assert out.shape == shapes[name.split()[0]], name
        assert out.flags.c_contiguous and out.flags.writeable, name
        out[...] = 123.0  # changing a result changes nothing else
        assert not np.any(call(model, q) == 123.0), name
    limits = model.lower_limits
    limits[:] = 5.0
    np.testing.assert_array_equal(model.lower_limits, [-1.0, -1.0])


def test_q_is_not_modified(model: wbc.Model):
    q = np.array([0.3, -0.7])
    for call in QUERIES.values():
        call(model, q)
    np.testing.assert_array_equal(q, [0.3, -0.7])


def test_homogeneous_placement(model: wbc.Model):
    t = model.frame_placement([0.3, -0.7], "tip")
    np.testing.assert_array_equal(t[3], [0.0, 0.0, 0.0, 1.0])
    np.testing.assert_allclose(t[:3, :3] @ t[:3, :3].T, np.eye(3), atol=1e-15)
    # Two revolute z joints 0.2 m apart, tip 0.2 m above "upper": z = 0.4, yaw = q1 + q2.
    np.testing.assert_allclose(t[:3, 3], [0.0, 0.0, 0.4], atol=1e-15)
    yaw = np.arctan2(t[1, 0], t[0, 0])
    assert yaw == pytest.approx(0.3 - 0.7)


def test_concurrent_queries_from_threads_agree():
    m = wbc.Model.from_urdf_string(GOOD)
    rng = np.random.default_rng(7)
    qs = rng.uniform(-1, 1, size=(64, 2))
    expected = [m.frame_jacobian(q, "tip", "upper") for q in qs]
    failures: list[int] = []

    def worker(offset: int) -> None:
        for k in range(400):
            i = (k + offset) % len(qs)
            if not np.array_equal(m.frame_jacobian(qs[i], "tip", "upper"), expected[i]):
                failures.append(i)

    threads = [threading.Thread(target=worker, args=(t,)) for t in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert failures == []


def test_import_is_light():
    import subprocess
    import sys

    code = "import sys, wbc; print(sorted(m for m in ('mujoco', 'matplotlib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_stubs_describe_the_compiled_module():
    import ast

    stub = Path(wbc.__file__).with_name("_wbc.pyi")
    assert stub.with_name("py.typed").exists()
    tree = ast.parse(stub.read_text())
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    compiled = {
        n for n in dir(wbc._wbc) if not n.startswith("_") and isinstance(getattr(wbc._wbc, n), type)
    }
    assert set(classes) == compiled
    assert compiled >= {"Model", "ModelError", "Controller", "ControllerConfig"}
    stubbed = {n.name for n in classes["Model"].body if isinstance(n, ast.FunctionDef)}
    public = {n for n in dir(wbc.Model) if not n.startswith("_")}
    assert stubbed == public
    assert set(wbc.__all__) >= {"Model", "ModelError"}


# --- every refusal is a wbc.Error ---------------------------------------------------


@pytest.fixture(scope="module")
def hoap3_pair() -> tuple[wbc.Model, wbc.ControllerConfig]:
    import wbc.models

    model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
    return model, wbc.ControllerConfig.from_toml(wbc.models.path("hoap3.toml"))


def test_a_refused_value_is_a_wbc_error_and_a_value_error(
    hoap3_pair: tuple[wbc.Model, wbc.ControllerConfig], tmp_path: Path
) -> None:
    model, config = hoap3_pair
    nan = np.full(model.nq, np.nan)
    q0 = np.zeros(model.nq)
    plant = wbc.ReducedPlant(model, config, q0)
    cases = [
        (lambda: model.com(nan), r"^q\[0\] \('WAIST_CHEST_joint'\) is not finite$"),
        (lambda: model.com(np.zeros(3)), r"^q has 3 entries, the model has 26 joints$"),
        (lambda: model.frame_placement(nan, "WAIST"), r"is not finite"),
        (lambda: model.frame_placement(np.zeros(3), "WAIST"), r"q has 3 entries"),
        (lambda: wbc.ReducedPlant(model, config, nan), r"joint positions: not finite"),
        (lambda: plant.set_command(nan), r"joint positions: not finite"),
        (lambda: wbc.McapLogger(tmp_path / "q.mcap", model.joint_names, queue=0), r"queue"),
    ]
    for call, pattern in cases:
        with pytest.raises(wbc.ArgumentError, match=pattern) as caught:
            call()
        assert isinstance(caught.value, wbc.Error) and isinstance(caught.value, ValueError)


def test_a_log_file_that_cannot_be_made_is_a_wbc_error_and_an_os_error(tmp_path: Path) -> None:
    path = tmp_path / "no" / "such" / "dir.mcap"
    with pytest.raises(wbc.LogFileError, match=f"log file {re.escape(str(path))}:") as caught:
        wbc.McapLogger(path, ["j1"])
    assert isinstance(caught.value, wbc.Error) and isinstance(caught.value, OSError)
    assert wbc.ArgumentError.__module__ == wbc.LogFileError.__module__ == "wbc"


# --- messages that name the argument ------------------------------------------------


def test_messages_name_the_argument_and_what_was_expected(
    hoap3_pair: tuple[wbc.Model, wbc.ControllerConfig],
) -> None:
    model, config = hoap3_pair
    ctrl = wbc.Controller(model, config)
    q, forces = np.zeros(model.nq), np.full((2, 4), 10.8)
    typed = [
        (lambda: ctrl.step(q, forces, "0"), "t must be a real number (float or int), got str"),
        (lambda: ctrl.step(q, forces, True), "t must be a real number (float or int), got a bool"),
        (
            lambda: ctrl.set_reference_walk(com_offset=(0.0, "a")),
            "com_offset[1] must be a real number (float or int), got str",
        ),
        (
            lambda: ctrl.set_task_gain("com", None),
            "gain must be a real number (float or int), got NoneType",
        ),
        (
            lambda: wbc.ReducedPlant(model, config, q, noise_seed=1.5),
            "noise_seed must be an integer in [0, 2^64), got float",
        ),
    ]
    for call, message in typed:
        with pytest.raises(TypeError) as caught:
            call()
        assert str(caught.value) == message

    c = config.to_toml()
    fresh = wbc.ControllerConfig.from_toml_string(c)

    def set_gains() -> None:
        fresh.gains = {"com": "x"}

    def set_solver() -> None:
        fresh.solver = {"active_set_refresh": 2**70}

    def set_stack() -> None:
        fresh.stack = [{"name": "c", "tasks": [{"kind": "com", "gian": 0.1}]}]

    refused = [
        (
            set_solver,
            (
                "config field 'solver.active_set_refresh': must be an integer >= 1 "
                "(at most 4294967295), got 1180591620717411303424"
            ),
        ),
        (
            set_stack,
            (
                "config field 'stack[0].tasks[0]': unknown field `gian`, expected one of `kind`, "
                "`name`, `frame`, `gain`, `weight`, `joints`, `target`"
            ),
        ),
        (
            lambda: wbc.ReducedPlant(model, config, q, noise_seed=-1),
            "config field 'noise_seed': must be an integer in [0, 2^64), got -1",
        ),
        (
            lambda: wbc.ReducedPlant.settled_posture(model, config, q, -1),
            "config field 'steps': must be an integer in [0, 2^64), got -1",
        ),
    ]
    with pytest.raises(TypeError) as typed_gain:
        set_gains()
    assert str(typed_gain.value) == "gains.com must be a real number (float or int), got str"
    for call, message in refused:
        with pytest.raises(wbc.ConfigError) as caught:
            call()
        assert str(caught.value) == message
    assert fresh.to_toml() == c
