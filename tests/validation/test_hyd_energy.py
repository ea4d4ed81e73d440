"""Hydraulic energies of the circuit kernel against the recorded pressures and flows.

The kernel accumulates energies with the trapezoidal rule over the steps of a call (docs/theory/hydraulics.md).
Recomputing the same sums from the states and outputs recorded at every step of a transient must give the
accumulators to rounding: the same per-step products summed in another order, 400 terms of one sign, n eps = 400 x
1.1e-16 = 4.4e-14 relative at most (measured 1.3e-16 to 1.3e-15): asserted at 1e-12 (issue 20; it was 1e-9). The
balances exact by construction hold to rounding too."""

import numpy as np
import pytest

from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.steptest import step_scenario

T_S = 0.1  # transient: the step test's +80 bar load step applied at t = 0, inputs constant after
RESUM_REL = 1e-12  # the same sums in another order (module docstring)


@pytest.fixture(scope="module")
def record():
    c = Circuit.from_sets()
    sc = step_scenario(c, t_end_s=0.06)
    u = sc.u_rows[1]  # back pressure +80 bar from the start
    dt = c.dt_default_s
    n = int(round(T_S / dt))
    t, X, A, acc = c.run_schedule(sc.x0, sc.omega_rad_s, u[None, :], np.array([n]), dt, 1)
    return c, sc.omega_rad_s, dt, X, A, acc


def test_accumulated_energies_are_the_integrals_of_the_record(record):
    c, w, dt, X, A, acc = record
    p_in = c.pump.p_inlet_Pa
    assert np.ptp(X[:, K.X_PL]) > 50e5 and np.ptp(X[:, K.X_PD]) > 50e5  # a transient, not a resting state

    def trap(y):  # run_schedule at stride 1: one call (one trapezoid) a step
        return dt * float(np.sum(0.5 * (y[1:] + y[:-1])))

    pd, pl = X[:, K.X_PD], X[:, K.X_PL]
    W_hyd = trap((pd - p_in) * A[:, K.AUX_Q_PUMP])
    W_load = trap(pl * A[:, K.AUX_Q_VALVE])
    W_valve = trap((pd - pl) * A[:, K.AUX_Q_VALVE])
    W_pilot = trap((pd - p_in) * A[:, K.AUX_Q_PILOT])
    W_shaft = trap(A[:, K.AUX_TORQUE]) * w
    assert acc[K.ACC_W_HYD] == pytest.approx(W_hyd, rel=RESUM_REL)
    assert acc[K.ACC_W_LOAD] == pytest.approx(W_load, rel=RESUM_REL)
    assert acc[K.ACC_W_VALVE] == pytest.approx(W_valve, rel=RESUM_REL)
    assert acc[K.ACC_W_PILOT] == pytest.approx(W_pilot, rel=RESUM_REL)
    assert acc[K.ACC_W_SHAFT] == pytest.approx(W_shaft, rel=RESUM_REL)
    assert acc[K.ACC_V_PUMP] == pytest.approx(trap(A[:, K.AUX_Q_PUMP]), rel=RESUM_REL)
    assert acc[K.ACC_V_VALVE] == pytest.approx(trap(A[:, K.AUX_Q_VALVE]), rel=RESUM_REL)
    # exact by construction: pump loss is shaft minus hydraulic work
    assert acc[K.ACC_W_PUMP_LOSS] == pytest.approx(acc[K.ACC_W_SHAFT] - acc[K.ACC_W_HYD], rel=1e-12)


# ---- the main relief valve open: its loss in the account (issue 22) ----------------------------------------------
SPEED_RPM = 1500.0
CLOSE_FROM_L_MIN = 120.0  # the flow-control valve closes at once from this flow (tests/unit/test_relief_valve.py)
HYD_LINK_REL = 1e-4  # the hydraulic link's bound of the coupled account (tests/integration/test_cosim_system.py)
RELIEF_SCENARIO = {
    "name": "relief_opens",
    "duration_s": 1.5,
    "target_speed_rpm": 1800,
    "flow_demand_l_min": [[0, 100], [1.0, 100], [1.0, 0]],  # the valve closes at once: the relief takes the flow
    "load_pressure_bar": 150,
}


def test_relief_loss_is_the_integral_of_its_flow_work():
    """A sudden valve closure opens the relief valve (test_relief_valve.py): its accumulator is the trapezoidal
    integral of (p_D - p_tank) Q_relief, Q_relief recomputed from the recorded p_D with the one relief law
    (components.relief.relief_static_flow), to the rounding of a resummation. Measured: 1907.4 J, 83 % of the
    pump's hydraulic work over the 50 ms, resummed to 4.8e-16 relative."""
    from mobilecosim.hydraulics.components.relief import relief_static_flow
    from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

    c = Circuit.from_sets()
    w = SPEED_RPM * RPM_RAD_S
    x0, u = c.initial_state(200.0 * BAR_PA, CLOSE_FROM_L_MIN * L_MIN_M3_S, w)
    u[K.U_VALVE_AREA] = 0.0
    dt = c.dt_default_s
    t, X, A, acc = c.run_schedule(x0, w, u[None, :], np.array([int(round(0.05 / dt))]), dt, 1)
    p, _ = c.kernel_args()
    crack = p[K.P_NET0 + K.NET_PARAM_NAMES.index("relief.p_crack_bar")]
    gain = p[K.P_NET0 + K.NET_PARAM_NAMES.index("relief.area_gain")]
    dp = X[:, K.X_PD] - p[K.P_P_TANK]
    assert dp.max() > crack  # the valve opened
    q = np.array([relief_static_flow(p[K.P_K_OR], gain, crack, float(d), p[K.P_DP_TR])[0] for d in dp])
    y = dp * q
    W_relief = dt * float(np.sum(0.5 * (y[1:] + y[:-1])))
    assert W_relief > 0.01 * acc[K.ACC_W_HYD]  # a share of the pump's work worth accounting for
    assert acc[K.ACC_W_RELIEF] == pytest.approx(W_relief, rel=RESUM_REL)


def test_account_closes_with_the_relief_valve_open():
    """The coupled account with the relief valve open: its loss is one of the sinks (energy_relief_loss_J), the
    hydraulic link closes within the bound it has without the valve, and the whole chain to that link's residual;
    the same account without the relief's term would miss its share (measured 3.8 %) by far more than the bound.
    Measured: relief 1089.5 J of 28695.5 J, link 4.3e-6 relative (before the relief term: 3.8e-2, the test failed)."""
    from mobilecosim.cosim.scenario import Scenario
    from mobilecosim.cosim.system import CoupledSystem

    ds = CoupledSystem.default().simulate(Scenario.from_dict(RELIEF_SCENARIO))
    a = ds.attrs
    w_hyd, w_relief = a["energy_hydraulic_J"], a["energy_relief_loss_J"]
    assert w_relief == float(ds["hyd_acc_relief_loss_J"].values[-1]) > 0.01 * w_hyd
    assert a["hydraulic_link_error_pct"] / 100.0 < HYD_LINK_REL, a["hydraulic_link_error_pct"]
    resid_hyd_J = a["hydraulic_link_error_pct"] / 100.0 * w_hyd
    assert a["energy_balance_error_pct"] / 100.0 * a["energy_fuel_J"] <= resid_hyd_J * (1 + 1e-6) + 1e-6
    without = w_hyd - (a["energy_load_J"] + a["energy_valve_loss_J"] + a["energy_pilot_J"] + a["energy_oil_storage_J"])
    assert abs(without) / w_hyd > 100.0 * HYD_LINK_REL
