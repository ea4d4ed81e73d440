"""Every name list of a kernel array matches the kernel's layout (size and index order).

The kernels address their arrays by index constants (engine ``C_*``, ``A_*``; circuit ``X_*``, ``U_*``, ``ACC_*``;
master ``RC_*``, ``EXT_*``, ``MA_*``); the Python side names the entries by lists. A list one entry short names
the entries after the gap wrongly (issue 19: 17 names per engine cylinder against 18 stored) and sizes arrays
wrongly where an array is sized from a list.
"""

from __future__ import annotations

import numpy as np
import pytest

from mobilecosim.cosim import kernel as CK
from mobilecosim.cosim import master as M
from mobilecosim.cosim import system as S
from mobilecosim.engine import kernel as EK
from mobilecosim.engine.engine import Engine
from mobilecosim.hydraulics import kernel as HK
from mobilecosim.hydraulics.circuit import Circuit


@pytest.fixture(scope="module")
def engines():
    return [Engine.from_set(name) for name in ("yanmar_4tnv98", "perkins_ad3152")]


def test_engine_state_names_match_state_size(engines):
    for eng in engines:
        n = eng.n_cylinders
        names = eng.state_names
        assert len(names) == EK.state_size(n), (n, len(names), EK.state_size(n))
        assert len(set(names)) == len(names)
        assert len(eng.initial_state()) == len(names)


def test_engine_cylinder_names_follow_the_c_constants(engines):
    """The name at the index the kernel uses for C_QB / C_DUR of the last cylinder is that entry's name."""
    for eng in engines:
        n = eng.n_cylinders
        names = eng.state_names
        base = EK.vol_base(2 + n)  # per-cylinder bookkeeping starts after all volumes
        last = n - 1
        assert names[base + last * EK.NC + EK.C_QB] == f"cyl{last}.q_burn_J_kg"
        assert names[base + last * EK.NC + EK.C_DUR] == f"cyl{last}.duration_rad"
        assert names[base + EK.C_P_REF] == "cyl0.p_ref_Pa"
        assert names[EK.vol_base(1) + EK.V_T] == "exhaust_manifold.T_K"


def test_engine_acc_names_match_the_kernel():
    assert len(S.ENGINE_ACC_NAMES) == EK.N_ACC
    assert S.ENGINE_ACC_NAMES[EK.A_STATUS] == "status"
    assert S.ENGINE_ACC_NAMES[EK.A_PUMP_WORK] == "pumping_work_J"
    assert S.ENGINE_ACC_NAMES[EK.A_BRAKE_WORK] == "brake_work_J"


def test_circuit_names_match_the_kernel():
    assert len(Circuit.state_names) == HK.N_X
    assert len(S.HYD_ACC_NAMES) == HK.N_ACC
    assert S.HYD_ACC_NAMES[HK.ACC_STATUS] == "status"
    assert S.HYD_ACC_NAMES[HK.ACC_US_CUT] == "underspeed_cut_1"
    # named circuit inputs: distinct slots inside the input vector
    slots = list(S.HYD_INPUTS.values())
    assert len(set(slots)) == len(slots)
    assert all(0 <= j < HK.N_U for j in slots)
    # recorded states address existing states
    assert all(0 <= r[1] < HK.N_X for r in S.HYD_RECORD)


def test_circuit_generated_name_lists_match_their_layouts():
    """The circuit's name lists generated from its netlist (states, outputs, netlist parameters) have one distinct
    name per entry of the arrays the kernel sizes with N_X, N_AUX, N_NET_P."""
    from mobilecosim.hydraulics import topology as T

    for names, size in (
        (T.STATE_NAMES, HK.N_X),
        (HK.AUX_NAMES, HK.N_AUX),
        (HK.NET_PARAM_NAMES, HK.N_NET_P),
    ):
        assert len(names) == size and len(set(names)) == size, (names, size)
    assert Circuit.state_names == T.STATE_NAMES
    assert HK.N_P == HK.P_NET0 + HK.N_NET_P and len(Circuit.from_sets().kernel_args()[0]) == HK.N_P
    assert sorted(T.PRESSURE_STATES + tuple(i for pair in T.MECH_PAIRS for i in pair)) == list(range(HK.N_X))


def test_master_record_columns_and_ext_slots():
    cols = M.Master.columns([], S.ENGINE_ACC_NAMES, S.HYD_ACC_NAMES)
    fixed = sorted(v for v in cols.values() if v < CK.RC_FIXED)
    assert fixed == list(range(CK.RC_FIXED))
    assert max(cols.values()) == CK.RC_FIXED + EK.N_ACC + HK.N_ACC - 1
    assert len(set(cols.values())) == len(cols)
    # every fixed override slot before the hydraulic inputs has exactly one destination name
    assert sorted(M.FIXED_DESTINATIONS.values()) == list(range(CK.EXT_HYD_U0))
    # the master accumulators all reach the Dataset attributes
    assert sorted(M.MASTER_ACC_ATTRS.values()) == list(range(CK.MA_SIZE))


def test_layout_names_refuses_a_gap_or_a_short_list():
    from mobilecosim.layouts import names_in_order

    assert names_in_order({1: "b", 0: "a"}, 2, "x") == ("a", "b")
    with pytest.raises(RuntimeError, match="x"):
        names_in_order({0: "a", 2: "c"}, 3, "x")
    with pytest.raises(RuntimeError, match="x"):
        names_in_order({0: "a", 1: "a"}, 2, "x")
    np.testing.assert_equal(len(names_in_order({}, 0, "x")), 0)
