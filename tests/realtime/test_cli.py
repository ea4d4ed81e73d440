"""``mobilecosim realtime`` on the command line: a short paced scenario run writes its record with the frame
timings; bad options give one line naming the option, exit code 2 (nothing asserts timing)."""

from __future__ import annotations

import json

import pytest
import xarray as xr
import yaml
from cli_helpers import cli


@pytest.fixture
def scenario(tmp_path):
    p = tmp_path / "sc.yaml"
    p.write_text(
        yaml.safe_dump(
            {
                "name": "cli_rt",
                "duration_s": 0.2,
                "target_speed_rpm": 2000,
                "flow_demand_l_min": 40,
                "load_pressure_bar": 100,
            }
        )
    )
    return p


def test_paced_run_writes_the_record(scenario, tmp_path):
    out = tmp_path / "rt.nc"
    r = cli("realtime", scenario, "--bus", "virtual:cli_test", "--rt-factor", "4", "--out", out, "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["kind"] == "scenario" and s["completed"]
    assert s["timing"]["frames"] == 20 and s["j1939"]["sent_EEC1"] == 20
    ds = xr.open_dataset(out)
    assert ds.sizes["frame"] == 20 and ds.sizes["frame_done"] == 19
    for v in ("frame_lateness_ms", "frame_compute_ms", "frame_compute_cpu_ms", "frame_overrun_1", "frame_override_1"):
        assert v in ds
    assert ds.attrs["timing_frames"] == 20 and ds.attrs["solver"] == "adaptive"
    assert (ds["frame_compute_ms"].values > 0).all()


@pytest.mark.parametrize(
    "args,words",
    [
        (["--rt-factor", "0"], "--rt-factor=0"),
        (["--frame-ms", "3"], "--frame-ms=3"),
        (["--solver", "fast"], "solver 'fast' unknown"),
        (["--overrun", "drop"], "overrun='drop' unknown"),
        (["--bus", "nosuch"], "--bus nosuch"),
        (["--strategy", "eco"], "--strategy applies to cycles"),
    ],
)
def test_bad_options_one_line(scenario, args, words):
    r = cli("realtime", scenario, *args, "--no-live")
    assert r.returncode == 2
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and words in lines[0] and "Traceback" not in r.stderr
