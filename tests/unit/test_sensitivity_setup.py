"""Sensitivity study set-up: the shipped ranges file, the pump-loss split, resolving ranges on a machine, case
keys and how a case changes the machine (no engine run here)."""

import math

import pytest

import mobilecosim as mc
from mobilecosim.errors import InputError
from mobilecosim.hydraulics.pump import LOSS_TERMS
from mobilecosim.studies.sensitivity import (
    DERIVED,
    Case,
    RangesFile,
    SplitReference,
    apply_case,
    load_ranges,
    loss_powers,
    resolve_params,
    select_trajectories,
    split_share,
    with_split,
)


@pytest.fixture(scope="module")
def machine():
    return mc.load_machine()


def test_shipped_ranges_cover_the_uncertain_assumptions_with_sources(machine):
    rf = load_ranges()
    keys = {(r.component, r.key) for r in rf.parameters.values()}
    for need in [
        ("engine", "cf_b_1"),
        ("engine", "cf_c_Pa_s_m"),
        ("engine", "cf_d_Pa_s2_m2"),
        ("engine", "woschni_scale_1"),
        ("engine", "swirl_ratio_1"),
        ("engine", "watson_duration_scale_1"),
        ("engine", "watson_duration_phi_exp_1"),
        ("engine", "watson_duration_speed_exp_1"),
        ("engine", "injection_delay_ms"),
        ("engine", "smoke_loss_scale_1"),
        ("engine", "T_ambient_degC"),
        ("study", "margin_bar"),
        ("pump", "loss_speed_neutral_share_1"),
        *[("pump", key) for key, _kind, _dep in LOSS_TERMS.values()],
    ]:
        assert need in keys, need
    for name, r in rf.parameters.items():
        assert len(r.source) > 20, name
        # engine sub-models are re-calibrated; an operating condition and the pump/circuit are not
        assert r.recalibrate == (r.component == "engine" and r.key != "T_ambient_degC"), name
    params = resolve_params(rf, machine, mc.StudyConfig())
    assert all(p.low <= p.nominal <= p.high and p.low < p.high for p in params)
    by = {p.name: p for p in params}
    assert by["ambient_temperature"].to_si(25.0) == pytest.approx(298.15)  # degC -> K
    assert by["ls_margin"].nominal == 15.0  # the machine's FC setting


def test_cli_default_ranges_is_the_shipped_default_file():
    """`study sensitivity` without --ranges uses the API's default file, and that file is shipped under its name."""
    import inspect

    from mobilecosim.cli.study import sensitivity
    from mobilecosim.params.schema import sets_dir
    from mobilecosim.studies.sensitivity import DEFAULT_RANGES

    default = inspect.signature(sensitivity).parameters["ranges"].default.default
    assert default == DEFAULT_RANGES
    assert (sets_dir() / "sensitivity" / f"{DEFAULT_RANGES}.yaml").is_file()
    assert load_ranges().name == DEFAULT_RANGES


def test_split_holds_the_total_loss_power_and_sets_the_share(machine):
    pump, fluid = machine.params("pump"), machine.params("fluid")
    ref = SplitReference(p_delivery_bar=150, speed_rpm=1700, displacement_frac=0.5, source="test point")
    s0, total0 = split_share(pump, fluid, ref), sum(loss_powers(pump, fluid, ref).values())
    assert 0.2 < s0 < 0.5
    for share in (0.15, 0.6):
        p2 = with_split(pump, fluid, ref, share)
        assert split_share(p2, fluid, ref) == pytest.approx(share, rel=1e-12)
        assert sum(loss_powers(p2, fluid, ref).values()) == pytest.approx(total0, rel=1e-12)
        # every speed-neutral coefficient scaled by one factor, every speed-dependent one by another
        for key, _kind, dep in LOSS_TERMS.values():
            k = share / s0 if dep == "speed-neutral" else (1 - share) / (1 - s0)
            assert getattr(p2, key) == pytest.approx(k * getattr(pump, key), rel=1e-12, abs=0.0), key
    # the dead-volume part of the compressibility term alone counts (the swept-oil compression is geometry)
    full = ref.model_copy(update={"displacement_frac": 1.0})
    assert (
        loss_powers(pump, fluid, full)["compressibility"]
        < loss_powers(pump.replace(compress_Vr_1=2 * pump.compress_Vr_1), fluid, full)["compressibility"] / 1.9
    )
    with pytest.raises(InputError, match="loss_speed_neutral_share_1=1"):
        with_split(pump, fluid, ref, 1.0)


