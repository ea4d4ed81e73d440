"""Issue 19, under-speed function and study-point limits (docs/theory/pump.md "Anti-stall"): the threshold follows
the governor's target (circuit input governor_target_rad_s), the sensed speed is a first-order filter of the shaft
speed, the name lists match the kernel layout, and Circuit.validate_study_point judges with the circuit's own
limits (the second shipped machine, perkins_ad3152_ls45)."""

import math

import numpy as np
import pytest

from mobilecosim.cosim.system import HYD_ACC_NAMES, HYD_INPUTS
from mobilecosim.errors import InputError
from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.machine import Machine
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S


@pytest.fixture(scope="module")
def circuit():
    return Circuit.from_sets()


def test_threshold_is_target_minus_margin(circuit):
    """At a 1500 r/min target the threshold is 1500 - 100 r/min: 1350 r/min asks for g (1400 - 1350)/1400, where
    the absolute 1100 r/min threshold (no target, a circuit run alone) asks for nothing; a target below the absolute
    threshold (1000 r/min) does not cut at 990 r/min, above its own 900 r/min threshold."""
    p = circuit.kernel_args()[0]
    cp = circuit.circuit
    g, r = cp.underspeed_gain_1, cp.underspeed_rate_1_s
    long_dt = 10.0 / r  # long enough for the rate limit to reach the target cut
    thr = 1500.0 - cp.underspeed_margin_rpm
    want = g * (thr - 1350.0) / thr
    got = K.underspeed_update(0.0, 1350.0 * RPM_RAD_S, p, True, long_dt, 1500.0 * RPM_RAD_S)
    assert got == pytest.approx(want, rel=1e-12)
    assert K.underspeed_update(0.0, 1350.0 * RPM_RAD_S, p, True, long_dt, 0.0) == 0.0
    assert K.underspeed_update(0.0, 990.0 * RPM_RAD_S, p, True, long_dt, 1000.0 * RPM_RAD_S) == 0.0
    # the absolute threshold still cuts at 990 r/min without a target
    assert K.underspeed_update(0.0, 990.0 * RPM_RAD_S, p, True, long_dt, 0.0) > 0.0


def test_target_input_and_name_lists_follow_the_layout(circuit):
    """The target is an input appended at the end of u; the master's name lists match the kernel's sizes."""
    assert K.U_TARGET_SPEED == K.N_U - 1
    assert HYD_INPUTS["governor_target_rad_s"] == K.U_TARGET_SPEED
    assert all(0 <= j < K.N_U for j in HYD_INPUTS.values())
    assert len(HYD_ACC_NAMES) == K.N_ACC
    assert HYD_ACC_NAMES[K.ACC_US_CUT] == "underspeed_cut_1"
    assert HYD_ACC_NAMES[K.ACC_US_OMEGA_F] == "underspeed_speed_sensed_rad_s"
    # the last two hand-written slots, before the generated netlist parameter block (kernel.P_NET0)
    assert K.P_US_TAU == K.P_NET0 - 1 and K.P_US_MARGIN == K.P_NET0 - 2
    u = circuit.inputs(p_load_Pa=1e7, flow_demand_m3_s=1e-3, governor_target_rad_s=150.0)
    assert u[K.U_TARGET_SPEED] == 150.0
    with pytest.raises(InputError, match="governor_target_rad_s=-1"):
        circuit.inputs(p_load_Pa=1e7, flow_demand_m3_s=1e-3, governor_target_rad_s=-1.0)


