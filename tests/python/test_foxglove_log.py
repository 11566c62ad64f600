"""The run's MCAP log as Foxglove reads it: read back with the ``mcap`` reader.

The 3D channels (``foxglove.FrameTransforms``, ``foxglove.SceneUpdate``), the URDF
attached and on ``/robot_description``, wall-clock log times, and the shipped layout.
"""

from __future__ import annotations

import json
import math
import time
import xml.etree.ElementTree as ET
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import wbc
import wbc.models
import wbc.robot
from helpers import STAND
from mcap.reader import make_reader
from wbc.sim import run_experiment
from wbc.sim.foxglove_layout import layout_json
from wbc.sim.foxglove_layout import main as layout_main
from wbc.sim.foxglove_log import MESHES_TOPIC, RATE, convex_hull, urdf_joints
from wbc.sim.meshes import MeshError, mesh_scene, mesh_visuals, without_meshes

REPO = Path(__file__).resolve().parents[2]
JSON_TOPICS = ("/joint_state", "/com", "/zmp", "/stabilizer", "/task_errors", "/margins")


@pytest.fixture(scope="module")
def log(tmp_path_factory: pytest.TempPathFactory) -> dict:
    out = tmp_path_factory.mktemp("foxglove")
    before = time.time_ns()
    run_experiment(STAND, True, out, duration=1.5, settle=0.2, video=False, progress=False)
    after = time.time_ns()
    messages = defaultdict(list)
    with (out / "standing-on" / "log.mcap").open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        attachments = list(reader.iter_attachments())
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            messages[channel.topic].append((schema, channel, message))
    return {
        "before": before,
        "after": after,
        "summary": summary,
        "attachments": attachments,
        "messages": messages,
    }


def test_schemas_and_encodings(log: dict) -> None:
    s = log["summary"]
    found = {
        ch.topic: (s.schemas[ch.schema_id].name, s.schemas[ch.schema_id].encoding)
        for ch in s.channels.values()
    }
    assert found == {
        "/tf": ("foxglove.FrameTransforms", "protobuf"),
        "/scene": ("foxglove.SceneUpdate", "protobuf"),
        "/robot_description": ("std_msgs/String", "jsonschema"),
        "/joint_state": ("wbc.JointState", "jsonschema"),
        "/com": ("wbc.Com", "jsonschema"),
        "/zmp": ("wbc.Zmp", "jsonschema"),
        "/stabilizer": ("wbc.Stabilizer", "jsonschema"),
        "/task_errors": ("wbc.TaskErrors", "jsonschema"),
        "/margins": ("wbc.Margins", "jsonschema"),
    }
    for ch in s.channels.values():
        assert ch.message_encoding == ("protobuf" if ch.topic in ("/tf", "/scene") else "json")


def test_message_counts(log: dict) -> None:
    counts = {topic: len(ms) for topic, ms in log["messages"].items()}
    steps = 1700  # 0.2 s settling + 1.5 s at 1 kHz
    # Frames at k / RATE: 51 of them (a rate that slipped to whole steps, 34 ms, gives 50).
    frames = math.ceil(steps / 1000 * RATE)
    assert frames == 51
    assert counts == {
        **{topic: steps for topic in JSON_TOPICS},
        "/tf": frames,
        "/scene": frames,
        "/robot_description": 1,
    }


def test_log_times_are_wall_clock_and_monotonic(log: dict) -> None:
    for topic, ms in log["messages"].items():
        times = [m.log_time for _, _, m in ms]
        assert all(b > a for a, b in zip(times, times[1:])), topic
        assert log["before"] <= times[0] <= log["after"], topic
    first = log["messages"]["/com"][0][2].log_time
    for _, _, m in log["messages"]["/com"]:
        # The message keeps the controller time; the log time is the start plus it.
        t = json.loads(m.data)["t"]
        assert m.log_time - first == pytest.approx(t * 1e9, abs=1.0)


def test_the_urdf_is_attached_and_published(log: dict) -> None:
    urdf = wbc.models.path("hoap3.urdf").read_text()
    (attachment,) = log["attachments"]
    assert attachment.name == "hoap3.urdf" and attachment.media_type == "application/xml"
    assert attachment.data.decode() == urdf
    ((_, _, message),) = log["messages"]["/robot_description"]
    assert json.loads(message.data) == {"data": urdf}


def models_links() -> int:
    return wbc.models.path("hoap3.urdf").read_text().count("<link ")


