"""Heading change, level crossings and the zig-zag overshoots of a manoeuvre history: the one definition that the
manoeuvre study (ship.studies.manoeuvre) reports and its plots (ship.studies.plots) draw.

A history is a mapping of equally long 1-D arrays, SI units: ``t`` (s), ``psi`` (heading, rad, clockwise from north).
This module imports neither the study nor the plots, so each imports it without a cycle (tests/test_layout.py).
"""
from __future__ import annotations

import math
from typing import Mapping, Optional

import numpy as np


def heading_change(hist: Mapping[str, np.ndarray]) -> np.ndarray:
    """Heading change from the start, unwrapped, rad."""
    return np.unwrap(hist["psi"]) - hist["psi"][0]


def first_crossing(values: np.ndarray, level: float, start: int = 0) -> Optional[float]:
    """Fractional index where ``values`` first reaches ``level`` (rising) at or after index ``start`` (linear between
    samples); None if never."""
    idx = np.nonzero(values[start:] >= level)[0]
    if idx.size == 0:
        return None
    i = start + idx[0]
    if i == 0:
        return 0.0
    a, b = values[i - 1], values[i]
    return i - 1 + (level - a) / (b - a)


def zigzag_overshoots(hist: Mapping[str, np.ndarray], angle_deg: float, sign: float) -> list[tuple[float, float]]:
    """The overshoot angles (deg) of a zig-zag history and the times (s) of their extremes, in order.

    The one definition (ITTC 7.5-04-02-01, IMO MSC.137(76)): the k-th overshoot is the heading change's
    extreme beyond the k-th check (heading change reaching +angle, -angle, +angle, ... with the first rudder
    side ``sign`` = +1 starboard, -1 port) up to the next check, minus the angle. An overshoot whose next
    check the record has not reached is left out.
    """
    chg = sign * np.degrees(heading_change(hist))
    t = hist["t"]
    out: list[tuple[float, float]] = []
    check = first_crossing(chg, angle_deg)
    direction = 1.0
    while check is not None:
        i_a = int(math.ceil(check))
        check = first_crossing(-direction * chg, angle_deg, i_a)
        if check is None:
            break
        i_b = int(math.ceil(check))
        i = i_a + int(np.argmax(direction * chg[i_a:i_b]))
        out.append((float(direction * chg[i] - angle_deg), float(t[i])))
        direction = -direction
    return out
