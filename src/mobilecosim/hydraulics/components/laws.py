"""Small laws the components share, inlined into each caller (numba IR inlining: no call): the orifice law of
:mod:`mobilecosim.hydraulics.fluid` (one copy, re-wrapped for inlining as :mod:`mobilecosim.hydraulics.spool`
does), the opening ramp of a check valve, and a smooth sign."""

from __future__ import annotations

import math

from numba import njit

from mobilecosim.hydraulics.fluid import orifice as _orifice
from mobilecosim.hydraulics.spool import stop_contact as stop_contact  # re-exported: the one penalty contact

orifice = njit(inline="always")(_orifice.py_func)


@njit(inline="always")
def check_ramp(dp, dp_open):
    """Opening fraction [-] of a check valve and its derivative [1/Pa]: 0 for dp <= 0, dp/dp_open on the ramp,
    1 above dp_open [Pa] (the load-holding check of docs/theory/hydraulics.md)."""
    if dp <= 0.0:
        return 0.0, 0.0
    if dp < dp_open:
        return dp / dp_open, 1.0 / dp_open
    return 1.0, 0.0


@njit(inline="always")
def smooth_sign(v, v_eps):
    """tanh(v/v_eps) [-] and its derivative [1/(unit of v)]: a sign function smooth over |v| < v_eps."""
    t = math.tanh(v / v_eps)
    return t, (1.0 - t * t) / v_eps


@njit(inline="always")
def clip_edge(s, s_max):
    """Opening clip(s, 0, s_max) and its derivative (1 inside, 0 outside)."""
    if s <= 0.0:
        return 0.0, 0.0
    if s >= s_max:
        return s_max, 0.0
    return s, 1.0
