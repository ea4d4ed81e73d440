"""The engine, circuit, governor and shaft FMUs connected in libcosim (the Open Simulation Platform's master) against
the native coupled run (benchmarks/fmi.py runs the full load step and reports the figures).

libcosim exchanges all values at the start of each 2 ms step (Jacobi): every coupling lags one step behind the
native master. Speed, pump torque and delivery pressure are then the native ones to a few 1e-4; with torque
coupling the shaft turns the torque of the engine's previous step through the angle of the current one, which with
the firing pulsation gives the shaft about 1 % more work than the engine delivered, and the run less fuel by about
as much; with cumulative-work coupling that error is gone and fuel agrees to an injection's worth."""

from __future__ import annotations

import pytest

from mobilecosim.fmi import crosscheck as X


@pytest.fixture(scope="module")
def runs(system, fmus, short_scenario, short_native):
    set4 = {k: fmus[k] for k in ("engine", "circuit", "governor", "shaft")}
    torque = X.libcosim_run(system, short_scenario, set4)
    work = X.libcosim_run(system, short_scenario, set4, work_coupling=True)
    return X.native_figures(short_native), torque, work


# a one-step lag shifts each transient by about one step h: a mean over the run changes by at most
# sum(|jump|) h / duration; the 2 s scenario's two steps move the pump torque by ~110 and ~70 N m around a mean of
# ~120 N m: (110 + 70) * 0.002 / 2 / 120 = 0.15 %
LAG_BOUND_PCT = 0.2


def test_libcosim_reproduces_speed_torque_and_pressure(runs):
    nat, torque, work = runs
    for run in (torque, work):
        d = X.compare(nat, X.libcosim_figures(run))
        for k in ("mean_speed_rpm_diff_pct", "mean_pump_torque_Nm_diff_pct", "mean_p_delivery_bar_diff_pct"):
            assert abs(d[k]) < LAG_BOUND_PCT, (k, d)


def test_torque_coupling_error_is_the_exchange_lag_and_work_coupling_removes_it(runs, short_native):
    nat, torque, work = runs
    one_injection_pct = 100.0 / (nat["mean_speed_rpm"] / 120.0 * 4 * float(short_native.time_s[-1] + 0.002))
    err = X.coupling_power_error_pct(torque)
    d_fuel_torque = X.compare(nat, X.libcosim_figures(torque))["fuel_g_diff_pct"]
    d_fuel_work = X.compare(nat, X.libcosim_figures(work))["fuel_g_diff_pct"]
    assert 0.5 < err < 2.0  # the shaft got that much more work than the engine delivered
    assert d_fuel_torque < -0.4  # ... and the engine burned less fuel for it
    assert abs(d_fuel_work) < 2.0 * one_injection_pct
