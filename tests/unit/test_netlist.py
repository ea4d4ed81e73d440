"""The circuit kernel is generated from its netlist (issue 22): the generated regions of hydraulics/kernel.py and
topology.py are the generator's output for the shipped netlist, the layouts and name lists agree with it, and the
netlist's own parameters are packed and range-checked in the user's units."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mobilecosim.errors import InputError
from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics import solve_unrolled, topology
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.netlist import SHIPPED, generate, load_netlist, pack_netlist_params


@pytest.fixture
def net():
    return load_netlist(SHIPPED)  # a fresh copy: tests may change it


def test_shipped_kernel_and_layout_are_the_generators_output(net):
    texts = {"kernel": Path(K.__file__).read_text(), "topology": Path(topology.__file__).read_text()}
    for (f, tag), body in generate.regions(net).items():
        shipped = generate.extract(texts[f], tag)
        assert shipped and generate.same_code(shipped, body), (
            f"{f}.py [{tag}] is stale: run python -m mobilecosim.hydraulics.netlist.generate --write"
        )
    assert K.NETLIST == net["name"]


def test_layout_follows_the_netlist(net):
    b = generate.build(net)
    assert topology.N_X == len(net["order"]) == len(topology.STATE_NAMES) == len(set(topology.STATE_NAMES))
    for i, const in enumerate(net["order"]):
        assert getattr(topology, const) == i
    for n in net["nodes"]:
        assert topology.STATE_NAMES[getattr(topology, n["const"])] == n["state"]
        assert getattr(topology, n["const"]) in topology.PRESSURE_STATES
    assert len(topology.PRESSURE_STATES) == len(net["nodes"])
    assert K.N_AUX == len(K.AUX_NAMES) == len(net["outputs"])
    for i, o in enumerate(net["outputs"]):
        assert getattr(K, o["const"]) == i and K.AUX_NAMES[i] == o["name"]
    # the structured solve is generated for the pattern the generated right-hand side writes
    assert b.pattern == topology.JAC_PATTERN == solve_unrolled.PATTERN
    assert K.N_P == K.P_NET0 + K.N_NET_P == K.P_NET0 + len(K.NET_PARAM_NAMES)


def test_a_flow_enters_every_node_it_touches_with_opposite_signs(net):
    """Mass conservation of the assembly: a flow a -> b between two nodes appears as -q in node a's sum and +q in
    node b's (here: the valve D -> L, the LS orifice L -> LS)."""
    src = generate.render_rhs(net)
    assert "S_D = pump_Q - valve_Q" in src
    assert "S_L = valve_Q - load_Q - ls_orifice_Q" in src
    assert "S_LS = ls_orifice_Q + fc_Ar * fc_v" in src


def test_the_relief_line_is_one_more_flow_out_of_its_node(net):
    """The relief valve from D to tank is one instance line: without it the generated code has no relief flow;
    with it its flow leaves the delivery node (and nothing else), its partial joins the node's diagonal, no new
    Jacobian entry appears, and a parameter block of its own (three values + one derived) does, and so does its
    loss energy, an accumulator of the netlist (its integrand after the outputs)."""
    bare = load_netlist(SHIPPED)
    bare["instances"] = [i for i in bare["instances"] if i["type"] != "relief_valve"]
    bare["accumulators"] = [a for a in bare["accumulators"] if not a["integrand"].startswith("relief.")]
    base, src = generate.render_rhs(bare), generate.render_rhs(net)
    assert "relief_Q" not in base and "relief_Q" in src
    # 3 in its own code (zero while closed, its flow when open, its loss power), 1 in S_D
    assert "- pc_Qpa - relief_Q - fc_Ar * fc_v" in src and src.count("relief_Q") == 3 + 1
    assert "w[W_AUX + N_AUX + 0] = relief_P" in src and "acc[ACC_W_RELIEF] += wq * w[oa + N_AUX + 0]" in src
    assert "acc[" not in base.split("def accumulate_netlist")[1]
    assert 'ACC_NET_NAMES = ("relief_loss_J",)' in generate.render_kernel_consts(net)
    assert "ACC_NET_NAMES = ()" in generate.render_kernel_consts(bare)
    bad = load_netlist(SHIPPED)
    bad["accumulators"][0]["integrand"] = "relief.Z"
    with pytest.raises(ValueError, match="accumulator ACC_W_RELIEF integrates 'relief.Z', no output"):
        generate.render_rhs(bad)
    assert "pc_gpa - relief_dQ)" in src.replace("\n", " ").replace("  ", "")
    assert generate.build(bare).pattern == generate.build(net).pattern
    names = '("relief.p_crack_bar", "relief.override_bar", "relief.q_rated_l_min", "relief.area_gain",)'
    assert f"NET_PARAM_NAMES = {names}" in generate.render_kernel_consts(net)
    assert "NET_PARAM_NAMES = ()" in generate.render_kernel_consts(bare)


def test_instance_names_are_unique(net):
    net["instances"].append(dict(net["instances"][-1]))
    with pytest.raises(ValueError, match="instance name 'relief' twice"):
        generate.build(net)


def test_netlist_parameters_packed_in_si_and_range_checked(net):
    (line,) = [i for i in net["instances"] if i["type"] == "relief_valve"]
    line.update({"p_crack_bar": 350.0, "override_bar": 20.0, "q_rated_l_min": 250.0})
    c = Circuit.from_sets()
    p, _ = c.kernel_args()
    v = pack_netlist_params(net, p[K.P_K_OR], p[K.P_DP_TR])
    assert v.shape == (K.N_NET_P,) and np.array_equal(v, p[K.P_NET0 : K.N_P])  # what the circuit packs
    assert v[0] == 350e5 and v[1] == 20e5 and v[2] == pytest.approx(250e-3 / 60.0, rel=1e-15)
    # the derived area gain passes the rated flow at cracking + override (orifice law of fluid.orifice)
    from mobilecosim.hydraulics.fluid import orifice

    q, _, _ = orifice.py_func(p[K.P_K_OR], v[3] * 20e5, 370e5, p[K.P_DP_TR])
    assert q == pytest.approx(v[2], rel=1e-12)
    line["p_crack_bar"] = 5000.0
    with pytest.raises(InputError, match=r"relief\.p_crack_bar = 5000.0 bar; allowed 20\.\.700 bar"):
        pack_netlist_params(net, p[K.P_K_OR], p[K.P_DP_TR])
    del line["p_crack_bar"]
    with pytest.raises(InputError, match=r"relief\.p_crack_bar missing"):
        pack_netlist_params(net, p[K.P_K_OR], p[K.P_DP_TR])


def test_unknown_netlist_is_one_clear_error():
    with pytest.raises(InputError, match="netlist 'no_such' not found; shipped: excavator, ls_default"):
        load_netlist("no_such")
