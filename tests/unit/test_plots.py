"""Figures that do not mislead (issue 13): cycle means only over whole engine cycles, steady-study maps without
a gap between the served and the not-served region, pump maps with levels that resolve the peak, titles that say
which machine and run."""

import numpy as np
import pytest
import xarray as xr

from mobilecosim.engine.kinematics import FOUR_PI
from mobilecosim.plots._common import plt, source_line
from mobilecosim.plots.cosim import cycle_mean
from mobilecosim.plots.engine_map import run_time_density
from mobilecosim.plots.study import draw_served_map, extend_into

H = 2e-3  # tick [s]
N_RPM = 2000.0  # one engine cycle = 60 ms = 30 ticks


def _run(t_end=1.0, mean=120.0, ripple=400.0):
    t = np.arange(0.0, t_end, H)
    theta = t * N_RPM * np.pi / 30.0
    # a 4-cylinder firing ripple: two pulses per revolution, four per engine cycle
    torque = mean + ripple * np.sin(2.0 * theta + 0.3)
    return xr.Dataset(
        {"speed_rpm": ("time_s", np.full(t.size, N_RPM)), "engine_torque_Nm": ("time_s", torque)}, coords={"time_s": t}
    )


def test_cycle_mean_starts_after_the_first_engine_cycle_and_removes_the_firing_ripple():
    ds = _run()
    m = cycle_mean(ds, "engine_torque_Nm")
    n_cycle = int(round(FOUR_PI / (N_RPM * np.pi / 30.0) / H))  # 30 ticks
    assert np.isnan(m[: n_cycle - 1]).all()  # before one full cycle: no mean drawn (was the raw pulse)
    assert np.isfinite(m[n_cycle - 1 :]).all()
    # over a whole cycle the sampled sinusoid sums to zero (4 periods in 30 equal samples): the mean is exact
    np.testing.assert_allclose(m[n_cycle - 1 :], 120.0, rtol=0, atol=1e-9)


def test_run_time_density_counts_every_tick_after_the_first_cycle_once():
    ds = _run(t_end=1.0)
    d = run_time_density(ds, np.arange(1975.0, 2100.0, 50.0), np.arange(-5.0, 300.0, 10.0))
    n_ticks = ds.time_s.size
    assert d["time_counted_s"] == pytest.approx((n_ticks - 29) * H, rel=1e-12)
    assert d["seconds"].sum() == pytest.approx(d["time_counted_s"], rel=1e-12)  # nothing outside the cells
    i, j = np.unravel_index(np.argmax(d["seconds"]), d["seconds"].shape)
    assert d["seconds"][i, j] == pytest.approx(d["time_counted_s"])  # all at (2000 r/min, 120 N m)
    assert d["speed_edges"][i] < N_RPM < d["speed_edges"][i + 1]
    assert d["torque_edges"][j] < 120.0 < d["torque_edges"][j + 1]


def _grid():
    Q = np.linspace(15.0, 180.0, 12)
    P = np.linspace(5.0, 250.0, 15)
    PP, QQ = np.meshgrid(P, Q, indexing="ij")
    infeas = PP * QQ > 18000.0  # high power not served
    z = np.where(infeas, np.nan, 300.0 + 2e4 / (PP * QQ / 600.0 + 1.0))
    return Q, P, z, infeas


def test_extend_into_fills_only_the_not_served_nodes_next_to_served_ones():
    _, _, z, infeas = _grid()
    e = extend_into(z, infeas, passes=1)
    served = ~infeas
    np.testing.assert_array_equal(e[served], z[served])
    pad = np.pad(served, 1)
    next_to_served = (pad[:-2, 1:-1] | pad[2:, 1:-1] | pad[1:-1, :-2] | pad[1:-1, 2:]) & infeas
    assert np.isfinite(e[next_to_served]).all() and np.isnan(e[infeas & ~next_to_served]).all()


