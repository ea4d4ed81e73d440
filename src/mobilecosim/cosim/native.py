"""The master's loop specialised to the package's own engine and circuit kernels, cached on disk.

:func:`mobilecosim.cosim.kernel.run_ticks` takes the component kernels as first-class function arguments, which
numba cannot cache across processes; it is compiled in every process. ``run_ticks_native`` is the same loop body
(``kernel.ticks_inline``, inlined at numba's IR level) with the engine (:func:`mobilecosim.engine.kernel.
engine_advance` and its tables) and the circuit (:func:`mobilecosim.hydraulics.kernel.circuit_advance`) fixed, so
its signature holds arrays and scalars only and it loads from the cache. :meth:`Master.run` uses it whenever the
blocks carry these kernels; results are bit-identical to ``run_ticks`` (the same code; strict IEEE arithmetic,
:mod:`mobilecosim.jit`).
"""

from __future__ import annotations

from numba import njit

import mobilecosim.jit  # noqa: F401  (registers the package's numba cache locator before the kernels below)
from mobilecosim.cosim.kernel import ticks_inline
from mobilecosim.engine import kernel as EK
from mobilecosim.hydraulics import kernel as HK


@njit(cache=True)
def run_ticks_native(
    eng_state,
    eng_p,
    eng_tab,
    eng_acc,
    eng_status_idx,
    hyd_x,
    hyd_p,
    hyd_tab,
    hyd_u,
    hyd_acc,
    hyd_status_idx,
    gov_state,
    gov_p,
    shaft_state,
    shaft_p,
    prof_t,
    prof_v,
    prof_n,
    prof_dest,
    t0,
    k0,
    n_ticks,
    h,
    n_sub,
    dtheta_max,
    hyd_rec_idx,
    rec,
    m_acc,
    ext_v,
    ext_on,
):
    """:func:`mobilecosim.cosim.kernel.run_ticks` with ``eng_fn = engine_advance``, ``hyd_fn = circuit_advance``,
    ``flfuel_fn = full_load_fuel_kg`` and ``soi_fn = soi_rad`` (the other arguments and the result are the same)."""
    return ticks_inline(
        EK.engine_advance,
        HK.circuit_advance,
        EK.full_load_fuel_kg,
        EK.soi_rad,
        (eng_state, eng_p, eng_tab, eng_acc, eng_status_idx),
        (hyd_x, hyd_p, hyd_tab, hyd_u, hyd_acc, hyd_status_idx),
        (gov_state, gov_p, shaft_state, shaft_p),
        (prof_t, prof_v, prof_n, prof_dest),
        (t0, k0, n_ticks, h, n_sub, dtheta_max, hyd_rec_idx, rec, m_acc, ext_v, ext_on),
    )


def is_native(eng_fn, hyd_fn, flfuel_fn, soi_fn) -> bool:
    """True when the blocks carry exactly the kernels ``run_ticks_native`` has built in."""
    return (
        eng_fn is EK.engine_advance
        and hyd_fn is HK.circuit_advance
        and flfuel_fn is EK.full_load_fuel_kg
        and soi_fn is EK.soi_rad
    )