def test_every_link_has_a_transform(log: dict) -> None:
    links = {child for _, child in urdf_joints(wbc.models.path("hoap3.urdf").read_text())}
    assert len(links) == models_links() - 1  # every link but the root WAIST
    for _, _, m in log["messages"]["/tf"]:
        for name in (*links, "WAIST", "world"):
            assert name.encode() in m.data, name
    for _, _, m in log["messages"]["/scene"]:
        assert b"R_FOOT" in m.data and b"balance" in m.data


def test_urdf_joints_are_the_models_frames() -> None:
    text = wbc.models.path("hoap3.urdf").read_text()
    joints = urdf_joints(text)
    assert len(joints) == text.count("<joint ")
    model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
    frames = set(model.frame_names)
    assert {link for pair in joints for link in pair} <= frames


def test_convex_hull() -> None:
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [1, 0.5]])
    hull = convex_hull(square)
    assert hull.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]
    assert convex_hull(np.array([[0, 0], [1, 1]])).shape == (2, 2)


@pytest.mark.parametrize(
    ("robot", "file"), [("hoap3", "foxglove-layout.json"), ("g1", "foxglove-layout-g1.json")]
)
def test_shipped_layout_is_the_generated_one(robot: str, file: str) -> None:
    shipped = (REPO / "docs" / file).read_text()
    assert shipped == layout_json(robot), "regenerate: python -m wbc.sim.foxglove_layout"
    three_d = json.loads(shipped)["content"]["items"][0]["content"]["config"]
    assert three_d["followTf"] == wbc.robot.load(robot).frames.right_foot
    assert three_d["scene"]["meshUpAxis"] == "z_up"


def test_a_robot_of_ones_own_gets_its_layout_from_its_description() -> None:
    # docs/own-robot.md: the layout of a description given by its path.
    path = wbc.robot.path_of("g1")
    assert layout_json(str(path)) == layout_json("g1")


def test_layout_topics_are_in_the_log(log: dict) -> None:
    text = layout_json()
    topics = set(log["messages"])
    cited = {t for t in topics if f'"{t}' in text}
    assert {"/robot_description", "/scene", "/com", "/zmp", "/margins"} <= cited
    layout = json.loads(text)
    paths = [
        series["value"]
        for item in layout["content"]["items"][1]["content"]["items"]
        for series in item["content"]["config"]["paths"]
    ]
    messages = log["messages"]
    for path in paths:
        topic, *fields = path.split(".")
        value = json.loads(messages[topic][0][2].data)
        for f in fields:
            value = value[f]
        assert isinstance(value, float), path


def test_logger_start_time_and_own_channels(tmp_path: Path) -> None:
    model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
    logger = wbc.McapLogger(tmp_path / "x.mcap", model.joint_names, start_time=1.5e9)
    assert logger.start_time_ns == 1_500_000_000_000_000_000
    ch = logger.add_channel("/note", "note", "jsonschema", b'{"type":"object"}', "json")
    assert logger.add_channel("/note", "note", "jsonschema", b'{"type":"object"}', "json") == ch
    logger.write(ch, 0.25, b"{}")
    with pytest.raises(ValueError, match="negative or not finite"):
        logger.write(ch, -1.0, b"{}")
    with pytest.raises(ValueError, match="unknown channel|channel"):
        logger.write(ch + 7, 0.3, b"{}")
    logger.close()
    with pytest.raises(ValueError, match="closed"):
        logger.write(ch, 0.5, b"{}")
    with (tmp_path / "x.mcap").open("rb") as f:
        ((_, channel, message),) = list(make_reader(f).iter_messages())
    assert channel.topic == "/note"
    assert message.log_time == 1_500_000_000_250_000_000
    with pytest.raises(ValueError, match="start_time"):
        wbc.McapLogger(tmp_path / "y.mcap", model.joint_names, start_time=float("nan"))


def read_log(path: Path) -> tuple[Any, dict[str, list]]:
    """The summary and the messages by topic of an MCAP log."""
    messages = defaultdict(list)
    with path.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            messages[channel.topic].append((schema, channel, message))
    return summary, messages


def decode_message(message: Any) -> Any:
    """A Foxglove SDK message, encoded and decoded again with its own schema."""
    return decode(message.get_schema(), message.encode())


