"""The master's cached loop with the package's own kernels built in (cosim.native, issue 12) is the generic loop
with first-class kernel arguments (cosim.kernel.run_ticks) bit for bit, and the master picks it only for those
kernels."""

import numpy as np

from mobilecosim.cosim import kernel as CK
from mobilecosim.cosim import native
from mobilecosim.cosim.scenario import Scenario
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.engine import kernel as EK
from mobilecosim.hydraulics import kernel as HK

SCEN = {
    "name": "native",
    "duration_s": 0.1,
    "target_speed_rpm": 1800,
    "flow_demand_l_min": 60,
    "load_pressure_bar": 100,
}


def _run(monkeypatch, use_native: bool):
    if not use_native:
        monkeypatch.setattr(native, "is_native", lambda *a: False)
    sysm = CoupledSystem.default()
    sc = Scenario.from_dict(SCEN)
    st = sysm.scenario_start(sc)
    m = sysm.master(st.e0, st.x0, st.u0)
    res = m.run(
        sc.duration_s,
        st.omega_start,
        st.profiles,
        rack0=st.rack0,
        omega_history_rad_s=st.omega0,
        as_dataset=False,
        chunk_ticks=17,
    )
    monkeypatch.undo()
    return res


def test_native_loop_equals_generic_loop_bit_for_bit(monkeypatch):
    a = _run(monkeypatch, True)
    b = _run(monkeypatch, False)
    assert a.rec.shape == b.rec.shape and a.rec.shape[0] == 50
    assert np.array_equal(a.rec, b.rec)
    assert np.array_equal(a.m_acc, b.m_acc)
    for k in a.final_state:
        assert np.array_equal(a.final_state[k], b.final_state[k]), k


def test_native_only_for_the_package_kernels():
    assert native.is_native(EK.engine_advance, HK.circuit_advance, EK.full_load_fuel_kg, EK.soi_rad)
    assert not native.is_native(EK.engine_advance, CK.null_circuit, EK.full_load_fuel_kg, EK.soi_rad)
