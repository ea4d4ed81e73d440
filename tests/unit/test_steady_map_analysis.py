"""Per-point analysis of the steady study: optimum refinement, improvements, resume bookkeeping."""

import numpy as np
import pytest

from mobilecosim.errors import InputError
from mobilecosim.studies.config import StudyConfig
from mobilecosim.studies.steady_map import (
    STATUS_INFEASIBLE_FLOW,
    STATUS_OK,
    all_tasks,
    assemble,
    headline,
    load_partials,
    refine_minimum,
    save_partial,
    task_key,
)


def test_refine_minimum_exact_for_parabola():
    n = np.arange(1200.0, 2201.0, 50.0)
    f = 2.0 + 1e-6 * (n - 1637.0) ** 2
    n_opt, f_opt = refine_minimum(n, f)
    assert n_opt == pytest.approx(1637.0, abs=1e-6)
    assert f_opt == pytest.approx(2.0, rel=1e-9)


def test_refine_minimum_at_feasible_edge_and_all_infeasible():
    n = np.arange(1200.0, 2201.0, 50.0)
    f = 1.0 + 1e-3 * (n - 1000.0)  # rising: minimum at the lowest speed
    f[:3] = np.nan  # the lowest three are infeasible
    assert refine_minimum(n, f) == (1350.0, pytest.approx(1.35))
    assert np.isnan(refine_minimum(n, np.full(n.size, np.nan))[0])


def _fake_results(cfg):
    res = {}
    for t in all_tasks(cfg):
        # fuel rises with load power and has a minimum at 1200 + 2*p_ls; flow needs speed >= 10*Q
        if t.speed_rpm < 10.0 * t.flow_l_min:
            res[t.key] = {"status": STATUS_INFEASIBLE_FLOW}
            continue
        nopt = 1200.0 + 2.0 * t.p_ls_bar
        fuel = (0.5 + 0.001 * t.p_ls_bar * t.flow_l_min) * (1 + 1e-7 * (t.speed_rpm - nopt) ** 2)
        res[t.key] = {"status": STATUS_OK, "fuel_rate_g_s": fuel}
    return res


def test_assemble_maps_and_improvements():
    cfg = StudyConfig(n_p_ls=4, n_flow=3, p_ls_min_bar=50, p_ls_max_bar=200, flow_min_l_min=60, flow_max_l_min=180)
    ds = assemble(cfg, _fake_results(cfg), method="fake")
    i, j = 1, 0  # p_ls = 100 bar, Q = 60 l/min -> n_opt = 1400
    assert ds.optimal_speed_rpm.values[i, j] == pytest.approx(1400.0, abs=1e-6)
    f_opt = 0.5 + 0.001 * 100 * 60
    f2000 = f_opt * (1 + 1e-7 * 600**2)
    assert ds.improvement_vs_2000_pct.values[i, j] == pytest.approx((f2000 - f_opt) / f2000 * 100, rel=1e-9)
    # Q = 180 l/min needs >= 1800 r/min: the 1500 baseline cannot serve it, the 2000 one can
    assert np.isnan(ds.improvement_vs_1500_pct.values[0, 2]) and ds.baseline_1500_feasible.values[0, 2] == 0
    assert np.isfinite(ds.improvement_vs_2000_pct.values[0, 2])
    h = headline(ds, cfg)
    assert h["share_not_served_by_1500_pct"] == pytest.approx(100 * 4 / 12)  # the 4 points at 180 l/min
    assert h["share_not_served_by_2000_pct"] == 0.0
    sfc = ds.system_sfc_g_kWh.values[i, j]
    assert sfc == pytest.approx(f_opt * 3600 / (100e5 * 60e-3 / 60 / 1e3), rel=1e-9)


def test_partials_round_trip_and_resume_keys(tmp_path):
    save_partial(tmp_path, task_key(5, 15, 1200), {"status": 0, "fuel_rate_g_s": 1.0})
    (tmp_path / "broken.json").write_text("{not json")
    got = load_partials(tmp_path)
    assert list(got) == [task_key(5, 15, 1200)]


def test_config_errors_name_the_field():
    with pytest.raises(InputError, match="flow range reversed"):
        StudyConfig.from_dict({"flow_min_l_min": 200})
    with pytest.raises(InputError, match="did you mean 'margin_bar'"):
        StudyConfig.from_dict({"margin_bars": 10})
    with pytest.raises(InputError, match="speed_min_rpm=900"):
        StudyConfig.from_dict({"speed_min_rpm": 900}).check_engine_range(1000, 2400)
