"""Repeatable results (issue 13): kernels compiled in a cold process and kernels loaded from numba's cache give
the same bits, whatever order a process calls them in.

A probe script runs (1) in a subprocess with ``NUMBA_CACHE_DIR`` pointing to an empty folder, so that every kernel
compiles in that process and is written to the cache, (2) in a second subprocess with the now warm cache, and (3)
in a third warm one that calls the same things in the reverse order (which copy of a kernel a non-inlined call
reaches was decided by what the process had loaded first: mobilecosim.jit). Every probed float must be equal bit
for bit. The probe covers the circuit kernels called from Python (rhs_jac, steady_newton, outputs,
circuit_advance), the engine (run_point, engine_advance) and the coupled master (run_ticks) through one task of the
simulated steady study, which is where cold and warm results used to differ (33 of 179 results, up to 2e-13).
"""

import json
import os
import subprocess
import sys

PROBE = r"""
import json, sys
import numpy as np

order = sys.argv[2]
out = {}


def hx(a):
    return [float(v).hex() for v in np.ravel(np.asarray(a, dtype=float))]


def circuit():
    from mobilecosim.hydraulics import kernel as K
    from mobilecosim.hydraulics.circuit import Circuit
    from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

    c = Circuit.from_sets()
    p, tab = c.kernel_args()
    om = 1200.0 * RPM_RAD_S
    u = c.inputs(p_load_Pa=20.0 * BAR_PA, flow_demand_m3_s=30.0 * L_MIN_M3_S)
    x = c.guess_state(20.0 * BAR_PA, 30.0 * L_MIN_M3_S, om)
    f, J, aux = np.empty(K.N_X), np.zeros((K.N_X, K.N_X)), np.empty(K.N_AUX)
    K.rhs_jac(x, p, tab, om, u, f, J, aux, True)
    out["rhs_jac"] = hx(f) + hx(J)
    xs = x.copy()
    it = K.steady_newton(xs, p, tab, om, u, K.NEWTON_STEP_LIMITS, K.NEWTON_TOLERANCES, K.NEWTON_MAX_ITER)
    out["steady_newton"] = hx(xs) + [it]
    K.outputs(xs, p, tab, om, u, aux)
    out["outputs"] = hx(aux)
    acc = c.new_acc()
    T = K.circuit_advance(xs, p, tab, om, u, c.dt_default_s, 500, acc)
    out["circuit_advance"] = hx(xs) + hx(acc) + hx([T])


def engine():
    import math
    from mobilecosim.engine import Engine
    from mobilecosim.engine import kernel as EK
    from mobilecosim.units import MG_KG, RPM_RAD_S

    eng = Engine.from_set()
    r = eng.run_point(1500.0, 0.6 * eng.full_load_fuel_mg(1500.0))
    out["run_point"] = hx([r.torque_Nm, r.pmax_bar, r.exhaust_temperature_K]) + hx(r.state)
    st = r.state.copy()
    p, tab = eng.kernel_args()
    acc = np.zeros(EK.N_ACC)
    om = 1500.0 * RPM_RAD_S
    T = EK.engine_advance(st, p, tab, om, 40.0 * MG_KG, math.radians(8.0), 2e-3, math.radians(1.0), acc)
    out["engine_advance"] = hx(st) + hx(acc) + hx([T])


def coupled():
    from mobilecosim.studies import evaluators as E
    from mobilecosim.studies.config import StudyConfig
    from mobilecosim.studies.engine_map import build_engine_map

    # a small engine map built in this process (the fast path's full map takes half a minute)
    E.build_engine_map = lambda engine, **kw: build_engine_map(engine, speeds_rpm=[1400.0, 1500.0, 1600.0, 1700.0],
                                                               fractions=[0.25, 0.5, 0.75, 1.0], use_cache=False)
    ev = E.SimulatedEvaluator(StudyConfig())
    out["map"] = hx(ev.fast.map.torque_Nm)
    r = ev(86.6667, 70.0, 1575.0)
    out["steady_task"] = [r["status"]] + hx([r["fuel_rate_g_s"], r["engine_torque_Nm"], r["p_delivery_bar"]])


steps = [circuit, engine, coupled]
for step in (steps if order == "forward" else steps[::-1]):
    step()
json.dump(out, open(sys.argv[1], "w"))
"""


def _probe(tmp_path, cache, name, order):
    script = tmp_path / "probe.py"
    script.write_text(PROBE)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "MOBILECOSIM_CACHE": str(tmp_path / "mcache")}
    res = tmp_path / f"{name}.json"
    r = subprocess.run(
        [sys.executable, str(script), str(res), order], env=env, capture_output=True, text=True, timeout=900
    )
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(res.read_text())


def test_cold_and_warm_compile_cache_give_identical_bits(tmp_path):
    cache = tmp_path / "numba_cache"
    cache.mkdir()
    cold = _probe(tmp_path, cache, "cold", "forward")
    assert any(cache.rglob("*.nbi")), "the cold run did not fill the numba cache"
    warm = _probe(tmp_path, cache, "warm", "forward")
    warm_rev = _probe(tmp_path, cache, "warm_reversed", "reverse")
    assert cold["steady_task"][0] == 0  # the probed task is a served steady state
    for k in cold:
        assert warm[k] == cold[k], f"{k}: warm-cache result differs from the cold compile"
        assert warm_rev[k] == cold[k], f"{k}: result depends on the order the process called the kernels"