def decode(schema: Any, data: bytes) -> Any:
    """A protobuf message of the log, decoded with the schema the log carries."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    pool = descriptor_pool.DescriptorPool()
    for file in descriptor_pb2.FileDescriptorSet.FromString(schema.data).file:
        pool.Add(file)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name)).FromString(data)


@pytest.fixture(scope="module")
def g1_log(tmp_path_factory: pytest.TempPathFactory) -> tuple[Any, dict[str, list]]:
    out = tmp_path_factory.mktemp("foxglove-g1")
    run_experiment(
        "stand", "on", out, robot="g1", duration=0.2, settle=0.1, video=False, progress=False
    )
    return read_log(out / "stand-on" / "log.mcap")


def test_g1_meshes_are_in_the_log_once_on_their_links(g1_log: tuple[Any, dict]) -> None:
    summary, messages = g1_log
    robot = wbc.robot.load("g1")
    visuals = mesh_visuals(robot.urdf)
    assert len(visuals) == 35
    ((schema, _, message),) = messages[MESHES_TOPIC]
    assert schema.name == "foxglove.SceneUpdate"
    assert message.log_time == summary.statistics.message_start_time
    scene = decode(schema, message.data)
    models = {(e.frame_id, m.data) for e in scene.entities for m in e.models}
    assert len(models) == len(visuals)
    assert models == {(v.link, v.path.read_bytes()) for v in visuals}
    assert all(e.frame_locked and e.id == f"mesh/{e.frame_id}" for e in scene.entities)
    assert {m.media_type for e in scene.entities for m in e.models} == {"model/stl"}
    # Every entity's link is placed by /tf.
    _, _, first = messages["/tf"][0]
    placed = {t.child_frame_id for t in decode(messages["/tf"][0][0], first.data).transforms}
    assert {e.frame_id for e in scene.entities} <= placed


def test_g1_description_leaves_the_meshes_to_the_scene(g1_log: tuple[Any, dict]) -> None:
    _, messages = g1_log
    urdf = wbc.robot.load("g1").urdf.read_text()
    ((_, _, message),) = messages["/robot_description"]
    published = json.loads(message.data)["data"]
    assert "<mesh" in urdf and "<mesh" not in published
    assert urdf_joints(published) == urdf_joints(urdf)


def test_g1_soles_are_placed_on_their_ankles(g1_log: tuple[Any, dict]) -> None:
    # The scene is drawn in G1's right sole, a frame of the configuration, not a
    # URDF link: /tf must place it (and the left one) on its ankle.
    _, messages = g1_log
    schema, _, message = messages["/tf"][-1]
    by_child = {t.child_frame_id: t for t in decode(schema, message.data).transforms}
    for side in ("right", "left"):
        t = by_child[f"{side}_sole"]
        assert t.parent_frame_id == f"{side}_ankle_roll_link"
        p, r = t.translation, t.rotation
        np.testing.assert_allclose([p.x, p.y, p.z], [0.035, 0.0, -0.035], atol=1e-12)
        np.testing.assert_allclose([r.x, r.y, r.z, r.w], [0, 0, 0, 1], atol=1e-12)
    ((schema, _, scene),) = messages["/scene"][:1]
    assert {e.frame_id for e in decode(schema, scene.data).entities} == {"right_sole"}


def test_mesh_visuals_name_a_missing_or_unknown_file(tmp_path: Path) -> None:
    def urdf(filename: str) -> Path:
        path = tmp_path / "robot.urdf"
        path.write_text(
            '<robot name="r"><link name="a"><visual><geometry>'
            f'<mesh filename="{filename}"/></geometry></visual></link></robot>'
        )
        return path

    with pytest.raises(MeshError, match=r"mesh file .*gone\.stl not found or not readable"):
        mesh_visuals(urdf("gone.stl"))
    (tmp_path / "part.ply").write_bytes(b"ply")
    with pytest.raises(MeshError, match="mesh part.ply: Foxglove draws"):
        mesh_visuals(urdf("part.ply"))
    with pytest.raises(MeshError, match="no folder 'pkg' above it"):
        mesh_visuals(urdf("package://pkg/m.stl"))
    (tmp_path / "part.STL").write_bytes(b"solid")
    path = urdf("part.STL")
    path.write_text(path.read_text().replace("<mesh", '<mesh scale="1 2"'))
    with pytest.raises(MeshError, match=r"link a: visual mesh scale: expected 3 finite"):
        mesh_visuals(path)
    (visual,) = mesh_visuals(urdf("file://part.STL"))
    assert visual.media_type == "model/stl" and visual.path == (tmp_path / "part.STL").resolve()
    assert visual.rgba is None and visual.quaternion == (0.0, 0.0, 0.0, 1.0)


def synthetic_urdf(tmp_path: Path, visuals: str) -> Path:
    """A one-link URDF with these visuals, a top-level material and two mesh files."""
    (tmp_path / "part.STL").write_bytes(b"solid part")
    (tmp_path / "part.obj").write_bytes(b"o part")
    path = tmp_path / "robot.urdf"
    path.write_text(
        '<robot name="r"><material name="blue"><color rgba="0 0 1 1"/></material>'
        f'<link name="a">{visuals}</link></robot>'
    )
    return path


def test_a_mesh_is_placed_scaled_and_coloured_as_the_urdf_says(tmp_path: Path) -> None:
    rpy = (0.3, -0.5, 1.2)
    path = synthetic_urdf(
        tmp_path,
        '<visual><origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.5 1.2"/>'
        '<geometry><mesh filename="part.STL" scale="0.001 0.002 0.003"/></geometry>'
        '<material name="blue"/></visual>'
        '<visual><geometry><mesh filename="part.obj"/></geometry></visual>'
        '<visual><geometry><mesh filename="https://example.com/m/part.glb"/></geometry>'
        '<material name="red"><color rgba="1 0 0 0.5"/></material></visual>',
    )
    stl, obj, glb = mesh_visuals(path)
    import foxglove.messages as fm

    scene = decode_message(mesh_scene([stl, obj, glb], fm.Timestamp(sec=3, nsec=4)))
    (entity,) = scene.entities
    assert (entity.frame_id, entity.frame_locked, entity.timestamp.seconds) == ("a", True, 3)
    a, b, c = entity.models
    p, q = a.pose.position, a.pose.orientation
    assert [p.x, p.y, p.z] == [0.1, -0.2, 0.3]
    assert [a.scale.x, a.scale.y, a.scale.z] == [0.001, 0.002, 0.003]
    # The quaternion turns as URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
    x, y, z, w = q.x, q.y, q.z, q.w
    turned = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    (cr, cp, cy), (sr, sp, sy) = np.cos(rpy), np.sin(rpy)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    np.testing.assert_allclose(turned, rz @ ry @ rx, atol=1e-15)
    # STL takes the URDF's named colour; OBJ, given none, keeps its own materials;
    # the glTF from a URL is fetched by Foxglove, in the visual's own colour.
    assert (a.color.b, a.override_color, a.media_type, a.data) == (
        1,
        True,
        "model/stl",
        b"solid part",
    )
    assert (b.override_color, b.media_type, b.data) == (False, "model/obj", b"o part")
    assert (c.url, c.data, c.override_color) == ("https://example.com/m/part.glb", b"", True)
    assert (c.color.r, c.color.a) == (1, 0.5)


def test_a_mesh_that_cannot_be_embedded_leaves_the_others(tmp_path: Path) -> None:
    path = synthetic_urdf(
        tmp_path,
        '<visual><geometry><mesh filename="gone.stl"/></geometry></visual>'
        '<visual><geometry><mesh filename="part.STL"/></geometry></visual>'
        '<collision><geometry><mesh filename="part.STL"/></geometry></collision>'
        '<collision><geometry><box size="1 1 1"/></geometry></collision>',
    )
    with pytest.raises(MeshError, match=r"link a: visual: mesh file .*gone\.stl not found"):
        mesh_visuals(path)
    problems: list[str] = []
    (visual,) = mesh_visuals(path, problems)
    assert visual.filename == "part.STL" and len(problems) == 1 and "gone.stl" in problems[0]
    # Only what the scene draws leaves the published URDF.
    published = without_meshes(path.read_text(), [visual])
    assert "gone.stl" in published and "part.STL" not in published and "<box" in published


def test_g1_description_keeps_its_primitive_collisions() -> None:
    robot = wbc.robot.load("g1")
    text = robot.urdf.read_text()
    published = without_meshes(text, mesh_visuals(robot.urdf))
    kept = ET.fromstring(published)
    assert sum(1 for _ in kept.iter("mesh")) == 0
    primitives = [c for c in kept.iter("collision") if c.find("geometry/mesh") is None]
    assert len(primitives) == 12


def test_layout_script_exits_with_one_line_per_bad_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.robot.toml"
    bad.write_text('name = "x"\nurdf = 3\n')
    out = tmp_path / "layout.json"
    assert layout_main([str(out), str(bad)]) == 3
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"foxglove_layout: robot {bad}") and "\n" not in err, err
    assert not out.exists()
    assert layout_main([str(tmp_path / "no" / "dir" / "layout.json")]) == 4
    err = capsys.readouterr().err.strip()
    assert "cannot write" in err and "\n" not in err, err
    assert layout_main([]) == 2
    assert layout_main([str(out)]) == 0
    assert out.read_text() == layout_json("hoap3")
