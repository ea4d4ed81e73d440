"""Engine parameter set and input validation: one clear error, never a traceback from a kernel, exit code 2."""

import shutil
import subprocess
import sys

import pytest
import yaml
from cli_helpers import cli as _cli

from mobilecosim.engine import Engine, EngineParams
from mobilecosim.errors import InputError, ParameterError
from mobilecosim.params.schema import resolve_set_path


def _copy_set(tmp_path, mutate):
    src = resolve_set_path("engine", "yanmar_4tnv98")
    doc = yaml.safe_load(src.read_text())
    mutate(doc["parameters"])
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(doc))
    return f


def test_shipped_set_loads_and_every_value_has_a_source():
    eng = Engine.from_set()
    assert eng.params.name == "yanmar_4tnv98"
    src = eng.params.sources
    assert set(src) == set(EngineParams.model_fields)
    assert all(s.strip() and s != "unknown" for s in src.values())
    lo, hi = eng.speed_range_rpm
    assert lo < 1000 and hi > 2400


def test_out_of_range_value_names_key_value_and_range(tmp_path):
    f = _copy_set(tmp_path, lambda p: p["bore_m"].update(value=-0.098))
    with pytest.raises(ParameterError, match=r"bore_m.*-0.098.*allowed"):
        Engine.from_set(f)


def test_unknown_key_suggests_closest(tmp_path):
    f = _copy_set(tmp_path, lambda p: p.__setitem__("bore_mm", p.pop("bore_m")))
    with pytest.raises(ParameterError, match="did you mean 'bore_m'"):
        Engine.from_set(f)


def test_table_length_mismatch_rejected(tmp_path):
    f = _copy_set(tmp_path, lambda p: p["mbt_soi_deg_btdc"]["value"].pop())
    with pytest.raises(ParameterError, match="mbt_soi_deg_btdc"):
        Engine.from_set(f)


@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(speed_rpm=-100.0, fuel_mg_per_cycle=40.0), "speed_rpm=-100"),
        (dict(speed_rpm=2200.0, fuel_mg_per_cycle=-1.0), "fuel_mg_per_cycle=-1"),
        (dict(speed_rpm=2200.0, fuel_mg_per_cycle=90.0), "richer than stoichiometric"),
        (dict(speed_rpm=2200.0, fuel_mg_per_cycle=40.0, soi_deg_btdc=400.0), "soi_deg_btdc=400"),
        (dict(speed_rpm=2200.0, fuel_mg_per_cycle=40.0, ca_step_deg=0.0), "ca_step_deg=0"),
        (dict(speed_rpm=float("nan"), fuel_mg_per_cycle=40.0), "speed_rpm"),
    ],
)
def test_run_point_rejects_bad_inputs(kw, match):
    with pytest.raises(InputError, match=match):
        Engine.from_set().run_point(**kw)


def test_incomplete_combustion_at_exhaust_opening_is_refused_with_a_message():
    """A burn that cannot reach 99 % before exhaust opening (300 deg duration independent of phi, and a slow diffusion
    shape K3 = 2 / phi^0.644, so that 99 % needs t' ~ 0.95) is refused with the speed, fuel and SOI named, not
    returned as a point with lost fuel."""
    p = Engine.from_set().params.replace(watson_duration_deg=300.0, watson_duration_phi_exp_1=0.0, watson_k3_coef_1=2.0)
    with pytest.raises(InputError, match=r"burned before exhaust valve opening at 2200 r/min, fuel 40 mg, SOI 13"):
        Engine(p).run_point(2200.0, 40.0, 13.0)


def test_fuel_above_trapped_air_is_reported_not_nan():
    # below the swept-volume bound but above the oxygen actually trapped at this speed (volumetric eff. < 1)
    eng = Engine.from_set()
    with pytest.raises(InputError, match="richer than stoichiometric"):
        eng.run_point(2200.0, 0.99 * eng.stoichiometric_fuel_limit_mg())


def _console(*args):
    """The installed ``mobilecosim`` console script in its own process (``python -m mobilecosim.cli`` without one)."""
    exe = shutil.which("mobilecosim")
    cmd = [exe] if exe else [sys.executable, "-m", "mobilecosim.cli"]
    return subprocess.run(cmd + list(args), capture_output=True, text=True, timeout=300)


def test_console_script_exit_codes():
    """The one genuine process of the command line (the other CLI tests run it in process, tests/cli_helpers.py):
    exit code 0 and the version on stdout; a bad option value is one line on stderr and exit code 2."""
    from mobilecosim import __version__

    r = _console("version")
    assert r.returncode == 0 and r.stdout.strip() == __version__, r.stderr
    r = _console("engine", "point", "--speed", "-2200", "--fuel", "40")
    assert r.returncode == 2 and "--speed=-2200 r/min is out of range" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr and r.stdout == ""


@pytest.mark.parametrize(
    "args, needle",
    [
        # out-of-range option values are named by the option the user typed, in its unit
        (["engine", "point", "--speed", "-2200", "--fuel", "40"], "--speed=-2200 r/min is out of range"),
        (["engine", "point", "--speed", "2200", "--fuel", "200"], "--fuel=200 mg is richer than stoichiometric"),
        (["engine", "point", "--speed", "2200", "--fuel", "40", "--soi", "-200"], "--soi=-200 deg BTDC"),
        (["engine", "full-load", "--set", "no_such_engine"], "no engine parameter set named"),
    ],
)
def test_cli_errors_are_one_line_exit_2(args, needle):
    r = _cli(*args)
    assert r.returncode == 2
    assert needle in r.stderr
    assert "Traceback" not in r.stderr and "nan" not in r.stdout.lower()


def test_cli_bad_parameter_file(tmp_path):
    f = _copy_set(tmp_path, lambda p: p["compression_ratio_1"].update(value=99))
    r = _cli("engine", "point", "--speed", "2000", "--fuel", "40", "--set", str(f))
    assert r.returncode == 2 and "compression_ratio_1" in r.stderr and "Traceback" not in r.stderr
