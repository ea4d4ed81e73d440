"""The generated excavator front (hydraulics/netlist/gen_excavator.py) against independent references: a stiff
scipy Radau solution of the same equations for a short lever sequence, the main relief's bound after an instant
closure of every spool, the energy account over the new sinks, and the boom's lift speed at a steady lever against
the pre-compensated section's steady law in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from mobilecosim.hydraulics.netlist import load_netlist
from mobilecosim.hydraulics.netlist.module_runtime import ModuleCircuit, instance_params, rest_state, run_levers

OMEGA = 2000.0 * math.pi / 30.0  # pump shaft speed [rad/s] (2000 r/min)
DT = 2.5e-4  # the circuit set's default step [s]
BAR = 1e5


@pytest.fixture(scope="module")
def settled():
    """The module at rest, settled 0.5 s with the spools centred: (circuit, work array copy)."""
    mc = ModuleCircuit("excavator")
    mc.x[:] = rest_state(mc)
    run_levers(mc, [(0.5, {})], OMEGA, DT, 2000)
    assert mc.acc[mc.mod.ACC_STATUS] == 0.0
    return mc, mc.w.copy()


def _reset(mc, w0):
    mc.w[:] = w0
    mc.acc[:] = 0.0


SEQUENCE = [
    (0.15, {"boom_valve.spool_1": 0.8}),
    (0.15, {"arm_valve.spool_1": 0.6, "swing_valve.spool_1": 0.5}),
    (0.10, {"boom_valve.spool_1": 0.0}),  # the boom spool closed at once while arm and swing move on
]


def test_against_a_stiff_radau_solution(settled):
    mc, w0 = settled
    m = mc.mod
    npr = len(m.PRESSURE_STATES)
    _reset(mc, w0)
    x = mc.x.copy()
    ref = []
    atol = np.where(np.arange(m.N_X) < npr, 1.0, 1e-10)  # 1 Pa; 1e-10 m, rad, m/s
    for dur, inp in SEQUENCE:
        for k, v in inp.items():
            mc.set_inputs(**{k.replace(".", "__"): v})
        sol = solve_ivp(
            lambda t, y: mc.rhs(y, OMEGA, False)[0],
            (0.0, dur),
            x,
            method="Radau",
            rtol=1e-8,
            atol=atol,
            jac=lambda t, y: mc.rhs(y, OMEGA)[1],  # only Newton's matrix: the solution is Radau's own
        )
        assert sol.success
        x = sol.y[:, -1]
        ref.append(x.copy())
    errs = {}
    for dt in (DT, DT / 2):
        _reset(mc, w0)
        e = []
        for seg, r in zip(SEQUENCE, ref):
            run_levers(mc, [seg], OMEGA, dt, 10**6)
            assert mc.acc[m.ACC_STATUS] == 0.0
            e.append(np.max(np.abs(mc.x[:npr] - r[:npr])) / BAR)
        errs[dt] = e
    print("max pressure error [bar] at the segment ends:", {k: np.round(v, 3).tolist() for k, v in errs.items()})
    # the accuracy target, 1 bar: met at the default step while spools open; after the instant closure of
    # the boom spool (a sealed cylinder node rings) only at half the default step
    assert max(errs[DT][:2]) < 1.0
    assert max(errs[DT / 2]) < 1.0
    assert errs[DT / 2][2] < 0.5 * errs[DT][2]  # and it falls with the step (second order: a quarter)


def test_no_pressure_above_relief_after_an_instant_closure(settled):
    """Full lever on boom, arm and bucket, then every spool closed at once: the pump's swash plate cannot follow,
    the main relief takes its flow; no pressure above the setting plus its override (netlist values)."""
    mc, w0 = settled
    m = mc.mod
    _reset(mc, w0)
    relief = next(i for i in load_netlist("excavator")["instances"] if i["name"] == "relief")
    limit = (relief["p_crack_bar"] + relief["override_bar"]) * BAR
    seq = [
        (0.4, {"boom_valve.spool_1": 1.0, "arm_valve.spool_1": 1.0, "bucket_valve.spool_1": 1.0}),
        (0.3, {"boom_valve.spool_1": 0.0, "arm_valve.spool_1": 0.0, "bucket_valve.spool_1": 0.0}),
    ]
    t, X = run_levers(mc, seq, OMEGA, DT, 1)
    assert mc.acc[m.ACC_STATUS] == 0.0
    pmax = X[:, : len(m.PRESSURE_STATES)].max(axis=0)
    print("peak pressures [bar]:", dict(zip(m.STATE_NAMES, np.round(pmax / BAR, 1))))
    print("relief energy [J]:", mc.acc[m.ACC_NAMES.index("relief.W_abs_J")])
    assert pmax.max() <= limit


def test_swing_stopped_at_once_is_held_by_its_port_reliefs(settled):
    """The swing at speed, its spool closed at once: the motor's outlet port is shut off from tank, the upper
    structure's inertia drives its pressure up to the port relief, whose make-up check feeds the inlet port from
    tank; the swing is braked by it, and no pressure rises above the main relief's setting plus its override (the
    issue's bound). The port relief's own static characteristic at the motor's flow is exceeded by the overshoot
    of its first-order opening (time constant 2 ms of its set: the port pressure rises at E q / V meanwhile)."""
    mc, w0 = settled
    m = mc.mod
    _reset(mc, w0)
    t, X = run_levers(mc, [(1.5, {"swing_valve.spool_1": 0.6}), (1.0, {"swing_valve.spool_1": 0.0})], OMEGA, DT, 1)
    assert mc.acc[m.ACC_STATUS] == 0.0
    net = load_netlist("excavator")
    rv = instance_params(net, "swing_relief_B")
    sw = instance_params(net, "swing")
    relief = next(i for i in net["instances"] if i["name"] == "relief")
    omega_load = X[t <= 1.5, m.X_SWING_OMEGA][-1]
    q_motor = sw.displacement_m3_rev * sw.gear_ratio_1 * omega_load / (2 * math.pi)  # flow the motor pumps [m^3/s]
    p_static = rv.cracking_pressure_Pa + rv.override_pressure_Pa * q_motor / rv.rated_flow_m3_s
    pB = X[:, m.X_P_SWING_B]
    print(
        f"swing: {omega_load:.3f} rad/s at the stop, motor flow {q_motor * 6e4:.1f} l/min, peak p_B "
        f"{pB.max() / BAR:.1f} bar (port relief static at that flow {p_static / BAR:.1f} bar), min p_A "
        f"{X[:, m.X_P_SWING_A].min() / BAR:.2f} bar, speed after 1 s {X[-1, m.X_SWING_OMEGA]:.4f} rad/s"
    )
    assert rv.cracking_pressure_Pa < pB.max() <= (relief["p_crack_bar"] + relief["override_bar"]) * BAR
    assert abs(X[-1, m.X_SWING_OMEGA]) < 0.05 * abs(omega_load)  # braked by the relief


def _energy(mc, x_start, x_end):
    """Energy account [J] of a run: (pump hydraulic energy in, sum of the sinks and stored energies, terms)."""
    m = mc.mod
    net = load_netlist("excavator")
    acc = dict(zip(m.ACC_NAMES, mc.acc))
    terms = {}
    # hydraulic sinks: main and port reliefs, LS bleed, valve sections (metering + compensator + LS signal), the
    # pump control (FC, PC spools: their metering and their chambers' work; the swash actuator's chamber work)
    hydraulic = ("relief_valve", "port_relief", "fixed_orifice", "valve_section", "compensator_spool")
    for inst in net["instances"]:
        if inst["type"] in hydraulic:
            name = inst["name"]
            terms[name] = acc[f"{name}.W_abs_J"] + acc.get(f"{name}.W_disp_J", 0.0)
    terms["swash actuator"] = acc["pump.W_disp_J"]
    for inst in net["instances"]:
        n = inst["name"]
        if inst["type"] == "cylinder":
            ps = instance_params(net, n)
            X, V = getattr(m, f"X_{n.upper()}_X"), getattr(m, f"X_{n.upper()}_V")
            weight = ps.gravity_factor_1 * ps.mass_kg * 9.80665
            d_kin = 0.5 * ps.mass_kg * (x_end[V] ** 2 - x_start[V] ** 2)
            d_pot = -weight * (x_end[X] - x_start[X])
            terms[n] = (
                acc[f"{n}.W_friction_J"]
                + acc[f"{n}.W_stop_J"]
                + acc[f"{n}.W_leak_J"]
                - acc[f"{n}.W_external_J"]
                + d_kin
                + d_pot
            )
        elif inst["type"] == "hydraulic_motor":
            ps = instance_params(net, n)
            W = getattr(m, f"X_{n.upper()}_OMEGA")
            d_kin = 0.5 * ps.inertia_at_load_kg_m2 * (x_end[W] ** 2 - x_start[W] ** 2)
            terms[n] = acc[f"{n}.W_motor_loss_J"] + acc[f"{n}.W_load_friction_J"] - acc[f"{n}.W_external_J"] + d_kin
    terms["compression"] = acc["W_compression_J"]
    return -acc["pump.W_abs_J"], sum(terms.values()), terms


def test_energy_account_closes(settled):
    """Pump hydraulic energy in (p_D Q) = relief + LS bleed + section (metering, compensator) + pump control losses
    + cylinder friction, stop contact and leakage - external work + potential + kinetic energy + motor losses and
    the swing's kinetic energy + compression. Every loss is the trapezoidal integral of its power over the steps;
    the kinetic and potential energies are state differences, so the residual is the integrator's error on the
    mechanical energies (the hydraulic terms close identically: each node's p S is a term). Its bound: it falls
    with the step (second order: by 4 at half the step) and is below 1e-3 of the energy in at the default step."""
    mc, w0 = settled
    m = mc.mod
    seq = [
        (0.3, {"boom_valve.spool_1": 0.8, "bucket_valve.spool_1": -0.6, "arm.force_N": -2.0e4}),
        (0.3, {"arm_valve.spool_1": 0.7, "swing_valve.spool_1": 0.6}),
        (0.2, {"boom_valve.spool_1": 0.0, "swing_valve.spool_1": 0.0}),
    ]
    res = {}
    for dt in (DT, DT / 2):
        _reset(mc, w0)
        x0 = mc.x.copy()
        run_levers(mc, seq, OMEGA, dt, 10**6)
        assert mc.acc[m.ACC_STATUS] == 0.0
        e_in, e_out, terms = _energy(mc, x0, mc.x.copy())
        res[dt] = (e_in - e_out, e_in)
        rounded = {k: round(v, 1) for k, v in terms.items()}
        print(f"dt {dt:g}: in {e_in:.1f} J, residual {e_in - e_out:.4g} J;", rounded)
    r, e_in = res[DT]
    assert abs(r) < 1e-3 * e_in
    assert abs(res[DT / 2][0]) < 0.35 * abs(r)


def test_lift_speed_at_a_steady_lever_against_the_closed_form(settled):
    """Boom lifted at a steady full lever: the two boom cylinders' speed v equals the feed flow of the
    pre-compensated section less its LS signal flow and the leakage, over 2 A_A, the flow from the section's
    steady law in closed form at the measured supply and cap pressures: orifice q = K a dp (dp^2 + dp_tr^2)^(-1/4)
    of the metering edge a_m and the compensator a_c = A_C xi in series (a_eq = a_m a_c / sqrt(a_m^2 + a_c^2)),
    with xi at its steady opening 1 - (dp_m - dp_c)/band, dp_m = dp a_c^2/(a_m^2 + a_c^2)
    (docs/theory/hydraulics_components.md)."""
    mc, w0 = settled
    m = mc.mod
    _reset(mc, w0)
    lever = 1.0
    # the boom (2 x 17.5 t on the oil spring of its chambers, under the pump's LS control) swings about its speed
    # with little damping; after 8 s the swing is a fraction of a per cent
    t, X = run_levers(mc, [(8.0, {"boom_valve.spool_1": lever})], OMEGA, DT, 40)
    assert mc.acc[m.ACC_STATUS] == 0.0
    x = mc.x.copy()
    tail = X[t > t[-1] - 0.5, m.X_BOOM1_V]
    swing = (tail.max() - tail.min()) / np.mean(tail)
    net = load_netlist("excavator")
    vs = instance_params(net, "boom_valve")
    cy = instance_params(net, "boom1")
    p, _ = mc.circuit.kernel_args()
    from mobilecosim.hydraulics import kernel as K

    Kor, tr = p[K.P_K_OR], p[K.P_DP_TR]
    dp = x[m.X_P_D] - x[m.X_P_BOOM_A]
    a_m = vs.area_PA_m2 * (lever - vs.overlap_1) / (1.0 - vs.overlap_1)

    def dp_m(xi):
        a_c = vs.compensator_area_m2 * xi
        return dp * a_c**2 / (a_m**2 + a_c**2)

    xi = brentq(lambda z: z - (1.0 - (dp_m(z) - vs.compensator_setting_Pa) / vs.compensator_band_Pa), 1e-6, 1.0)
    a_c = vs.compensator_area_m2 * xi
    a_eq = a_m * a_c / math.sqrt(a_m**2 + a_c**2)
    q = Kor * a_eq * dp * (dp**2 + tr**2) ** -0.25
    leak = 2 * cy.leak_internal_m3_s_Pa * (x[m.X_P_BOOM_A] - x[m.X_P_BOOM_B])
    # the fed port also feeds the LS line through the section's LS drilling (its shuttle fully open above
    # ls_check_Pa), which bleeds to tank
    dp_ls = x[m.X_P_BOOM_A] - x[m.X_P_LS]
    assert dp_ls > vs.ls_check_Pa
    q_ls = Kor * vs.ls_area_m2 * dp_ls * (dp_ls**2 + tr**2) ** -0.25
    v_closed = (q - q_ls - leak) / (2 * cy.area_A_m2)
    v = x[m.X_BOOM1_V]
    print(f"boom: v {v:.6f} m/s, closed form {v_closed:.6f} m/s, dp {dp / BAR:.2f} bar, dp_m {dp_m(xi) / BAR:.2f} bar")
    print(f"relative swing of v over the last 0.5 s: {swing:.2e}")
    assert swing < 1e-2
    # the tolerance: the remaining swing of the speed (the transient, not the steady algebra, sets it)
    assert x[m.X_BOOM_VALVE_XI] == pytest.approx(xi, rel=swing)
    assert v == pytest.approx(v_closed, rel=swing)


def test_public_api_runs_lever_segments_and_refuses_bad_input():
    import mobilecosim as mc
    from mobilecosim.errors import InputError

    run = mc.run_netlist("excavator", [(0.3, {"boom_valve.spool_1": 1.0}), (0.1, {"boom_valve.spool_1": 0.0})])
    assert run.status == 0 and run.fail_state is None
    x = run.states["boom1_x_m"]
    assert x[-1] > x[0] + 0.005  # the boom rose (about 0.046 m/s at full lever, after the pump's response)
    assert run.energies_J["relief.W_abs_J"] >= 0.0 and run.t_s[-1] == pytest.approx(0.4)
    for kw, msg in (
        ({"segments": [(0.1, {"boom_valve.spool_1": 1.5})]}, r"segments\[0\] boom_valve.spool_1 = 1.5; allowed -1..1"),
        ({"segments": [(0.1, {"stick.spool_1": 0.5})]}, r"segments\[0\] input 'stick.spool_1' unknown; inputs: "),
        ({"segments": [], "speed_rpm": 9000.0}, r"speed_rpm = 9000.0; allowed "),
        ({"segments": [(-1.0, {})]}, r"segments\[0\] duration_s = -1.0; allowed "),
    ):
        with pytest.raises(InputError, match=msg):
            mc.run_netlist("excavator", **kw)
    with pytest.raises(InputError, match="netlist 'ls_default' has no generated module; generated: excavator"):
        mc.run_netlist("ls_default", [])
