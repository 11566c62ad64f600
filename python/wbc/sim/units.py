"""The one units scheme of every plot, table and CSV that ``wbc-sim`` writes.

Lengths in millimetres (the margins, the ZMP and the CoM excursions are a few
centimetres at most, so millimetres keep them readable without decimals),
times in seconds, forces in newtons, angles in degrees. The JSON summaries and
the MCAP log stay in SI units (metres), as the controller speaks them.
"""

from __future__ import annotations

from typing import Any

MM = 1000.0
"""Metres to millimetres."""


def fixed(v: float, digits: int = 1) -> str:
    """``v`` with ``digits`` decimals, a value that rounds to zero written without sign.

    A centre of pressure on an edge can come out a rounding error outside it.
    """
    text = f"{v:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def mm(x: Any, digits: int = 1) -> str:
    """A length in metres written in millimetres, ``"-"`` for a missing value."""
    return "-" if x is None else fixed(MM * float(x), digits)


def to_mm(x: Any) -> float | None:
    """A length in metres as millimetres, ``None`` kept."""
    return None if x is None else MM * float(x)
