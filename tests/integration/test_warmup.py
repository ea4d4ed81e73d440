"""`mobilecosim compile` (warmup.compile_all) runs every part on the default machine and leaves a result-free
trace: it reports each part, and the engine kernels it compiled give the same point as before it ran. It leaves
the map-based strategy's fuel table in the per-user map cache under the key the cycle study looks up (issue 19)."""

import json

from mobilecosim.engine import Engine
from mobilecosim.warmup import compile_all


def test_compile_all_runs_every_part(monkeypatch, tmp_path):
    monkeypatch.setenv("MOBILECOSIM_CACHE", str(tmp_path / "maps"))
    # its last step prunes old numba cache folders under the cache root: here an empty one, not the folders the
    # other test processes (pytest-xdist) load kernels from (numba's own cache folder was set at its import;
    # tests/unit/test_jit_cache.py checks the pruning)
    monkeypatch.setenv("MOBILECOSIM_NUMBA_CACHE", str(tmp_path / "numba_root"))
    lines = []
    before = Engine.from_set().run_point(1500.0, 30.0)
    times = compile_all(report=lines.append)
    assert list(times) == [
        "engine point",
        "pump steady state",
        "coupled run",
        "steady study (one point)",
        "working cycle (map-based fuel table)",
        "step test",
        "pump maps",
        "figures",
    ]
    assert all(t >= 0.0 for t in times.values()) and len(lines) >= len(times)
    after = Engine.from_set().run_point(1500.0, 30.0)
    assert after.torque_Nm == before.torque_Nm and after.bsfc_g_kWh == before.bsfc_g_kWh

    # the cycle study's system (rebuilt from the resolved machine, as its workers do) finds the table on disk
    from mobilecosim.cycles import strategies
    from mobilecosim.machine import Machine

    assert list((tmp_path / "maps").glob("cycle_fuel_table_*.json"))
    from mobilecosim.cosim.system import CoupledSystem

    resolved = json.loads(json.dumps(Machine.load().resolved(), sort_keys=True))
    system = CoupledSystem.from_machine(Machine.from_resolved(resolved))
    monkeypatch.setattr(strategies, "_TABLES", {})

    def no_rebuild(*a, **k):
        raise AssertionError("the fuel table was rebuilt instead of read from the cache")

    monkeypatch.setattr("mobilecosim.studies.evaluators.FastEvaluator", no_rebuild)
    t = strategies.fuel_table(system)
    assert t["fuel_rate_g_s"].ndim == 3 and (t["fuel_rate_g_s"] > 0).any()