def test_served_map_and_not_served_region_leave_no_blank_gap():
    """Rendered, the axes hold no pure-white pixel: the colours of the served region reach the hatched
    not-served region (which is filled light grey under its hatch). Before, a white band of about half a grid
    cell separated them."""
    Q, P, z, infeas = _grid()
    fig = plt.figure(figsize=(4.0, 3.0), dpi=100)
    ax = fig.add_axes([0.0, 0.0, 1.0, 1.0])
    ax.set_axis_off()
    draw_served_map(ax, Q, P, z, infeas)
    ax.set_xlim(Q[0], Q[-1])
    ax.set_ylim(P[0], P[-1])
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3]
    plt.close(fig)
    white = (rgb >= 254).all(axis=-1)
    assert white.mean() < 1e-3, f"{white.mean():.2%} of the axes is blank"


def test_served_map_with_one_value_on_an_axis_draws_its_nodes():
    """A study grid with one flow (or one p_LS) has no area to contour: it used to raise in contourf ("Input z
    must be at least a (2, 2) shaped array"); its nodes are drawn as markers, served ones coloured."""
    P = np.array([50.0, 100.0, 150.0])
    Q = np.array([90.0])
    z = np.array([[20.0], [25.0], [np.nan]])
    infeas = np.array([[False], [False], [True]])
    for q, p, zz, inf in ((Q, P, z, infeas), (P, Q, z.T, infeas.T)):
        fig, ax = plt.subplots()
        cf = draw_served_map(ax, q, p, zz, inf, levels=np.linspace(0.0, 30.0, 7))
        assert cf is not None and len(cf.get_offsets()) == 2
        np.testing.assert_array_equal(cf.get_array(), [20.0, 25.0])
        assert len(ax.collections) == 2  # the served markers and the not-served crosses
        fig.colorbar(cf, ax=ax)
        plt.close(fig)


def test_pump_map_levels_resolve_the_peak():
    from mobilecosim.hydraulics.circuit import Circuit
    from mobilecosim.hydraulics.pump import efficiency_maps, pack_loss
    from mobilecosim.plots.hydraulics import eta_levels

    c = Circuit.from_sets()
    m = efficiency_maps(pack_loss(c.pump, c.fluid))
    eg_max = max(float(d["eta_g"].max()) for d in m.values())
    z = m[1.0]["eta_g"] / eg_max
    lv = eta_levels(float(z.max()))
    bands = np.unique(np.digitize(z, lv))
    assert bands.size >= 12  # the 0.1-step levels of before gave the full-stroke map 4 bands
    top = [v for v in lv if v >= 0.97]
    assert np.all(np.diff(top) <= 0.005 + 1e-12) and len(top) >= 6


def test_title_names_the_machine_or_its_sets_and_the_run():
    assert (
        source_line({"machine": "excavator_20t", "engine_set": "x"}, "scenario a")
        == "machine 'excavator_20t'\nscenario a"
    )
    s = source_line({"engine_set": "yanmar_4tnv98", "pump_set": "casappa_lvp84"})
    assert s == "sets: engine yanmar_4tnv98, pump casappa_lvp84"


def test_tradeoff_labels_runs_on_the_same_point_once(tmp_path, monkeypatch):
    """Two strategies with the same fuel and cycle time (auto-idle on a cycle without idle equals constant speed)
    get one joined label, not two overprinted ones."""
    from mobilecosim.plots import cycle as P

    texts = []
    orig = P.plt.Axes.annotate

    def spy(self, text, *a, **k):
        texts.append(text)
        return orig(self, text, *a, **k)

    monkeypatch.setattr(P.plt.Axes, "annotate", spy)
    row = {"completed": True, "pareto": True, "cycle_time_s": 16.6, "fuel_g_per_cycle": 33.4}
    rows = [
        {**row, "strategy": "constant:speed_rpm=2200"},
        {**row, "strategy": "auto_idle:delay_s=4"},
        {**row, "strategy": "eco:speed_rpm=1800", "cycle_time_s": 17.8, "fuel_g_per_cycle": 30.7, "pareto": False},
    ]
    P.tradeoff_figure({"table": rows, "machine": "m", "cycle": "c", "anti_stall": "off"}, tmp_path / "t.png")
    assert len(texts) == 2
    assert any(" = " in t and "constant" in t and "auto_idle" in t for t in texts)


