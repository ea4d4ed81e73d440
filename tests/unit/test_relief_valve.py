"""The main pressure-relief valve of the shipped netlist (one instance line in hydraulics/netlist/ls_default.yaml)
bounds the delivery pressure when the flow-control valve closes at once at full flow (issue 22): before it, the
pump's flow had nowhere to go until the swash plate destroked, and the delivery pressure rose to about 900-1000 bar
(docs/cycles.md, measured on dig_dump; here 940 bar at 120 l/min)."""

from __future__ import annotations

import numpy as np
import pytest

from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.netlist import SHIPPED, load_netlist
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

SPEED_RPM = 1500.0
P_LOAD_BAR = 200.0
FLOW_L_MIN = 120.0  # near the 84 cm3/rev pump's full displacement at 1500 r/min (126 l/min geometric)
T_S = 0.5  # the swash plate has destroked long before (the peak comes within a few ms)


@pytest.fixture(scope="module")
def circ():
    return Circuit.from_sets()


def _relief(net):
    (line,) = [i for i in net["instances"] if i["type"] == "relief_valve"]
    return line


def _peak_after_closure(circ, p):
    w = SPEED_RPM * RPM_RAD_S
    x, u = circ.initial_state(P_LOAD_BAR * BAR_PA, FLOW_L_MIN * L_MIN_M3_S, w)
    u_closed = u.copy()
    u_closed[K.U_VALVE_AREA] = 0.0  # the valve closes within one step
    _, tab = circ.kernel_args()
    acc = np.zeros(K.N_ACC)
    n_call = 8
    peak = x[K.X_PD]
    for _ in range(int(round(T_S / (n_call * circ.dt_default_s)))):
        K.circuit_advance(x, p, tab, w, u_closed, circ.dt_default_s, n_call, acc)
        assert acc[K.ACC_STATUS] == K.STATUS_OK
        peak = max(peak, x[K.X_PD])
    return peak / BAR_PA


def test_relief_bounds_the_delivery_pressure_at_a_sudden_valve_closure(circ):
    line = _relief(load_netlist(SHIPPED))
    crack, override = line["p_crack_bar"], line["override_bar"]
    p, _ = circ.kernel_args()
    with_relief = _peak_after_closure(circ, p)
    # the valve opened (the pressure reached its setting) and held the pressure below setting + override: its
    # flow at setting + override is the rated 250 l/min, more than the pump's 126 l/min at this speed, and its
    # flow grows monotonically with the pressure, so the pressure cannot rise further (a static valve: no overshoot
    # of its own)
    assert crack < with_relief <= crack + override, with_relief
    # the same closure with the valve's setting out of reach (its parameter slot, not a netlist change): the
    # pressure rises far above setting + override before the swash plate destrokes
    p_off = p.copy()
    p_off[K.P_NET0 + list(K.NET_PARAM_NAMES).index("relief.p_crack_bar")] = 1e12
    without = _peak_after_closure(circ, p_off)
    assert without > crack + override + 300.0, without
