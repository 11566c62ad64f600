"""``wbc-sim``: run the paper's experiments, or any scenario file, in simulation.

The experiments are the scenario files of ``scenarios/experiments/<robot>/``
(shipped in the package, :func:`wbc.scenario.experiment_files`); ``--scenario``
runs any file of that format, the one ``wbc run`` reads.

Examples::

    wbc-sim stability --stabilizer on --out runs
    wbc-sim all --out runs --no-video
    wbc-sim --scenario scenarios/experiments/hoap3/walk.toml --duration 5
    wbc-sim sweep sweeps/smoke.toml --jobs 2   # see wbc.sim.sweep
    wbc-sim stability --duration 2 --json

Exit codes: 0 every run stayed up, 1 a run fell, 2 usage, 3 bad input file,
4 runtime (missing ``[sim]`` dependencies, unwritable outputs), 130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Callable

from ..scenario import EXPERIMENT_ORDER
from . import inputs, requirements
from .exit_codes import EXIT_CODES_HELP, Exit
from .units import mm

EXPERIMENT_NAMES = EXPERIMENT_ORDER
"""The experiments of the shipped files (``scenarios/experiments/hoap3``), in order."""


ONE_DAY = 86_400.0
"""The longest duration or settling stance a run takes [s], as a scenario file's."""


def _number(minimum: float, strict: bool) -> Callable[[str], float]:
    """An argparse type: a finite float above ``minimum`` (or at it, unless ``strict``),
    at most :data:`ONE_DAY`."""

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not math.isfinite(x) or x < minimum or (strict and x == minimum) or x > ONE_DAY:
            bound = f"> {minimum:g}" if strict else f">= {minimum:g}"
            raise argparse.ArgumentTypeError(
                f"{text} is out of range: must be finite, {bound} and at most {ONE_DAY:g} (a day)"
            )
        return x

    return parse