_RUN_FIGURE = """
import sys
import numpy as np, xarray as xr
from PIL import Image
from matplotlib.figure import Figure
from mobilecosim.plots.cosim import run_figure
draws = []
_draw = Figure.draw
def counted(self, renderer):
    draws.append(1)
    return _draw(self, renderer)
Figure.draw = counted
t = np.arange(0.0, 0.5, 2e-3)
v = {k: ("time_s", np.linspace(1.0, 2.0, t.size)) for k in (
    "target_speed_rpm", "engine_torque_Nm", "pump_torque_Nm", "fuel_rate_g_s", "rack_1", "p_delivery_bar",
    "p_load_bar", "flow_l_min", "pump_flow_l_min", "swash_fraction_1")}
v["speed_rpm"] = ("time_s", np.full(t.size, 2000.0))
v["external_torque_Nm"] = ("time_s", np.zeros(t.size))
ds = xr.Dataset(v, coords={"time_s": t}, attrs={"machine": "m"})
p = run_figure(ds, sys.argv[1], title="load_step: " + "a long description of the run " * 8)
im = np.asarray(Image.open(p).convert("L"))
band = im[: int(0.08 * im.shape[0])]  # the title's rows, above the axes
at_edge = (band[:, :6] < 250).any() or (band[:, -6:] < 250).any()
print(Image.open(p).size, "matplotlib.pyplot" in sys.modules, (band < 128).any(), at_edge, len(draws))
"""


def test_the_run_figure_is_drawn_without_pyplot_at_the_figure_s_own_size(tmp_path):
    # simulate's one figure (a short command): no pyplot import, one layout pass, one draw (no bbox_inches="tight"
    # pass, no layout engine left that makes savefig draw twice); the image is the figure's size at 110 dpi
    # (11 in x 8.5 in), a long title wrapped inside it
    import subprocess
    import sys

    r = subprocess.run(
        [sys.executable, "-c", _RUN_FIGURE, str(tmp_path / "run.png")], capture_output=True, text=True, check=True
    )
    size_w, size_h, pyplot, title_drawn, title_at_edge, n_draws = r.stdout.split()
    assert (size_w, size_h) == ("(1210,", "935)"), r.stdout
    assert pyplot == "False"
    assert n_draws == "1", r.stdout  # the figure is drawn once (the layout measures texts, it does not draw)
    assert title_drawn == "True" and title_at_edge == "False", r.stdout  # the long title wrapped, not cut off


@pytest.mark.parametrize("word", ["a", "m", "W", "0"])
def test_a_long_title_is_wrapped_inside_the_figure(word):
    # a figure written at its own size is not enlarged to its title: each line must fit the figure's width, whatever
    # its letters (measured on the canvas), and no word is lost
    from mobilecosim.plots._common import fit_suptitle, new_figure

    fig = new_figure((11, 8.5), dpi=110)
    text = "Coupled run: " + " ".join([word * 7] * 40) + "\nmachine 'm'"
    title = fit_suptitle(fig, text, fontsize=9.5)
    renderer = fig.canvas.get_renderer()
    assert title.get_text().split() == text.split()
    assert len(title.get_text().split("\n")) > 2  # wrapped
    for line in title.get_text().split("\n"):
        t = fig.text(0, 0, line, fontsize=9.5)
        assert t.get_window_extent(renderer).width <= (11.0 - 0.2) * fig.dpi, line
    short = fit_suptitle(new_figure((11, 8.5), dpi=110), "Coupled run: x\nmachine 'm'", fontsize=9.5)
    assert short.get_text() == "Coupled run: x\nmachine 'm'"  # a title that fits is left as it is
