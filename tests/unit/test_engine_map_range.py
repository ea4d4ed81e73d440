"""The engine map is never used silently outside what it holds: the fast path refuses speeds outside the map's
speed nodes and marks the points whose fuel comes from the Willans line below the lowest fuel node; the map figure
is resampled on a (speed, torque) grid that has no holes where nodes have no brake power."""

import numpy as np
import pytest
import xarray as xr

from mobilecosim.plots.engine_map import bsfc_on_torque_grid
from mobilecosim.studies.engine_map import EngineMap
from mobilecosim.units import KW_W, RPM_RAD_S

SPEEDS = np.array([1000.0, 1500.0, 2000.0, 2400.0])
FRACS = np.linspace(0.1, 1.0, 10)
ROUND_OFF = 1e-9  # relative: linear interpolation of an exactly linear law


def _willans_ds():
    """A synthetic map whose fuel rate is exactly linear in brake torque at each speed (a Willans line,
    fr = a(n) + b T): the lowest fuel level has negative brake torque, as the shipped engine's 10 % level has."""
    fl_torque = np.array([220.0, 228.0, 212.0, 186.0])
    friction = np.array([14.0, 20.0, 27.0, 33.0])
    T = FRACS[None, :] * (fl_torque + friction)[:, None] - friction[:, None]
    a = 0.2 * SPEEDS / 1000.0  # g/s at zero brake torque
    b = 0.9e-2 * SPEEDS / 1000.0  # g/s per N m
    fr = a[:, None] + b[:, None] * T
    ds = xr.Dataset(coords={"speed_rpm": SPEEDS, "fuel_fraction": FRACS})
    ds["torque_Nm"] = (("speed_rpm", "fuel_fraction"), T)
    ds["fuel_rate_g_s"] = (("speed_rpm", "fuel_fraction"), fr)
    ds["full_load_torque_Nm"] = ("speed_rpm", T[:, -1])
    return ds, a, b


def test_map_figure_grid_has_no_hole_below_full_load_and_follows_the_willans_line():
    """Before, the contours were drawn on the nodes, and the nodes without brake power blanked a wedge at low
    torque (2000-2400 r/min on the shipped engine) and filled a spurious triangle."""
    ds, a, b = _willans_ds()
    nn, tt, bsfc, _low = bsfc_on_torque_grid(ds, n_speeds=29, n_torques=80)  # 50 r/min apart: on the nodes
    t_fl = np.interp(nn, SPEEDS, ds.full_load_torque_Nm.values)
    inside = tt[None, :] <= t_fl[:, None]
    assert np.isfinite(bsfc[inside]).all() and np.isnan(bsfc[~inside]).all()
    # at the speed nodes the grid's BSFC is the Willans line's, exactly (up to round-off)
    for i, n in enumerate(SPEEDS):
        k = int(np.argmin(np.abs(nn - n)))
        assert nn[k] == pytest.approx(n)
        ok = tt <= t_fl[k]
        expect = (a[i] + b[i] * tt[ok]) * 3600.0 / (tt[ok] * n * RPM_RAD_S / KW_W)
        np.testing.assert_allclose(bsfc[k, ok], expect, rtol=ROUND_OFF)


def _map():
    ds, _a, _b = _willans_ds()
    fuel_mg = np.outer(np.full(SPEEDS.size, 40.0), FRACS)
    return EngineMap(SPEEDS, FRACS, fuel_mg, ds.torque_Nm.values, 4)


def test_engine_map_knows_its_speed_range_and_its_lowest_node():
    m = _map()
    assert m.covers_speed(1000.0) and m.covers_speed(2400.0) and not m.covers_speed(2401.0)
    assert not m.covers_speed(999.0)
    t_low = m.torque(1500.0, FRACS[0])
    assert m.below_lowest_node(1500.0, t_low - 1.0) and not m.below_lowest_node(1500.0, t_low + 1.0)


def test_fast_path_refuses_a_speed_outside_the_map_and_marks_extrapolated_points():
    """Before, a speed above the map's last node was evaluated with the full-load fuel clamped to the last node
    (np.interp) and the torque spline extrapolated, with nothing in the result to say so."""
    import mobilecosim as mc
    from mobilecosim.studies.evaluators import FastEvaluator
    from mobilecosim.studies.tasks import STATUS_OK, STATUS_OUTSIDE_MAP

    ev = FastEvaluator(mc.StudyConfig(), mc.CoupledSystem.from_machine(mc.load_machine()), engine_map=_map())
    r = ev(100.0, 40.0, 2500.0)
    assert r["status"] == STATUS_OUTSIDE_MAP and "1000-2400 r/min" in r["reason"]
    ok = ev(100.0, 40.0, 2000.0)
    assert ok["status"] == STATUS_OK and ok["map_extrapolated_1"] == 0.0


@pytest.mark.parametrize("mbts", [(13.0, 10.5, 8.0), (-3.7, 4.0, 12.0), (5.0, 18.0, 27.5)])
def test_torque_vs_soi_sweep_reaches_every_calibrated_mbt(mbts):
    """Before, the sweep was 0-24 deg whatever the engine: an MBT after TDC (-3.7 deg at 1200 r/min on a
    calibrated user engine) drew its star off the curve."""
    from mobilecosim.plots.engine import SOI_SWEEP_DEG, SOI_SWEEP_MARGIN_DEG, soi_sweep_deg

    sweep = soi_sweep_deg(mbts)
    assert sweep[0] <= min(mbts) - SOI_SWEEP_MARGIN_DEG and sweep[-1] >= max(mbts) + SOI_SWEEP_MARGIN_DEG
    assert set(SOI_SWEEP_DEG) <= set(sweep)  # the paper's sweep stays inside
    assert np.allclose(np.diff(sweep), 2.0)
