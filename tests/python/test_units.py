"""The lengths that ``wbc-sim`` prints: millimetres, and no sign on a rounded zero."""

from __future__ import annotations

from wbc.sim.units import fixed, mm


def test_a_length_that_rounds_to_zero_has_no_sign() -> None:
    assert mm(-1e-9) == "0.0"
    assert mm(-4e-5) == "0.0"
    assert fixed(-0.04) == "0.0"
    assert fixed(-0.0, 2) == "0.00"


def test_other_lengths_keep_their_sign_and_digits() -> None:
    assert mm(-6e-4) == "-0.6"
    assert mm(0.0123) == "12.3"
    assert mm(0.0123, 2) == "12.30"
    assert fixed(-0.06) == "-0.1"
    assert mm(None) == "-"
