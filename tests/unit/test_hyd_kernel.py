"""Circuit kernel: exact Jacobian vs finite differences (also in contact and at the check valve), structured
solve vs a dense solve, divergence reporting (status code, never NaN out)."""

import mpmath
import numpy as np
import pytest

from mobilecosim.errors import SimulationError
from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.units import L_MIN_M3_S, RPM_RAD_S

mpmath.mp.dps = 40  # exact reference solves of the 11 x 11 systems

SCALES = np.array([20.0, 20.0, 20.0, 20.0, 1e-7, 1e-4, 1e-9, 1e-6, 1e-9, 1e-6, 20.0])  # FD perturbation per state


@pytest.fixture(scope="module")
def circ():
    return Circuit.from_sets()


def _states(circ):
    w = 1500 * RPM_RAD_S
    out = []
    for mode in ("boundary", "volume"):
        x, u = circ.initial_state(100e5, 100 * L_MIN_M3_S, w, load_mode=mode)
        out.append((x, u))
        y = x.copy()  # off-equilibrium: FC past underlap, swash moving, PC metering (both its edges open)
        y[K.X_XFC] = 2e-5
        y[K.X_VFC] = 0.05
        y[K.X_OMEGA] = -3.0
        y[K.X_XPC] = circ.circuit.pc_centre_m + 1e-4
        y[K.X_PACT] = 60e5
        y[K.X_PM] = 40e5
        y[K.X_PL] = x[K.X_PL] - 2e5
        out.append((y, u))
        z = x.copy()  # in contact: FC beyond its stop, swash beyond max stop, check valve in its ramp
        z[K.X_XFC] = -circ.circuit.fc_stroke_m - 1e-5
        z[K.X_VFC] = -0.1
        z[K.X_ALPHA] = circ.pump.alpha_max_rad + 1e-3
        z[K.X_PL] = z[K.X_PD] - 0.5 * circ.circuit.check_crack_dp_Pa
        out.append((z, u))
        r = x.copy()  # the main relief valve open: 10 bar above its setting (netlist parameter block)
        r[K.X_PD] = circ.kernel_args()[0][K.P_NET0 + K.NET_PARAM_NAMES.index("relief.p_crack_bar")] + 10e5
        out.append((r, u))
    return out


def test_jacobian_matches_central_differences(circ):
    p, tab = circ.kernel_args()
    w = 1500 * RPM_RAD_S
    for x, u in _states(circ):
        J = np.zeros((K.N_X, K.N_X))
        K.jac_only(x, p, tab, w, u, J)
        for j in range(K.N_X):
            h = SCALES[j]
            fp = np.empty(K.N_X)
            fm = np.empty(K.N_X)
            xp = x.copy()
            xp[j] += h
            xm = x.copy()
            xm[j] -= h
            K.rhs_only(xp, p, tab, w, u, fp)
            K.rhs_only(xm, p, tab, w, u, fm)
            fd = (fp - fm) / (2 * h)
            scale = np.maximum(np.abs(fd), np.abs(J[:, j])) + 1e-12
            rel = np.abs(J[:, j] - fd) / scale
            big = np.abs(fd) > 1e-6 * np.max(np.abs(fd) + 1e-30)
            assert np.all(rel[big] < 2e-4), (j, K.STATE_NAMES[j], J[:, j], fd)


def test_structured_solve_equals_dense_solve(circ):
    p, tab = circ.kernel_args()
    w = 1800 * RPM_RAD_S
    rng = np.random.default_rng(3)
    for x, u in _states(circ):
        J = np.zeros((K.N_X, K.N_X))
        K.jac_only(x, p, tab, w, u, J)
        # the structure the solver relies on: mechanical rows touch only pressures and their own pair
        for a, _ in K.MECH_PAIRS:
            for b, _ in K.MECH_PAIRS:
                if a != b:
                    assert np.all(J[a : a + 2, b : b + 2] == 0.0)
        for g in (1e-6, 5e-5, 1e-3):
            r = rng.normal(size=K.N_X)
            A = np.eye(K.N_X) - g * J
            # reference: the exact solution (40 significant digits). The matrix is badly scaled (Pa against rad and
            # m), so a float64 LU with partial pivoting (np.linalg.solve) itself errs up to ~1e-11 of max|x| here;
            # the structured elimination must be accurate to a few ulp of max|x|: n * eps (forward-error bound of
            # Gaussian elimination, order n eps for these matrices; measured <= 4e-16)
            ref = np.array([float(v) for v in mpmath.lu_solve(mpmath.matrix(A.tolist()), mpmath.matrix(r.tolist()))])
            got = r.copy()
            assert K.solve_structured(J.copy(), g, got)
            assert np.max(np.abs(got - ref)) <= K.N_X * np.finfo(float).eps * np.max(np.abs(ref))