def _seed(text: str) -> int:
    try:
        seed = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if not 0 <= seed < 2**32:
        raise argparse.ArgumentTypeError(f"{text} is out of range: must be in [0, 2^32)")
    return seed


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser."""
    p = argparse.ArgumentParser(
        prog="wbc-sim",
        description=(
            "Run the four experiments of Galdeano et al. (IJHR 2021) on a simulated "
            "robot (HOAP-3 by default, or --robot g1): plant and controller at 1 kHz, from "
            "the robot's start posture, after a settling stance. Each experiment is a scenario "
            "file (scenarios/experiments/<robot>/<experiment>.toml, shipped in the package); "
            "--scenario runs any scenario file, the format wbc run reads. Each run writes "
            "summary.json, plots, an MCAP log and a video into OUT/<experiment>-<on|off|paper>/. "
            "wbc-sim sweep FILE.toml runs a robustness sweep (wbc-sim sweep --help; "
            "docs/sweeps.md)."
        ),
        epilog=EXIT_CODES_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "experiment",
        nargs="?",
        choices=(*EXPERIMENT_NAMES, "all"),
        help="stability (exp. 1), stability-paper (exp. 1 with the paper's slow CoM task), "
        "slope (exp. 2), walk-slope (exp. 3), walk-payload (exp. 4), walk (flat, 60 s), "
        "stand (flat, 10 s), or all of them but stand with every stabilizer "
        "(plus comparison.md/csv); or none, with --scenario",
    )
    p.add_argument(
        "--scenario",
        type=Path,
        default=None,
        metavar="FILE.toml",
        help="run this scenario file instead of a named experiment (its robot, or the "
        "robot description beside its config; docs/scenarios.md)",
    )
    p.add_argument(
        "--stabilizer",
        choices=("on", "off", "paper", "both", "all"),
        default=None,
        help="on: the project's stabilizer; paper: the printed law; off; both: on and off; "
        "all: off, paper and on (default: the scenario file's, on unless it says "
        "otherwise; all for 'all')",
    )
    p.add_argument("--out", type=Path, default=Path("wbc-sim-out"), help="output directory")
    p.add_argument(
        "--duration",
        type=_number(0.0, strict=True),
        default=None,
        help="run time after the settling stance [s], > 0 (default: the experiment's)",
    )
    p.add_argument("--no-video", action="store_true", help="do not render a video")
    p.add_argument(
        "--seed", type=_seed, default=0, help="random seed (recorded in the summary), in [0, 2^32)"
    )
    p.add_argument(
        "--settle",
        type=_number(0.0, strict=False),
        default=1.0,
        help="stance time before the experiment [s], >= 0 (default 1)",
    )
    p.add_argument(
        "--robot",
        default=None,
        metavar="NAME",
        help="the robot of a named experiment: a name of the shipped descriptions "
        "(models/NAME.robot.toml: hoap3, g1) or a description file (default hoap3)",
    )
    p.add_argument(
        "--urdf",
        type=Path,
        default=None,
        help="another URDF than the robot's",
    )
    p.add_argument(
        "--config",
        type=Path,
        default=None,
        help="another controller TOML than the robot's",
    )
    p.add_argument(
        "--joint-state",
        choices=("command", "measured", "feedback"),
        default="command",
        help="joint positions given to the controller: its previous command (default), "
        "the plant's measured ones, or feedback (the command integrates from itself, "
        "the task errors come from the measured ones)",
    )
    p.add_argument(
        "--plant",
        choices=("mujoco", "reduced"),
        default="mujoco",
        help="mujoco (default), or reduced: wbc run's cart-table plant through the same "
        "loop, set up as wbc run sets it up (its start posture settled, no --settle), "
        "giving wbc run's figures; no video, foot-edge events, viewer or live view there",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--viewer",
        action="store_true",
        help="watch each run in MuJoCo's viewer, in real time (closing it stops the run)",
    )
    p.add_argument(
        "--live",
        nargs="?",
        type=int,
        const=8765,
        default=None,
        metavar="PORT",
        help="serve the runs to Foxglove over its WebSocket server while they go on "
        "(ws://localhost:PORT, default 8765)",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print the runs' summaries as one JSON object on stdout (and nothing else there)",
    )
    return p


def _run_state(s: dict[str, Any]) -> str:
    """How a run ended: a step the controller refused is not "stayed up" (it exits 1)."""
    if s["interrupted"]:
        return "interrupted"
    if s["fell"]:
        return f"FELL at {s['fall_time']:.3f} s{_into(s)} ({s['fall_cause']})"
    if s.get("fall_cause") is not None:
        return f"STOPPED after {s['duration']:.3f} s ({s['fall_cause']})"
    return "stayed up"


def _print_run(result: Any) -> None:
    s = result.summary
    state = _run_state(s)
    extra = ""
    if s.get("com_amplitude_at_fall") is not None:
        extra += f", commanded amplitude at fall {mm(s['com_amplitude_at_fall'])} mm"
    if s.get("realized_com_amplitude_at_fall") is not None:
        extra += f" (realized {mm(s['realized_com_amplitude_at_fall'])} mm)"
    events = s.get("foot_edge_events")
    if events:
        extra += f", foot-edge events {events['total']}"
    if s.get("max_com_excursion") is not None:
        extra += f", max CoM x excursion {mm(s['max_com_excursion'])} mm"
    if s.get("mx_min") is not None and s.get("my_min") is not None:
        extra += f", Mx_min {mm(s['mx_min'])} mm, My_min {mm(s['my_min'])} mm"
    if s.get("support_margin_min") is not None:
        extra += f", support margin {mm(s['support_margin_min'])} mm"
    rtf = s.get("real_time_factor")
    # The video's rendering is left out of the real-time factor (runner.py).
    rtf_text = f", RTF {rtf:.2f} (without rendering)" if rtf else ""
    print(f"{result.directory.name}: {state}{extra}{rtf_text}")
    for kind, path in result.files.items():
        print(f"  {kind:10s} {path}")


def _into(summary: dict[str, Any]) -> str:
    """How far into the experiment (after the settling stance) the fall came, as the
    README's tables count it."""
    start = summary.get("reference_start")
    if start is None or summary.get("fall_time") is None:
        return ""
    return f", {summary['fall_time'] - start:.3f} s into the experiment"


def _failed(summary: dict[str, Any]) -> bool:
    """Whether a run ended fallen or on a refused step."""
    return bool(summary["fell"]) or (
        summary.get("fall_cause") is not None and not summary["interrupted"]
    )


def _json_report(results: list[Any], comparison: list[Path]) -> str:
    runs = [
        {
            **r.summary,
            "directory": str(r.directory),
            "files": {k: str(v) for k, v in r.files.items()},
        }
        for r in results
    ]
    return json.dumps({"runs": runs, "comparison": [str(p) for p in comparison]}, indent=2)


