"""Steady operating points of the LS pump + circuit over the study grid, the pressure compensator, input
validation, and the CLI."""

import json

import pytest
from typer.testing import CliRunner

from mobilecosim.cli import app
from mobilecosim.errors import InputError
from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

GRID_P = (5.0, 50.0, 120.0, 250.0)
GRID_Q = (15.0, 60.0, 120.0, 180.0)
GRID_N = (1200.0, 1700.0, 2200.0)


@pytest.fixture(scope="module")
def circ():
    return Circuit.from_sets()


def test_study_grid_margin_flow_and_eq5(circ):
    n_unsat = 0
    for p in GRID_P:
        for q in GRID_Q:
            for n in GRID_N:
                pt = circ.steady_state(p, q, n)
                q_max = circ.max_flow_l_min(n, p)  # full displacement at p_LS + margin
                if q > q_max + 0.5:
                    assert pt.saturated
                if q < q_max - 0.5:
                    assert not pt.saturated
                if pt.saturated:
                    assert pt.flow_l_min < q and pt.margin_bar < 15.0
                    continue
                n_unsat += 1
                assert abs(pt.margin_bar - 15.0) <= 0.5, (p, q, n, pt.margin_bar)
                assert abs(pt.flow_l_min - q) <= 0.01 * q, (p, q, n, pt.flow_l_min)
                # (torque and flow against the loss model written out: tests/validation/test_pump_loss_model.py)
                assert pt.shaft_power_kW == pytest.approx(pt.torque_Nm * n * RPM_RAD_S / 1e3, rel=1e-9)
                assert pt.hydraulic_power_load_kW == pytest.approx(
                    p * BAR_PA * pt.flow_l_min * L_MIN_M3_S / 1e3, rel=1e-6
                )
    assert n_unsat >= 34


def test_saturation_flag_and_max_flow(circ):
    assert circ.max_flow_l_min(2200, 5) > 180.0  # the paper's 180 l/min is reachable at 2200 r/min
    pt = circ.steady_state(50, 150, 1200)
    assert pt.saturated and pt.flow_l_min < 150 and pt.swash_fraction >= 1.0
    assert pt.flow_l_min == pytest.approx(pt.max_flow_l_min, rel=0.01)
    assert not circ.steady_state(50, 90, 1200).saturated


@pytest.mark.parametrize("p, q, n", [(5, 15, 1200), (50, 90, 1500), (250, 180, 2200), (200, 40, 2000)])
def test_algebraic_steady_equals_run_to_steady(circ, p, q, n):
    a = circ.steady_state(p, q, n, method="algebraic")
    r = circ.steady_state(p, q, n, method="run")
    for k in ("p_delivery_bar", "margin_bar", "flow_l_min", "torque_Nm"):
        assert getattr(r, k) == pytest.approx(getattr(a, k), rel=2e-4, abs=2e-3), k
    assert r.swash_fraction == pytest.approx(a.swash_fraction, abs=1e-4)


@pytest.mark.parametrize("speed_rpm", [1200.0, 1800.0, 2300.0])
def test_pressure_compensator_caps_delivery(circ, speed_rpm):
    # load volume behind a restriction with a back pressure above the setting: the valve's check closes,
    # the PC destrokes the pump and holds the delivery pressure at its setting
    w = speed_rpm * RPM_RAD_S
    x, u = circ.initial_state(200e5, 60 * L_MIN_M3_S, w, load_mode="volume")
    u2 = u.copy()
    u2[K.U_P_LOAD] = 320e5
    dt = circ.dt_default_s
    circ.advance(x, w, u2, dt, int(round(1.0 / dt)))
    p_hist = []
    for _ in range(20):
        circ.advance(x, w, u2, dt, int(round(0.005 / dt)))
        p_hist.append(x[K.X_PD])
    setting = circ.circuit.pc_setting_Pa
    assert max(p_hist) - min(p_hist) < 0.5e5  # settled
    assert abs(x[K.X_PD] - setting) < 0.01 * setting  # within 1 % of 280 bar
    assert x[K.X_PL] > x[K.X_PD]  # load above the cap: check valve closed
    aux = circ.outputs(x, w, u2)
    assert aux[K.AUX_Q_VALVE] == 0.0 and aux[K.AUX_XD] < 0.1