def test_declared_pattern_is_the_kernels(circ):
    # every entry of the generated pattern (topology.JAC_PATTERN) is non-zero in one of the test states, and the
    # kernel writes nothing outside it: the pattern is the kernel's, the generated solve fits both
    p, tab = circ.kernel_args()
    w = 1500 * RPM_RAD_S
    seen = np.zeros((K.N_X, K.N_X), dtype=bool)
    for x, u in _states(circ):
        J = np.zeros((K.N_X, K.N_X))
        K.jac_only(x, p, tab, w, u, J)
        assert not np.any((J != 0.0) & ~K.JAC_MASK), np.argwhere((J != 0.0) & ~K.JAC_MASK)
        seen |= J != 0.0
    assert np.array_equal(seen, K.JAC_MASK), np.argwhere(seen != K.JAC_MASK)


def test_nonfinite_state_gives_status_not_nan(circ):
    p, tab = circ.kernel_args()
    x, u = circ.initial_state(50e5, 60 * L_MIN_M3_S, 1500 * RPM_RAD_S)
    x[K.X_PACT] = np.nan
    acc = np.zeros(K.N_ACC)
    T = K.circuit_advance(x, p, tab, 1500 * RPM_RAD_S, u, 5e-5, 10, acc)
    assert acc[K.ACC_STATUS] == K.STATUS_NONFINITE and acc[K.ACC_FAIL_INDEX] == K.X_PACT and T == 0.0


def test_diverging_explicit_euler_raises_naming_time_and_state(circ):
    c = circ.with_method("euler")
    x, u = c.initial_state(50e5, 60 * L_MIN_M3_S, 1500 * RPM_RAD_S)
    u2 = u.copy()
    u2[K.U_VALVE_AREA] *= 0.5
    with pytest.raises(SimulationError, match=r"diverged at t=[0-9.e-]+ s .*(p_D|p_L|p_LS|p_act|alpha|x_fc|x_pc)"):
        c.advance(x, 1500 * RPM_RAD_S, u2, 1e-3, 2000)


def test_steady_start_stays_put_and_energy_balances(circ):
    w = 2000 * RPM_RAD_S
    x, u = circ.initial_state(120e5, 80 * L_MIN_M3_S, w)
    x0 = x.copy()
    acc = circ.new_acc()
    T = circ.advance(x, w, u, circ.dt_default_s, 2000, acc)
    assert np.max(np.abs(x[:4] - x0[:4])) < 1.0  # Pa
    tt = 2000 * circ.dt_default_s
    aux = circ.outputs(x0, w, u)
    assert T == pytest.approx(aux[K.AUX_TORQUE], rel=1e-9)
    # energy: shaft = hydraulic + pump losses; hydraulic = load + valve + pilot (steady: no storage)
    assert acc[K.ACC_W_SHAFT] == pytest.approx(T * w * tt, rel=1e-9)
    assert acc[K.ACC_W_SHAFT] == pytest.approx(acc[K.ACC_W_HYD] + acc[K.ACC_W_PUMP_LOSS], rel=1e-12)
    assert acc[K.ACC_W_HYD] == pytest.approx(acc[K.ACC_W_LOAD] + acc[K.ACC_W_VALVE] + acc[K.ACC_W_PILOT], rel=1e-6)
    assert acc[K.ACC_V_PUMP] == pytest.approx(acc[K.ACC_V_VALVE] + aux[K.AUX_Q_PILOT] * tt, rel=1e-6)
    assert acc[K.ACC_STEPS] == 2000 and acc[K.ACC_STATUS] == K.STATUS_OK


