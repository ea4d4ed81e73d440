"""Measured engine maps as data (docs/measured_maps.md): the two shipped public maps load with their figures, SI
inside, cells above the full-load curve are not data, and every malformed file gives one line naming the file,
the line or column, the value and what is allowed."""

import numpy as np
import pytest

from mobilecosim.engine.measured_map import (
    available_measured_maps,
    load_measured_map,
    parse_measured_map,
)
from mobilecosim.errors import InputError
from mobilecosim.units import RPM_RAD_S

HEAD = """# kind: measured_engine_map
# source: made-up test map
# displacement_l: 2.0
# full_load: {speed_rpm: [1000, 2000], torque_Nm: [100, 120]}
"""
GOOD = HEAD + "speed_rpm,torque_Nm,bsfc_g_kWh\n1000,50,260\n1000,100,240\n2000,60,250\n2000,110,235\n"


def test_shipped_maps_load_with_their_figures():
    assert {"advisor_fc_ci37", "advisor_fc_ci119"} <= set(available_measured_maps())
    m = load_measured_map("advisor_fc_ci37")
    # 8 speeds x 6 BMEP levels; ADVISOR marks 4 padded cells above full load (1500, 2000, 4500, 5000 r/min at 700 kPa)
    assert m.inside.size == 48 and int(m.inside.sum()) == 44
    assert list(m.speeds_rpm()) == [1500.0 + 500.0 * i for i in range(8)]
    # 600 kPa at 5000 r/min: torque = BMEP V_d / (4 pi) with ADVISOR's 1.47 l, BSFC 295 g/kWh (the file's cell)
    (k,) = [i for i in m.at_speed(5000.0) if abs(m.bmep_Pa[i] - 600e3) < 1.0]
    assert m.torque_Nm[k] == pytest.approx(600e3 * 1.47e-3 / (4 * np.pi), rel=1e-12)
    assert m.bsfc_g_kWh[k] == pytest.approx(295.0, rel=1e-12)
    # SI inside: BSFC in kg/J, fuel rate = BSFC x T omega
    assert m.fuel_rate_kg_s[k] == pytest.approx(295.0 / 3.6e9 * m.torque_Nm[k] * 5000 * RPM_RAD_S, rel=1e-12)
    m2 = load_measured_map("advisor_fc_ci119")
    assert m2.inside.size == 54 and int(m2.inside.sum()) == 43 and m2.n_cylinders == 8
    assert "ADVISOR" in m2.source and "Heywood" in m2.source


def test_cells_above_the_full_load_curve_are_not_data():
    text = HEAD + "speed_rpm,torque_Nm,bsfc_g_kWh\n1000,100,240\n1000,101,241\n1500,110,238\n1500,111,239\n"
    m = parse_measured_map(text, "t.csv")
    # full load 100 N m at 1000, 110 at 1500 (linear between 100 and 120): exactly on the curve is data,
    # 1 % above is not
    assert m.inside_full_load().tolist() == [True, False, True, False]
    np.testing.assert_allclose(m.load_fraction(), [1.0, 1.01, 1.0, 111 / 110], rtol=1e-12)


def test_bmep_and_fuel_rate_columns_give_the_same_map_as_torque_and_bsfc():
    a = parse_measured_map(GOOD, "a.csv")
    bm = a.bmep_Pa / 1e5
    rate = a.fuel_rate_kg_s * 1e3
    rows = "\n".join(f"{n:.12g},{b:.15g},{r:.15g}" for n, b, r in zip(a.speed_rpm, bm, rate))
    head = HEAD.replace("torque_Nm: [100, 120]", "bmep_bar: [6.283185307179586, 7.5398223686155035]")
    b = parse_measured_map(head + "speed_rpm,bmep_bar,fuel_rate_g_s\n" + rows + "\n", "b.csv")
    np.testing.assert_allclose(b.torque_Nm, a.torque_Nm, rtol=1e-12)
    np.testing.assert_allclose(b.bsfc_kg_J, a.bsfc_kg_J, rtol=1e-12)
    np.testing.assert_allclose(b.full_load_torque_Nm, [100.0, 120.0], rtol=1e-12)


def test_motored_torque_is_optional_and_read_in_si():
    assert parse_measured_map(GOOD).motored_torque_at(1500 * RPM_RAD_S) is None
    text = GOOD.replace(
        "# displacement_l", "# motored: {speed_rpm: [1000, 2000], fmep_bar: [1.0, 2.0]}\n# displacement_l"
    )
    m = parse_measured_map(text)
    # FMEP 1.5 bar at 1500 r/min of 2 l: T = fmep V_d / (4 pi)
    assert m.motored_torque_at(1500 * RPM_RAD_S) == pytest.approx(1.5e5 * 2e-3 / (4 * np.pi), rel=1e-12)


