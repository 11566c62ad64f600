"""Exit codes of ``wbc-sim``, the same as those of the ``wbc`` binary."""

from __future__ import annotations

from enum import IntEnum


class Exit(IntEnum):
    """What ``wbc-sim`` returns to the shell."""

    OK = 0
    """Every run ended with the robot standing."""
    FELL = 1
    """A run ended with the robot fallen, or with the controller refusing a step."""
    USAGE = 2
    """Bad command line (argparse exits with this code itself)."""
    BAD_INPUT = 3
    """A bad input file (scenario, robot description, URDF or controller TOML):
    unreadable, malformed, or a bad field."""
    RUNTIME = 4
    """The environment cannot run the simulation (missing ``[sim]`` dependencies, outputs
    that cannot be written)."""
    INTERRUPTED = 130
    """Ctrl-C: the current run's summary and log are still written."""


EXIT_CODES_HELP = """\
exit codes:
  0    every run stayed up
  1    a run fell (or the controller refused a step)
  2    usage error (bad command line)
  3    bad input file (scenario, robot description, URDF or controller TOML):
       unreadable, malformed, or a bad field
  4    runtime error (missing [sim] dependencies, no display for --viewer, a port
       in use for --live, outputs that cannot be written)
  130  interrupted (Ctrl-C)"""
"""The epilog of ``wbc-sim --help``."""
