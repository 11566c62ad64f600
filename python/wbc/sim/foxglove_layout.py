"""The Foxglove layouts shipped with wbc (``docs/foxglove-layout.json``, and
``docs/foxglove-layout-g1.json`` for the G1).

The 3D panel draws the robot from ``/robot_description`` (and the meshes of
``/robot_meshes``, for a robot that has them) at the transforms of ``/tf``, with
the CoM, the ZMPs, the footprints and the support polygon of ``/scene``; plots
beside it show the CoM and the ZMP along x and y (desired against actual, in
metres) and the stability margins. Built with the Foxglove SDK's layout types, so
that it stays a layout Foxglove loads.

Regenerate the files with ``python -m wbc.sim.foxglove_layout docs/foxglove-layout.json``
and ``python -m wbc.sim.foxglove_layout docs/foxglove-layout-g1.json g1`` (the 3D
view follows each robot's right foot).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from .foxglove_log import MESHES_TOPIC, ROBOT_DESCRIPTION_TOPIC, SCENE_TOPIC, WORLD


def _plot(title: str, series: list[tuple[str, str]], y_label: str) -> Any:
    import foxglove.layouts as fl

    return fl.PlotPanel(
        title=title,
        config=fl.PlotConfig(
            paths=[fl.PlotSeries(value=path, label=label, enabled=True) for path, label in series],
            show_legend=True,
            legend_display="top",
            y_axis_label=y_label,
        ),
    )


def layout(robot: str = "hoap3") -> Any:
    """The layout of a shipped robot's logs (``hoap3``, ``g1``), as a
    ``foxglove.layouts.Layout``: the 3D view follows its right foot's frame."""
    import foxglove.layouts as fl

    from .. import robot as robots

    description = robots.load(robot)
    three_d = fl.ThreeDeePanel(
        title=f"3D: {description.name}",
        config=fl.ThreeDeeConfig(
            follow_tf=description.frames.right_foot,
            follow_mode="follow-position",
            # URDF meshes are z-up in their links; Foxglove turns STL and OBJ
            # files by 90 degrees about x unless told so.
            scene=fl.BaseRendererSceneSettings(mesh_up_axis="z_up"),
            layers={
                "grid": fl.BaseRendererGridLayerSettings(
                    layer_id="foxglove.Grid",
                    instance_id="grid",
                    label="Ground",
                    frame_id=WORLD,
                    size=2.0,
                    divisions=20,
                ),
                "robot": fl.BaseRendererUrdfLayerSettings(
                    layer_id="foxglove.Urdf",
                    instance_id="robot",
                    label="robot",
                    source_type="topic",
                    topic=ROBOT_DESCRIPTION_TOPIC,
                    control_mode="transforms",
                    display_mode="visual",
                    fallback_color="#c0c0c0",
                ),
            },
            topics={
                SCENE_TOPIC: fl.BaseRendererSceneUpdateTopicSettings(visible=True),
                MESHES_TOPIC: fl.BaseRendererSceneUpdateTopicSettings(visible=True),
            },
        ),
    )
    plots = fl.SplitContainer(
        direction="column",
        items=[
            fl.SplitItem(
                content=_plot(
                    "CoM [m]",
                    [
                        ("/com.desired.x", "desired x"),
                        ("/com.actual.x", "actual x"),
                        ("/com.desired.y", "desired y"),
                        ("/com.actual.y", "actual y"),
                    ],
                    "m",
                )
            ),
            fl.SplitItem(
                content=_plot(
                    "ZMP [m]",
                    [
                        ("/zmp.desired.x", "desired x"),
                        ("/zmp.measured.x", "measured x"),
                        ("/zmp.desired.y", "desired y"),
                        ("/zmp.measured.y", "measured y"),
                    ],
                    "m",
                )
            ),
            fl.SplitItem(
                content=_plot(
                    "Stability margins [m]",
                    [
                        ("/margins.mx", "Mx"),
                        ("/margins.my", "My"),
                        ("/margins.support_margin", "support"),
                    ],
                    "m",
                )
            ),
        ],
    )
    return fl.Layout(
        content=fl.SplitContainer(
            direction="row",
            items=[
                fl.SplitItem(proportion=3, content=three_d),
                fl.SplitItem(proportion=2, content=plots),
            ],
        )
    )


def layout_json(robot: str = "hoap3") -> str:
    """The layout of ``robot``'s logs as the JSON Foxglove imports, indented."""
    return json.dumps(json.loads(layout(robot).to_json()), indent=2) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write the layout to ``OUT.json``: ``python -m wbc.sim.foxglove_layout OUT.json
    [ROBOT]`` (HOAP-3's by default). Exits as ``wbc-sim`` does: 2 for a bad command
    line, 3 for a bad robot description, 4 for an output that cannot be written."""
    from .. import robot as robots
    from .exit_codes import Exit

    args = sys.argv[1:] if argv is None else argv
    if len(args) not in (1, 2):
        print("usage: python -m wbc.sim.foxglove_layout OUT.json [ROBOT]", file=sys.stderr)
        return int(Exit.USAGE)
    try:
        text = layout_json(*args[1:])
    except robots.RobotError as e:
        print(f"foxglove_layout: {e}", file=sys.stderr)
        return int(Exit.BAD_INPUT)
    try:
        Path(args[0]).write_text(text)
    except OSError as e:
        print(f"foxglove_layout: cannot write {args[0]}: {e.strerror or e}", file=sys.stderr)
        return int(Exit.RUNTIME)
    return int(Exit.OK)


if __name__ == "__main__":
    sys.exit(main())