@pytest.mark.parametrize(
    "p, q, n, match",
    [
        (-5, 50, 1500, "p_ls_bar=-5"),
        (50, 400, 1500, "flow_l_min=400"),
        (50, 50, 3000, "speed_rpm=3000"),
        (50, 0, 1500, "flow_l_min=0"),
    ],
)
def test_bad_points_rejected(circ, p, q, n, match):
    with pytest.raises(InputError, match=match):
        circ.steady_state(p, q, n)


def test_study_grid_validation(circ):
    """The circuit's own limits (tests/unit/test_underspeed_relative.py checks them on the second machine)."""
    circ.validate_study_point(5, 15, 1200)
    with pytest.raises(InputError, match="p_ls_bar=270"):
        circ.validate_study_point(270, 15, 1200)  # above pc_setting - margin = 265 bar
    with pytest.raises(InputError, match="speed_rpm=800"):
        circ.validate_study_point(50, 15, 800)  # below the pump map's 850 r/min


def test_cli_pump_steady_json():
    res = CliRunner().invoke(app, ["pump", "steady", "--p-ls", "50", "--flow", "90", "--speed", "1500", "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    for k in (
        "p_delivery_bar",
        "margin_bar",
        "swash_fraction",
        "flow_l_min",
        "torque_Nm",
        "eta_v",
        "eta_hm",
        "shaft_power_kW",
        "hydraulic_power_load_kW",
        "valve_loss_kW",
        "saturated",
    ):
        assert k in d
    assert d["margin_bar"] == pytest.approx(15.0, abs=0.5) and d["saturated"] is False


@pytest.mark.parametrize(
    "args, match",
    [
        # named by the option the user typed, in its unit
        (["--p-ls", "-1", "--flow", "90", "--speed", "1500"], "--p-ls=-1 bar is out of range"),
        (["--p-ls", "50", "--flow", "500", "--speed", "1500"], "--flow=500 l/min is out of range"),
    ],
)
def test_cli_bad_input_one_line_exit_2(args, match):
    res = CliRunner().invoke(app, ["pump", "steady", *args, "--json"])
    assert res.exit_code == 2
    assert match in res.output and "Traceback" not in res.output


def test_cli_fit_losses_malformed_csv(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text("p_bar,speed_rpm\n1,2\n")
    res = CliRunner().invoke(app, ["pump", "fit-losses", "--csv", str(f)])
    assert res.exit_code == 2 and "missing column" in res.output


def test_cli_step_test_divergence_names_time_and_state():
    # explicit Euler far above its stability limit: a clear error with time and state, exit 2, no NaN output
    res = CliRunner().invoke(
        app, ["hydraulics", "step-test", "--solver", "euler", "--dt", "1e-4", "--t-end", "0.1", "--json"]
    )
    assert res.exit_code == 2
    assert "diverged at t=" in res.output and "state:" in res.output and "NaN" not in res.output


def test_cli_step_test_bad_dt():
    res = CliRunner().invoke(app, ["hydraulics", "step-test", "--dt", "3e-3"])
    assert res.exit_code == 2 and "does not divide" in res.output


def test_grid_check_and_cli_check_agree_with_acceptance(circ):
    from mobilecosim.hydraulics.circuit import study_grid_check

    d = study_grid_check(circ, p_ls_bar=(5.0, 250.0), flow_l_min=(15.0, 180.0), speed_rpm=(1200.0, 2200.0))
    assert d["points_unsaturated"] + d["points_saturated"] == 8 and d["points_saturated"] >= 2
    assert d["max_margin_deviation_bar"] < 0.5 and d["max_flow_deviation_pct"] < 1.0
    assert d["max_eq5_torque_deviation_pct"] < 1e-9  # the kernel's torque is the loss model's