BAD = [
    # (what is wrong, file text, words the one-line message must hold)
    ("unknown column", GOOD.replace("bsfc_g_kWh\n", "bsfc_g_kWh,colour\n"), ["unknown column 'colour'"]),
    ("unit missing", GOOD.replace("torque_Nm,bsfc", "torque,bsfc"), ["column 'torque' has no unit", "torque_Nm"]),
    ("unknown unit", GOOD.replace("bsfc_g_kWh\n", "bsfc_lb_hph\n"), ["'bsfc_lb_hph'", "bsfc_g_kWh"]),
    (
        "no fuel column",
        GOOD.replace(",bsfc_g_kWh\n", ",above_full_load\n")
        .replace(",260", ",0")
        .replace(",240", ",0")
        .replace(",250", ",0")
        .replace(",235", ",0"),
        ["no fuel column"],
    ),
    (
        "two load columns",
        GOOD.replace("bsfc_g_kWh\n", "bsfc_g_kWh,bmep_bar\n").replace("260\n", "260,1\n"),
        ["two load columns"],
    ),
    (
        "speeds not monotonic",
        GOOD.replace("2000,60,250\n2000,110,235\n", "2000,60,250\n1000,110,235\n"),
        [":9:", "speed_rpm=1000 after 2000", "not monotonic"],
    ),
    (
        "loads not monotonic",
        GOOD.replace("1000,100,240", "1000,40,240"),
        [":7:", "torque_Nm=40 after 50", "not monotonic"],
    ),
    ("not a number", GOOD.replace("2000,60,250", "2000,sixty,250"), [":8:", "torque_Nm='sixty' is not a number"]),
    ("negative value", GOOD.replace("1000,50,260", "1000,50,-260"), [":6:", "bsfc_g_kWh=-260", "allowed > 0"]),
    ("row too short", GOOD.replace("2000,60,250", "2000,60"), [":8:", "2 cells"]),
    ("no source", GOOD.replace("# source: made-up test map\n", ""), ["'source' is missing"]),
    ("no header", GOOD[GOOD.index("speed_rpm,") :], ["no YAML header"]),
    ("wrong kind", GOOD.replace("measured_engine_map", "engine"), ["kind='engine'"]),
    ("unknown header key", GOOD.replace("# source:", "# colour: red\n# source:"), ["unknown header key 'colour'"]),
    (
        "no full load",
        GOOD.replace("# full_load: {speed_rpm: [1000, 2000], torque_Nm: [100, 120]}\n", ""),
        ["'full_load' is missing"],
    ),
    (
        "full load without unit",
        GOOD.replace("torque_Nm: [100, 120]", "torque: [100, 120]"),
        ["header 'full_load'", "column 'torque' has no unit"],
    ),
    (
        "speed outside the full-load curve",
        GOOD.replace("2000,110,235", "2500,110,235"),
        [":9:", "speed_rpm=2500 lies outside the full-load curve"],
    ),
    (
        "flag disagrees with the curve",
        HEAD + "speed_rpm,torque_Nm,bsfc_g_kWh,above_full_load\n1000,100,240,0\n1000,105,241,0\n",
        [":7:", "above_full_load=0", "above the full-load curve"],
    ),
    (
        "bad flag",
        HEAD + "speed_rpm,torque_Nm,bsfc_g_kWh,above_full_load\n1000,100,240,yes\n",
        [":6:", "above_full_load='yes'", "0 or 1"],
    ),
    ("no rows", HEAD + "speed_rpm,torque_Nm,bsfc_g_kWh\n", ["no rows"]),
    ("comment in the table", GOOD + "# late comment\n", [":10:", "comment line inside the table"]),
    ("bad YAML", GOOD.replace("# source: made-up test map", "# source: [unclosed"), ["not valid YAML"]),
]


@pytest.mark.parametrize("what,text,words", BAD, ids=[b[0] for b in BAD])
def test_malformed_files_give_one_line_naming_the_place(what, text, words):
    with pytest.raises(InputError) as exc:
        parse_measured_map(text, "my_map.csv")
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("measured map") and "my_map.csv" in msg, msg
    for w in words:
        assert w in msg, msg


def test_a_missing_file_or_unknown_name_is_one_line(tmp_path):
    with pytest.raises(InputError, match=r"no such file$"):
        load_measured_map(tmp_path / "nope.csv")
    with pytest.raises(InputError, match="Did you mean 'advisor_fc_ci37'"):
        load_measured_map("advisor_fc_ci73")
