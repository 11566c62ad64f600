"""A closed-loop MuJoCo run of HOAP-3, optionally in MuJoCo's viewer.

Experiment 1 of the paper (a CoM sine of growing amplitude) for a few seconds,
with the stabilizer on. The run writes its summary, plots and MCAP log into
``OUT/stability-on/``.

Run: ``python examples/mujoco_run.py [--viewer] [--out OUT]`` (needs
``pip install '.[sim]'``; ``--viewer`` needs a display).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from wbc.sim import run_experiment
from wbc.sim.viewer import Viewer


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Run the experiment; return its summary."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("example-out"), help="output directory")
    p.add_argument("--duration", type=float, default=2.0, help="run time after settling [s]")
    p.add_argument("--viewer", action="store_true", help="watch the run in MuJoCo's viewer")
    args = p.parse_args(argv)

    viewer = Viewer() if args.viewer else None  # a step hook: redraws, keeps real time
    result = run_experiment(
        "stability",
        True,
        args.out,
        duration=args.duration,
        settle=0.5,
        video=False,
        progress=False,
        hook=viewer,
    )
    if viewer is not None:
        viewer.close()
    s = result.summary
    print(f"{s['title']}: {'fell' if s['fell'] else 'stayed up'} after {s['duration']:.2f} s")
    print(f"max CoM tracking error {s['max_com_tracking_error'] * 1e3:.1f} mm")
    print(f"log: {result.files['mcap']}")
    return s


if __name__ == "__main__":
    main()
