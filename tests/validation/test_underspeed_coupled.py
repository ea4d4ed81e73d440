"""Issue 19, the under-speed function in coupled and cycle runs (docs/theory/pump.md "Anti-stall", docs/cycles.md):
the cut settles after the load step instead of following the firing ripple, its threshold follows the governor's
target (a strategy below the old absolute 1100 r/min is not cut at steady running; a dip well above 1100 r/min
below a 1500 r/min target is), the cut is recorded in the cycle traces and summary, and every run reports its peak
delivery pressure and the time above the pressure compensator's setting."""

import math
from pathlib import Path

import numpy as np
import pytest

from mobilecosim.cosim.external import ConstantBlock, FunctionBlock
from mobilecosim.cosim.scenario import Scenario
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.cycles import run_cycle
from mobilecosim.cycles.cycle import Cycle
from mobilecosim.errors import InputError
from mobilecosim.studies.summary import run_summary
from mobilecosim.units import RPM_RAD_S

ENGINE_CYCLE_S = 0.12  # one four-stroke cycle at 1000 r/min: the window of the firing ripple at the step's speed
# the filtered ripple is not a pure sine at the firing frequency (its harmonics are attenuated more, the fundamental
# of a peaky ripple may exceed half its peak-to-peak): 10 % over the sine's figure
RIPPLE_SHAPE_ALLOWANCE = 1.1


@pytest.fixture(scope="module")
def system():
    return CoupledSystem.default()


@pytest.fixture(scope="module")
def step_on(system):
    base = Scenario.from_yaml(Path(__file__).parents[2] / "scenarios" / "anti_stall_step.yaml").model_dump()
    return system.simulate(Scenario.from_dict(base))


def _windows(t, t0, t1, w):
    return [(t >= a) & (t < a + w) for a in np.arange(t0, t1 - w + 1e-9, w)]


def test_cut_settles_after_the_load_step(step_on, system):
    """From 2 s on (1 s after the step) the engine-cycle means of the speed and of the cut are steady, and within
    each engine cycle the cut swings by no more than the droop law of the filtered firing ripple: g A dn_pp / n_thr,
    A = 1/sqrt(1 + (2 pi f tau)^2) at the firing frequency f = (cylinders / 2) n / 60. Before the filter the cut
    followed the ripple itself (0.09 per engine cycle, 0.31-0.41; about twice this bound)."""
    d = step_on
    assert d.attrs["completed"] == 1
    cp = system.circuit.circuit
    t, c, n = d.time_s.values, d.hyd_acc_underspeed_cut_1.values, d.speed_rpm.values
    wins = _windows(t, 2.0, float(t[-1]), ENGINE_CYCLE_S)
    swing = max(float(c[s].max() - c[s].min()) for s in wins)
    dn_pp = max(float(n[s].max() - n[s].min()) for s in wins)
    means = [float(n[s].mean()) for s in wins]
    cut_means = [float(c[s].mean()) for s in wins]
    f = system.engine.n_cylinders / 2.0 * float(np.mean(means)) / 60.0
    a = 1.0 / math.sqrt(1.0 + (2.0 * math.pi * f * cp.underspeed_filter_s) ** 2)
    n_thr = float(d.target_speed_rpm.values[-1]) - cp.underspeed_margin_rpm
    bound = RIPPLE_SHAPE_ALLOWANCE * cp.underspeed_gain_1 * a * dn_pp / n_thr
    assert c.max() > 0.2  # it acts
    assert swing <= bound, (swing, bound)
    assert max(means) - min(means) < 5.0, (min(means), max(means))
    assert max(cut_means) - min(cut_means) < 0.01, (min(cut_means), max(cut_means))


def test_summary_reports_the_delivery_pressure(step_on, system):
    """Peak delivery pressure of the record and the time above the PC setting (280 bar): the 250 bar load with its
    15 bar margin stays below it."""
    s = run_summary(step_on, 1.0)
    p = step_on.p_delivery_bar.values
    assert s["p_delivery_peak_bar"] == float(p.max())
    assert 250.0 < s["p_delivery_peak_bar"] < s["pc_setting_bar"] == 280.0
    assert s["p_delivery_above_pc_time_s"] == 0.0


def test_a_low_target_is_not_cut_at_steady_running(system):
    """A target of 1050 r/min, below the old absolute 1100 r/min threshold, at 80 l/min and 50 bar (about 90 % of
    full stroke): the function on leaves the run as it is off (threshold 950 r/min), no cut; with the absolute
    threshold the cut was permanent and limited the displacement."""
    sc = {
        "name": "low_target",
        "duration_s": 1.0,
        "target_speed_rpm": 1050,
        "flow_demand_l_min": 80,
        "load_pressure_bar": 50,
    }
    on = system.simulate(Scenario.from_dict({**sc, "underspeed_cut_on_1": 1}))
    off = system.simulate(Scenario.from_dict({**sc, "underspeed_cut_on_1": 0}))
    assert float(on.hyd_acc_underspeed_cut_1.max()) == 0.0
    assert np.array_equal(on.speed_rpm.values, off.speed_rpm.values)
    assert np.array_equal(on.flow_l_min.values, off.flow_l_min.values)