def test_callable_from_another_njit_function(circ):
    from numba import njit

    @njit
    def master(x, p, tab, w, u, acc):
        s = 0.0
        for _ in range(5):
            s += K.circuit_advance(x, p, tab, w, u, 5e-5, 20, acc)
        return s / 5

    p, tab = circ.kernel_args()
    w = 1500 * RPM_RAD_S
    x, u = circ.initial_state(80e5, 50 * L_MIN_M3_S, w)
    acc = np.zeros(K.N_ACC)
    T = master(x, p, tab, w, u, acc)
    assert T == pytest.approx(circ.outputs(x, w, u)[K.AUX_TORQUE], rel=1e-6) and acc[K.ACC_STEPS] == 100


def test_pc_cuts_the_fc_off_the_actuator(circ):
    # series (DFR-type) compensators: past its metering position the PC's return edge is closed, so the actuator
    # sees neither the FC spool nor the FC output pressure; at rest the actuator is connected to the FC output
    p, tab = circ.kernel_args()
    w = 2000 * RPM_RAD_S
    x, u = circ.initial_state(100e5, 60 * L_MIN_M3_S, w)
    c = circ.circuit
    shifted = x.copy()
    shifted[K.X_XPC] = c.pc_centre_m + c.pc_underlap_m + 1e-5
    shifted[K.X_PM] = x[K.X_PACT] - 20e5
    J = np.zeros((K.N_X, K.N_X))
    K.jac_only(shifted, p, tab, w, u, J)
    assert J[K.X_PACT, K.X_PM] == 0.0 and J[K.X_PACT, K.X_XFC] == 0.0 and J[K.X_PACT, K.X_PD] > 0.0
    f1, f2 = np.empty(K.N_X), np.empty(K.N_X)
    K.rhs_only(shifted, p, tab, w, u, f1)
    other = shifted.copy()
    other[K.X_XFC] = -c.fc_stroke_m  # FC to its other side, its output pressure elsewhere
    other[K.X_PM] = 0.0
    K.rhs_only(other, p, tab, w, u, f2)
    assert f2[K.X_PACT] == f1[K.X_PACT]
    # at rest: the actuator follows the FC output (through the open return edge), the FC output the FC spool
    K.jac_only(x, p, tab, w, u, J)
    assert J[K.X_PACT, K.X_PM] > 0.0 and J[K.X_PM, K.X_XFC] != 0.0


def _with(circ, **changes):
    return circ.with_solver(circ.solver.replace(**changes))


def test_restep_is_the_same_step_in_sub_steps(circ):
    """A step redone in sub-steps (kernel: switch_mode or the Richardson estimate above restep_tolerance_Pa) ends
    where n_sub plain steps of h/n_sub from the same state end: with a tolerance of 1e-12 Pa every step of the load
    step transient is redone, so the states agree to the last bit with the sub-steps run without re-steps."""
    n_sub = round(circ.solver.switch_substeps_1)
    assert n_sub > 1  # the shipped set redoes steps (docs/theory/hydraulics.md)
    w = 1500 * RPM_RAD_S
    x0, u = circ.initial_state(100e5, 100 * L_MIN_M3_S, w, load_mode="volume")
    u = u.copy()
    u[K.U_P_LOAD] += 80e5
    h = 2e-4
    every = _with(circ, restep_tolerance_Pa=1e-12)
    plain = _with(circ, switch_substeps_1=1)
    xa, xb = x0.copy(), x0.copy()
    acc_a, acc_b = np.zeros(K.N_ACC), np.zeros(K.N_ACC)
    K.circuit_advance(xa, *every.kernel_args(), w, u, h, 50, acc_a)
    K.circuit_advance(xb, *plain.kernel_args(), w, u, h / n_sub, 50 * n_sub, acc_b)
    assert acc_a[K.ACC_STATUS] == acc_b[K.ACC_STATUS] == K.STATUS_OK
    assert np.array_equal(xa, xb)
    # with the shipped tolerance not every step is redone (the re-steps are a choice, not the step size)
    xc = x0.copy()
    K.circuit_advance(xc, *circ.kernel_args(), w, u, h, 50, np.zeros(K.N_ACC))
    assert not np.array_equal(xc, xa)