def test_a_value_outside_its_range_or_an_unknown_key_is_one_clear_error(machine):
    rf = load_ranges()
    d = rf.model_dump()
    d["parameters"]["pump_viscous"].update(low=7e4, high=9e4)
    with pytest.raises(InputError, match=r"pump_viscous.*60000.*outside its range \[70000, 90000\]"):
        resolve_params(RangesFile.model_validate(d), machine, mc.StudyConfig())
    d = rf.model_dump()
    d["parameters"]["friction_B"]["key"] = "cf_bb_1"
    with pytest.raises(InputError, match="engine key 'cf_bb_1' unknown"):
        resolve_params(RangesFile.model_validate(d), machine, mc.StudyConfig())


def test_an_end_the_parameter_set_refuses_is_a_wrong_range_not_an_infeasible_case(machine):
    # the pump set allows T_c in [0, 50) N m: a range to 60 N m used to give 'failed' cases (rejected as if
    # infeasible); it is the ranges file that is wrong, so it is refused before any case runs
    d = load_ranges().model_dump()
    d["parameters"]["pump_constant_torque"]["high"] = 60.0
    with pytest.raises(InputError, match=r"pump_constant_torque.*high end 60 N m is refused by the machine's pump set"):
        resolve_params(RangesFile.model_validate(d), machine, mc.StudyConfig())


def test_the_rejection_rule_keeps_the_first_feasible_trajectories_in_design_order():
    infeasible = {1, 3, 4}
    asked = []

    def evaluate(ts):
        asked.append(list(ts))
        return [[{"status": "ok"}, {"status": "failed" if t in infeasible else "ok"}] for t in ts]

    used, rejected = select_trajectories(4, 8, evaluate)
    # the requested four first, then one spare per rejected one, until four are feasible
    assert asked == [[0, 1, 2, 3], [4, 5], [6]]
    assert used == [0, 2, 5, 6] and rejected == [1, 3, 4]
    # a spent pool: the feasible ones it holds, the shortfall visible to the caller
    assert select_trajectories(4, 5, evaluate) == ([0, 2], [1, 3, 4])
    assert select_trajectories(0, 0, evaluate) == ([], [])


def test_ranges_file_errors_name_the_key(tmp_path):
    p = tmp_path / "r.yaml"
    p.write_text(
        "kind: sensitivity\nname: x\nsplit_reference: {p_delivery_bar: 150, speed_rpm: 1700, "
        "displacement_frac: 0.5, source: somewhere}\nparameters:\n  a: {label: A, component: pump, "
        "key: torque_viscous_Cv_1, low: 2.0, high: 1.0, recalibrate: false, source: assumed range}\n"
    )
    with pytest.raises(InputError, match="range reversed"):
        load_ranges(p)
    p.write_text(
        p.read_text()
        .replace("low: 2.0, high: 1.0, ", "factor: [0.5, 2], ")
        .replace("recalibrate: false", "recalibrate: true")
    )
    with pytest.raises(InputError, match="recalibrate applies to engine parameters only"):
        load_ranges(p)


def test_case_keys_depend_on_the_values_only():
    a = Case("x", (("p", 1.0), ("q", 2.0)))
    assert a.key == Case("renamed", (("q", 2.0), ("p", 1.0))).key
    assert a.key != Case("x", (("p", 1.0), ("q", 2.0000001))).key
    assert a.key != Case("x", a.values, force_recalibration=True).key


def test_a_case_changes_only_what_it_names(machine):
    rf = load_ranges()
    cfg = mc.StudyConfig()
    params = resolve_params(rf, machine, cfg)
    m2, cfg2, info = apply_case(
        machine,
        cfg,
        params,
        {"pump_viscous": 1.2e5, "ls_margin": 20.0, "ambient_temperature": 40.0},
        rf.split_reference,
    )
    assert m2.params("pump").torque_viscous_Cv_1 == 1.2e5 and cfg2.margin_bar == 20.0 and cfg.margin_bar is None
    e1, e2 = machine.params("engine").model_dump(), m2.params("engine").model_dump()
    assert e2.pop("T_ambient_K") == pytest.approx(313.15) and e1.pop("T_ambient_K") == pytest.approx(298.15)
    assert e1 == e2 and not info  # an operating condition: the calibrated engine is kept
    assert m2.params("circuit") == machine.params("circuit")
    assert set(DERIVED) == {"pump", "engine"} and math.isfinite(m2.params("pump").torque_coulomb_Cf_1)
    with pytest.raises(InputError, match="parameter 'nope' unknown"):
        apply_case(machine, cfg, params, {"nope": 1.0}, rf.split_reference)