def _heavy_cycle() -> Cycle:
    """A light second, then 4 s asking 180 l/min at 230 bar (about 280 N m at full stroke, beyond the engine at
    1500 r/min), levers applied at once."""
    return Cycle.from_dict(
        {
            "name": "heavy",
            "operator": {"reaction_time_s": 0.0, "lever_ramp_1_s": 1000.0, "lever_release_1_s": 1000.0},
            "actuators": {"a": {"max_flow_l_min": 200}},
            "segments": [
                {"name": "light", "duration_s": 1.0, "actuators": {"a": {"flow_l_min": 30, "p_bar": 230}}},
                {"name": "heavy", "duration_s": 4.0, "actuators": {"a": {"flow_l_min": 180, "p_bar": 230}}},
            ],
        },
        origin="heavy",
    )


@pytest.fixture(scope="module")
def heavy_runs(system):
    cyc = _heavy_cycle()
    return {
        k: run_cycle(cyc, "constant:1500", system=system, anti_stall=a)
        for k, a in (("off", None), ("on", "underspeed=on"))
    }


def test_cycle_run_acts_and_records_the_cut(heavy_runs):
    """Constant 1500 r/min: off, the engine stalls; on, the cut acts from 1400 r/min (target minus the margin),
    the run completes well above the old absolute 1100 r/min threshold's reach, and the traces and the summary
    carry the cut."""
    off, on = heavy_runs["off"].summary, heavy_runs["on"].summary
    assert off["stall_events"] == 1 and off["underspeed_cut_max_1"] == 0.0
    assert on["completed"] and on["stall_events"] == 0
    tr = heavy_runs["on"].traces
    assert "underspeed_cut_1" in tr
    assert on["underspeed_cut_max_1"] == float(tr.underspeed_cut_1.max()) > 0.0
    assert on["underspeed_cut_time_s"] > 1.0
    # the cut starts while the speed is above the old absolute threshold
    n, c = tr.speed_rpm.values, tr.underspeed_cut_1.values
    first = int(np.argmax(c > 0.0))
    assert n[first] > 1100.0
    assert on["min_speed_rpm"] > 1100.0


def test_cycle_summary_reports_the_delivery_pressure(heavy_runs):
    for r in heavy_runs.values():
        s, tr = r.summary, r.traces
        p = tr.p_delivery_bar.values
        h = float(tr.time_s.values[1] - tr.time_s.values[0])
        assert s["p_delivery_peak_bar"] == float(p.max())
        assert s["p_delivery_above_pc_time_s"] == pytest.approx(
            np.count_nonzero(p > s["pc_setting_bar"]) * h, rel=1e-12
        )


def test_the_master_passes_a_blocks_target_to_the_pump_control(system):
    """One path for the governor's target: a block that writes target_speed_rad_s sets the circuit's
    governor_target_rad_s too (the master writes it; with the under-speed function on such a block was refused
    before, unless it wrote both); a block that writes governor_target_rad_s itself is refused with one line."""
    sc = Scenario.from_dict(
        {
            "name": "ext_target",
            "duration_s": 0.1,
            "target_speed_rpm": 1500,
            "flow_demand_l_min": 30,
            "load_pressure_bar": 50,
            "underspeed_cut_on_1": 1,
        }
    )
    seen = []
    blk = ConstantBlock({"target_speed_rad_s": 150.0}, period_s=system.h, name="speed")
    probe = FunctionBlock(
        lambda t, v: seen.append(v["governor_target_rad_s"]) or {},
        period_s=system.h,
        inputs=("governor_target_rad_s",),
        outputs=(),
        name="probe",
    )
    ds = system.simulate(sc, external=[blk, probe])
    assert ds.attrs["completed"] == 1
    np.testing.assert_array_equal(ds.target_speed_rpm.values * RPM_RAD_S, 150.0 * np.ones(ds.time_s.size))
    # the circuit input the under-speed threshold follows, as another block reads it (at tick 0 the blocks' inputs
    # are read before any block has stepped, so the held value is not there yet; the loop's tick 0 has it)
    assert len(seen) > 10 and all(v == 150.0 for v in seen[1:])
    both = ConstantBlock({"target_speed_rad_s": 150.0, "governor_target_rad_s": 150.0}, period_s=system.h, name="s")
    with pytest.raises(InputError, match="writes governor_target_rad_s: the master sets that circuit input"):
        system.simulate(sc, external=[both])