def _error(message: str, code: Exit) -> int:
    print(f"wbc-sim: {message}", file=sys.stderr)
    return int(code)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``wbc-sim``; returns the exit status (see :class:`Exit`)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["sweep"]:
        from .sweep.command import main as sweep_main

        return sweep_main(argv[1:])
    parser = build_parser()
    args = parser.parse_args(argv)
    if (args.experiment is None) == (args.scenario is None):
        parser.error("give an experiment or --scenario FILE.toml, not both and not neither")
    if args.scenario is not None and args.robot is not None:
        parser.error("--robot: a scenario file names its robot (use --urdf, --config to change it)")
    if args.plant == "reduced":
        for flag, given in (("--viewer", args.viewer), ("--live", args.live is not None)):
            if given:
                parser.error(f"{flag}: the reduced plant has no MuJoCo state to show")
        if not args.no_video:
            print("notice: no video on the reduced plant (nothing to render)", file=sys.stderr)
            args.no_video = True
    os.environ.setdefault("MUJOCO_GL", "egl")
    absent = requirements.missing(video=not args.no_video)
    if absent:
        return _error(requirements.missing_message(absent), Exit.RUNTIME)

    if args.viewer:
        from .viewer import display_problem

        problem = display_problem()
        if problem is not None:
            return _error(problem, Exit.RUNTIME)

    if args.live is not None and not 0 <= args.live < 65536:
        build_parser().error(f"argument --live: {args.live} is not a TCP port")
    if args.live is not None and importlib.util.find_spec("foxglove") is None:
        return _error(
            f"--live needs the Foxglove SDK (Python 3.10 or later): {requirements.INSTALL_COMMAND}",
            Exit.RUNTIME,
        )

    from .. import robot as robots
    from ..scenario import ScenarioError
    from .experiments import experiment_from, experiments_for, scenario_robot

    try:
        if args.scenario is not None:
            from ..scenario import load as load_scenario

            scenario = load_scenario(args.scenario)
            robot = scenario_robot(scenario)
        else:
            robot = robots.load(args.robot or "hoap3")
        if args.urdf is not None and not args.urdf.is_file():
            raise inputs.BadInput(f"model {args.urdf}: no such file")
        if args.config is not None and not args.config.is_file():
            raise inputs.BadInput(f"config {args.config}: no such file")
        robot = robot.with_files(urdf=args.urdf, config=args.config)
        model, cfg = inputs.load(robot.urdf, robot.config)
        robot.check(model.with_frames(cfg))
        if args.scenario is not None:
            known = {scenario.name: experiment_from(scenario, args.plant)}
        else:
            known = experiments_for(robot, args.plant)
    except (robots.RobotError, ScenarioError, inputs.BadInput) as e:
        return _error(str(e), Exit.BAD_INPUT)

    from .runner import run_experiment
    from .table import write_comparison
    from .viewer import Viewer

    if args.scenario is not None:
        names = list(known)
    else:
        everything = [n for n in known if n != "stand"]
        names = everything if args.experiment == "all" else [args.experiment]
        if not names or names[0] not in known:
            missing = names[0] if names else args.experiment
            runs = ", ".join(known) or (
                "none: write a scenario file whose `robot` is its description and run it "
                "with --scenario FILE.toml (docs/scenarios.md)"
            )
            return _error(
                f"robot {robot.name} has no {missing} experiment (the named experiments "
                f"are the package's scenarios/experiments/{robot.name}/*.toml); it runs {runs}",
                Exit.USAGE,
            )
    own = known[names[0]].stabilizer
    switch = args.stabilizer or ("all" if args.experiment == "all" else own)
    settings = {
        "on": ["on"],
        "off": ["off"],
        "paper": ["paper"],
        "both": ["off", "on"],
        "all": ["off", "paper", "on"],
    }[switch]
    results = []
    live = None
    if args.live is not None:
        from .live import LiveServer

        try:
            live = LiveServer(port=args.live)
        except Exception as e:  # noqa: BLE001 - a port in use, a refused bind
            return _error(f"--live: cannot serve on port {args.live}: {e}", Exit.RUNTIME)
        print(f"live: Foxglove WebSocket on ws://localhost:{live.port}", file=sys.stderr)
    try:
        for name in names:
            for on in settings:
                viewer = Viewer() if args.viewer else None
                try:
                    result = run_experiment(
                        known[name],
                        on,
                        args.out,
                        duration=args.duration,
                        video=not args.no_video,
                        seed=args.seed,
                        settle=args.settle,
                        progress=not args.quiet,
                        robot=robot,
                        joint_state=args.joint_state,
                        hook=viewer,
                        live=live,
                        plant=args.plant,
                    )
                finally:
                    if viewer is not None:
                        viewer.close()
                results.append(result)
                if not args.json:
                    _print_run(result)
    except KeyboardInterrupt:
        print(
            "interrupted: the current run's summary.json and log.mcap are written", file=sys.stderr
        )
        if results:
            write_comparison([r.summary for r in results], args.out)
        return int(Exit.INTERRUPTED)
    except OSError as e:
        return _error(f"cannot write the outputs: {e}", Exit.RUNTIME)
    except RuntimeError as e:
        return _error(str(e), Exit.RUNTIME)
    finally:
        if live is not None:
            live.stop()
    comparison: list[Path] = []
    if len(results) > 1:
        comparison = list(write_comparison([r.summary for r in results], args.out))
        if not args.json:
            for path in comparison:
                print(f"comparison: {path}")
    if args.json:
        print(_json_report(results, comparison))
    return int(Exit.FELL if any(_failed(r.summary) for r in results) else Exit.OK)


if __name__ == "__main__":
    sys.exit(main())
