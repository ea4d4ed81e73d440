"""The data sheet as data: the full-load curve through every given point, which values are data and which assumed,
consistency checks, and the size rules that build an engine set from a data sheet alone."""

import numpy as np
import pytest

from mobilecosim.engine import Engine
from mobilecosim.engine.datasheet import DataSheet, load_datasheet
from mobilecosim.engine.scaling import engine_params_from_datasheet
from mobilecosim.errors import ParameterError

BASE = dict(
    n_cylinders_1=6,
    bore_mm=100.0,
    stroke_mm=120.0,
    compression_ratio_1=17.5,
    rated_power_kW=75.0,
    rated_speed_rpm=2300.0,
    max_torque_Nm=370.0,
    max_torque_speed_rpm=1500.0,
    bsfc_rated_g_kWh=235.0,
    soi_rated_deg_btdc=14.0,
    full_load_speed_min_rpm=1100.0,
    full_load_speed_max_rpm=2500.0,
)


def test_two_points_give_the_parabola_with_its_vertex_at_max_torque():
    ds = load_datasheet("yanmar_4tnv98")
    c = ds.full_load_curve()
    assert c.shape == "parabola"
    t_r = 46.3e3 / (2200 * np.pi / 30)
    k = (228.0 - t_r) / 800.0**2  # closed form through (1400, 228) and (2200, 201.0)
    n = np.arange(1000.0, 2401.0, 50.0)
    np.testing.assert_allclose(c.torque_Nm(n), 228.0 - k * (n - 1400.0) ** 2, rtol=1e-12)
    assert c.is_data(1400.0) and c.is_data(2200.0) and not c.is_data(1800.0)
    assert "assumed" in c.describe()


def test_more_points_give_a_shape_preserving_curve_through_all_of_them():
    pts = [[1100.0, 340.0], [1900.0, 355.0]]
    ds = DataSheet.from_values({**BASE, "full_load_points_rpm_Nm": pts})
    c = ds.full_load_curve()
    assert c.shape == "pchip" and len(c.points) == 4
    for n, t in c.points:  # through every data point exactly
        assert c.torque_Nm(n) == pytest.approx(t, rel=1e-12)
    n = np.linspace(1100.0, 2300.0, 241)
    t = c.torque_Nm(n)
    assert t.max() <= 370.0 + 1e-9 and n[np.argmax(t)] == pytest.approx(1500.0, abs=5.0)  # no overshoot
    up, down = n <= 1500.0, n >= 1500.0
    assert np.all(np.diff(t[up]) >= -1e-9) and np.all(np.diff(t[down]) <= 1e-9)  # monotone pieces
    assert c.torque_Nm(2400.0) < c.torque_Nm(2300.0)  # continued with the end slope beyond the data
    assert ds.table_speeds_rpm(300.0) == [1100.0, 1400.0, 1500.0, 1700.0, 1900.0, 2000.0, 2300.0, 2500.0]


def test_rated_fuel_from_bsfc_and_power():
    ds = load_datasheet("yanmar_4tnv98")
    # 240 g/kWh x 46.3 kW = 11.112 kg/h over 4 cylinders x 2200/120 cycles per second
    assert ds.rated_fuel_mg_per_cycle() == pytest.approx(11.112 / 3600 / (4 * 2200 / 120) * 1e6, rel=1e-12)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"rated_power_kW": 100.0}, "must be below 'max_torque_Nm'"),
        ({"max_torque_speed_rpm": 2400.0}, "must be below 'rated_speed_rpm'"),
        ({"full_load_points_rpm_Nm": [[900.0, 300.0]]}, "outside the full-load speed range"),
        ({"full_load_points_rpm_Nm": [[1800.0, 400.0]]}, "exceeds 'max_torque_Nm'"),
        ({"displacement_cm3": 4000.0}, "does not match bore, stroke and cylinders (5655 cm3)"),
        ({"full_load_points_rpm_Nm": [[1500.0, 300.0]]}, "two full-load torques at 1500 r/min"),
    ],
)
def test_inconsistent_data_sheets_are_refused(change, message):
    with pytest.raises(ParameterError, match=message.replace("(", r"\(").replace(")", r"\)")):
        DataSheet.from_values({**BASE, **change})


def test_size_rules_reproduce_the_papers_hand_set_values():
    """The size rules applied to the paper's data sheet give the values the paper's engine set was given by hand
    (its sources state the same ratios) within their rounding: 6 % for the air-filter area (set as 'about 2 kPa'),
    3 % for the valve lifts (set as 'L/D about 0.25'), 1 % for the others."""
    derived = engine_params_from_datasheet(load_datasheet("yanmar_4tnv98"))
    shipped = Engine.from_set("yanmar_4tnv98").params
    tol = {"air_filter_area_m2": 0.06, "intake_valve_max_lift_m": 0.03, "exhaust_valve_max_lift_m": 0.03}
    for k in (
        "conrod_m",
        "intake_valve_diameter_m",
        "exhaust_valve_diameter_m",
        "intake_valve_max_lift_m",
        "exhaust_valve_max_lift_m",
        "intake_manifold_volume_m3",
        "exhaust_manifold_volume_m3",
        "air_filter_area_m2",
        "exhaust_restriction_area_m2",
        "exhaust_manifold_ua_W_K",
        "speed_min_rpm",
        "speed_max_rpm",
    ):
        assert getattr(derived, k) == pytest.approx(getattr(shipped, k), rel=tol.get(k, 0.01)), k
    assert derived.sources["conrod_m"].startswith("size rule")
    assert derived.table_speed_rpm == shipped.table_speed_rpm


def test_engine_from_data_sheet_scales_with_size():
    small = engine_params_from_datasheet(load_datasheet("perkins_ad3152"))
    big = engine_params_from_datasheet(DataSheet.from_values(BASE, name="six"))
    assert small.n_cylinders_1 == 3 and big.n_cylinders_1 == 6
    # intake restriction sized for the same depression at the rated air flow: area ~ displacement x rated speed
    ratio = (5.655e-3 * 2300) / (2.501e-3 * 2000)
    assert big.air_filter_area_m2 / small.air_filter_area_m2 == pytest.approx(ratio, rel=0.01)
    assert big.intake_valve_diameter_m / small.intake_valve_diameter_m == pytest.approx(100.0 / 91.44, rel=1e-9)