def test_sensed_speed_is_a_first_order_filter(circuit):
    """Circuit alone, function on: the first call starts the sensed speed at the shaft speed; after a speed step
    held for n calls of T it is w1 + (w0 - w1) exp(-n T / tau) (exact for the held input)."""
    cp = circuit.circuit
    w0, w1 = 1300.0 * RPM_RAD_S, 1250.0 * RPM_RAD_S
    x, u = circuit.initial_state(100.0 * BAR_PA, 50.0 * L_MIN_M3_S, w0)
    u[K.U_UNDERSPEED_ON] = 1.0
    u[K.U_TARGET_SPEED] = 1500.0 * RPM_RAD_S
    acc = circuit.new_acc()
    dt, n_sub = 2.5e-4, 8
    circuit.advance(x, w0, u, dt, n_sub, acc)
    assert acc[K.ACC_US_OMEGA_F] == w0
    n = 10
    for _ in range(n):
        circuit.advance(x, w1, u, dt, n_sub, acc)
    want = w1 + (w0 - w1) * math.exp(-n * dt * n_sub / cp.underspeed_filter_s)
    assert acc[K.ACC_US_OMEGA_F] == pytest.approx(want, rel=1e-12)
    assert acc[K.ACC_US_CUT] > 0.0  # both speeds are below 1500 - 100 r/min


def test_off_function_leaves_the_sensing_alone(circuit):
    """With the function off and no cut, the kernel skips it: the sensed speed stays at 0 (not started); switched
    off after a cut, the sensing stops once the cut is released, so that a later switch-on starts it afresh."""
    w = 1000.0 * RPM_RAD_S
    x, u = circuit.initial_state(100.0 * BAR_PA, 50.0 * L_MIN_M3_S, w)
    acc = circuit.new_acc()
    circuit.advance(x, w, u, 2.5e-4, 8, acc)
    assert acc[K.ACC_US_OMEGA_F] == 0.0 and acc[K.ACC_US_CUT] == 0.0
    u[K.U_UNDERSPEED_ON], u[K.U_TARGET_SPEED] = 1.0, 1500.0 * RPM_RAD_S
    for _ in range(20):
        circuit.advance(x, w, u, 2.5e-4, 8, acc)
    assert acc[K.ACC_US_CUT] > 0.0 and acc[K.ACC_US_OMEGA_F] == w
    u[K.U_UNDERSPEED_ON] = 0.0
    for _ in range(200):  # 0.4 s: the rate limit releases any cut up to 2 in that time
        circuit.advance(x, w, u, 2.5e-4, 8, acc)
    assert acc[K.ACC_US_CUT] == 0.0 and acc[K.ACC_US_OMEGA_F] == 0.0


@pytest.fixture(scope="module")
def perkins():
    return Machine.load("perkins_ad3152_ls45").circuit()


def test_study_point_limits_are_the_circuits_own(perkins, circuit):
    """The 45 cm3/rev pump of perkins_ad3152_ls45 runs to 2600 r/min and gives about 115 l/min there: 2400 r/min
    is a valid point (the paper's grid stops at 2200), 180 l/min (the paper's grid top) is not; the p_LS bound is
    the pressure compensator setting minus the margin."""
    lim = perkins.study_point_limits()
    c = perkins.circuit
    assert lim["p_ls_bar"][1] == pytest.approx((c.pc_setting_Pa - c.margin_setting_Pa) / BAR_PA, rel=1e-12)
    assert lim["speed_rpm"] == (perkins.pump.speed_min_rpm, perkins.pump.speed_max_rpm)
    q_top = perkins.max_flow_l_min(perkins.pump.speed_max_rpm, 0.0)
    assert lim["flow_l_min"][1] == q_top and 100.0 < q_top < 180.0
    perkins.validate_study_point(100.0, 60.0, 2400.0)
    with pytest.raises(InputError, match=r"flow_l_min=180 l/min is out of range"):
        perkins.validate_study_point(100.0, 180.0, 2000.0)
    with pytest.raises(InputError, match=r"speed_rpm=2700 r/min is out of range"):
        perkins.validate_study_point(100.0, 60.0, 2700.0)
    # the default machine's 84 cm3/rev pump gives the paper's 180 l/min
    circuit.validate_study_point(250.0, 180.0, 2200.0)
    assert np.isfinite(circuit.study_point_limits()["flow_l_min"][1])
