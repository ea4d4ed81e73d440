"""The machine as a J1939 node over python-can's in-process ``virtual`` bus, unpaced (the frames run as fast as
the model goes; nothing here depends on timing): a TSC1 speed request gives the same run as the same target step in
the scenario, one frame after it was sent; the timeout and an override-disabled message give control back; a torque
limit limits the fuel; malformed, out-of-range and not-available frames are counted and ignored.

The test's controller is an external block after the node in the same master (:class:`ScriptedController`): it
sends at its exchange at frame k, the node reads the bus at frame k + 1 (one frame, 10 ms, of bus delay)."""

from __future__ import annotations

import itertools

import can
import numpy as np
import pytest
import yaml

from mobilecosim.cosim.external import ExternalBlock
from mobilecosim.cosim.system import CoupledSystem
from mobilecosim.machine import Machine
from mobilecosim.realtime import j1939 as J
from mobilecosim.realtime.run import run_realtime

FRAME_S = 0.01
_channels = itertools.count()

SCENARIO = {
    "name": "rt_test",
    "description": "2000 r/min, 60 l/min at 150 bar",
    "duration_s": 1.5,
    "target_speed_rpm": 2000,
    "flow_demand_l_min": 60,
    "load_pressure_bar": 150,
}


class ScriptedController(ExternalBlock):
    """Sends, at each of its exchanges (every frame), the frames ``script(frame_index)`` returns."""

    name = "test_controller"
    period_s = FRAME_S
    inputs = ("time_s",)
    outputs = ()

    def __init__(self, channel, script):
        self.bus = can.Bus(interface="virtual", channel=channel, receive_own_messages=False)
        self.script = script
        self.sent = 0

    def step(self, t_s, values):
        for cid, data, ext in self.script(int(round(t_s / FRAME_S))):
            self.bus.send(can.Message(arbitration_id=cid, data=data, is_extended_id=ext))
            self.sent += 1
        return {}


def tsc1(mode, speed=None, torque=None):
    cid, data = J.encode(
        "TSC1",
        {"EngOverrideCtrlMode": mode, "EngRqedSpeed_SpeedLimit": speed, "EngRqedTorque_TorqueLimit": torque},
        source_address=J.SA_CONTROLLER,
        destination=J.SA_ENGINE,
    )
    return cid, data, True


@pytest.fixture(scope="module")
def system():
    return CoupledSystem.from_machine(Machine.load())


def scenario_file(tmp_path, **changes):
    p = tmp_path / f"sc_{len(list(tmp_path.iterdir()))}.yaml"
    p.write_text(yaml.safe_dump({**SCENARIO, **changes}))
    return p


def run_with(system, tmp_path, script, **kw):
    ch = f"mc_test_{next(_channels)}"
    node_bus = can.Bus(interface="virtual", channel=ch, receive_own_messages=False)
    ctl = ScriptedController(ch, script)
    try:
        res = run_realtime(
            scenario_file(tmp_path, **kw.pop("scenario", {})),
            system=system,
            paced=False,
            bus=node_bus,
            extra_blocks=[ctl],
            **kw,
        )
    finally:
        node_bus.shutdown()
        ctl.bus.shutdown()
    return res


def frames_of(ds):
    """Frame index of each tick (tick k belongs to frame k // 5)."""
    return np.arange(ds.sizes["time_s"]) // int(round(FRAME_S / float(ds.attrs["h_s"])))


def test_speed_request_is_the_target_step_one_frame_later(system, tmp_path):
    # TSC1 1600 r/min sent from frame 20 (t = 0.20 s) on; the node reads it at frame 21 (t = 0.21 s)
    res = run_with(system, tmp_path, lambda k: [tsc1(J.MODE_SPEED, 1600.0)] if k >= 20 else [])
    ds = res.data
    f = frames_of(ds)
    tgt = ds["target_speed_rpm"].values
    assert np.all(tgt[f < 21] == 2000.0)
    assert np.all(tgt[f >= 21] == 1600.0)
    # the same target as a step of the scenario's profile, between the ticks of 0.208 s and 0.210 s: same run
    ref = run_realtime(
        scenario_file(tmp_path, target_speed_rpm=[[0, 2000], [0.209, 2000], [0.209, 1600]]),
        system=system,
        paced=False,
    ).data
    np.testing.assert_array_equal(ds["target_speed_rpm"].values, ref["target_speed_rpm"].values)
    np.testing.assert_array_equal(ds["speed_rpm"].values, ref["speed_rpm"].values)
    # and the speed followed: the last 0.3 s average at the request within the governor's steady-state band
    # (PI: no steady error; the window spans whole engine cycles, so the firing ripple averages out)
    late = ds["time_s"].values >= 1.2
    assert abs(ds["speed_rpm"].values[late].mean() - 1600.0) < 0.005 * 1600.0
    c = res.summary["j1939"]
    assert c["accepted"] == c["received"] == 150 - 20 - 1  # sent at frames 20..149, the last one read after the run
    assert c["timeouts"] == 0 and c["received_TSC1"] == c["received"]
    # the node published EEC1 every frame, EEC2 every 5, LFE1 every 10
    assert c["sent_EEC1"] == 150 and c["sent_EEC2"] == 30 and c["sent_LFE1"] == 15


def test_timeout_and_release_return_control(system, tmp_path):
    def script(k):
        if 20 <= k < 50:
            return [tsc1(J.MODE_SPEED, 1600.0)]  # then silence: the timeout (50 ms) ends the override
        if 80 <= k < 100:
            return [tsc1(J.MODE_SPEED, 1700.0)]
        if k == 100:
            return [tsc1(J.MODE_DISABLED)]  # given up at once
        return []

    res = run_with(system, tmp_path, script)
    ds = res.data
    f = frames_of(ds)
    tgt = ds["target_speed_rpm"].values
    # last request read at frame 50 (t = 0.50 s); in force while t - 0.50 <= 0.05 s: frames 51..55; 56 is back
    assert np.all(tgt[(f >= 21) & (f <= 55)] == 1600.0)
    assert np.all(tgt[(f >= 56) & (f <= 80)] == 2000.0)
    assert np.all(tgt[(f >= 81) & (f <= 100)] == 1700.0)
    assert np.all(tgt[f >= 101] == 2000.0)  # the disabled message read at frame 101
    c = res.summary["j1939"]
    assert c["timeouts"] == 1 and c["released"] == 1
    assert np.array_equal(ds["ext_bus_override_1"].values == 1.0, tgt != 2000.0)


def test_torque_limit_limits_the_fuel(system, tmp_path):
    # from 1500 r/min a TSC1 asks for 2200 r/min: without a limit the governor accelerates at full rack; with a
    # torque limit above the load but below full load the rack is held at the limit's bound on the way up
    sc = {"target_speed_rpm": 1500, "duration_s": 1.5, "flow_demand_l_min": 40}
    t_ref = system.machine.datasheet.max_torque_Nm
    free = run_with(system, tmp_path, lambda k: [tsc1(J.MODE_SPEED, 2200.0)], scenario=sc).data
    # the load at the start (steady at 1500 r/min, the highest the pump's constant power asks for on the way up):
    # the first 0.02 s, before the speed has moved; the limit 20 % of the reference torque above it
    t_load = free["engine_torque_Nm"].values[free["time_s"].values < 0.02].mean()
    limit_pct = round(100.0 * t_load / t_ref + 20.0)
    res = run_with(system, tmp_path, lambda k: [tsc1(J.MODE_SPEED, 2200.0, float(limit_pct))], scenario=sc)
    assert res.completed
    ds = res.data
    rack, bound = ds["rack_1"].values, ds["ext_bus_rack_limit_1"].values
    f = frames_of(ds)
    assert np.all(rack[f >= 1] <= bound[f >= 1])  # the governor's output within the bound (from the first frame)
    held = (f >= 1) & (rack == bound)
    assert held.sum() > 50  # the bound binds on the way up (> 0.1 s)
    # the bound is the limit torque over the full-load torque at the frame's speed
    n = ds["speed_rpm"].values
    i = np.flatnonzero(held)[0]
    k0 = i - i % 5  # the tick of the frame start, whose speed the node read
    expect = limit_pct / 100.0 * t_ref / system.machine.datasheet.full_load_curve().torque_Nm(n[k0])
    assert bound[i] == pytest.approx(min(expect, 1.0), rel=1e-12)
    # brake torque under the bound at or below the limit (rack proportional to full-load torque; friction only
    # lowers it): the mean over the ticks where it binds (firing ripple averaged over whole engine cycles)
    assert ds["engine_torque_Nm"].values[held].mean() <= limit_pct / 100.0 * t_ref
    # slower up, less fuel on the way
    t_up = ds["time_s"].values[np.argmax(n >= 2150.0)]
    t_up_free = free["time_s"].values[np.argmax(free["speed_rpm"].values >= 2150.0)]
    assert n.max() >= 2150.0 and t_up > t_up_free
    fuel = ds["engine_acc_fuel_injected_kg"].values
    fuel_free = free["engine_acc_fuel_injected_kg"].values
    j = np.argmax(ds["time_s"].values >= t_up_free)
    assert fuel[j] < fuel_free[j]


def test_bad_frames_are_counted_and_ignored(system, tmp_path):
    def script(k):
        if k != 10:
            return []
        ok_id, ok_data, _ = tsc1(J.MODE_SPEED, 1600.0)
        na_speed = bytes([0xC1, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF])  # speed control, speed not available
        oor_speed = bytes([0xC1, 0x00, 0xFB, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF])  # speed raw 0xFB00: above the range
        return [
            (0x123, ok_data, False),  # an 11-bit frame: not J1939
            (ok_id, ok_data[:4], True),  # a short TSC1
            (ok_id, na_speed, True),
            (ok_id, oor_speed, True),
            (0x18FEEE00, bytes(8), True),  # a PGN the DBC does not know
            tsc1(J.MODE_TORQUE, None, 30.0),  # torque control: not modelled
        ]

    res = run_with(system, tmp_path, script, scenario={"duration_s": 0.3})
    assert res.completed
    c = res.summary["j1939"]
    assert c["malformed"] == 2 and c["unknown_pgn"] == 1 and c["unsupported_mode"] == 1
    assert c["not_available"] >= 1 and c["out_of_range"] >= 1
    assert c["accepted"] == 0
    assert np.all(res.data["target_speed_rpm"].values == 2000.0)


def test_spool_command_sets_the_valve(system, tmp_path):
    def script(k):
        cid, data = J.encode("MC_CMD", {"SpoolCmd1": 80.0}, source_address=J.SA_CONTROLLER)
        return [(cid, data, True)] if 10 <= k < 20 else []

    res = run_with(system, tmp_path, script, scenario={"duration_s": 0.4}, spool_commands=True)
    ds = res.data
    f = frames_of(ds)
    opening = ds["ext_bus_valve_opening_1"].values
    # read at frames 11..20, held for the timeout after the last one (frames 21..25), then the scenario's valve
    assert np.all(opening[(f >= 11) & (f <= 25)] == 0.8)
    own = opening[f <= 10]
    assert np.all(opening[f >= 26] == own[0]) and own[0] < 0.8
    # the wider valve takes more flow
    q = ds["flow_l_min"].values
    assert q[(f >= 18) & (f <= 25)].mean() > q[f <= 10].mean()


def test_bounded_solver_and_bad_options(system, tmp_path):
    from mobilecosim.errors import InputError

    with pytest.raises(InputError, match="solver"):
        run_realtime(scenario_file(tmp_path), system=system, solver="fast")
    with pytest.raises(InputError, match="frame_ms"):
        run_realtime(scenario_file(tmp_path), system=system, frame_ms=3.0)
    with pytest.raises(InputError, match="rt_factor"):
        run_realtime(scenario_file(tmp_path), system=system, rt_factor=0.0)
    with pytest.raises(InputError, match="--bus nosuch"):
        run_realtime(scenario_file(tmp_path), system=system, bus="nosuch")
    res = run_realtime(scenario_file(tmp_path, duration_s=0.2), system=system, paced=False, solver="bounded")
    assert res.data.attrs["hyd_dt_s"] == pytest.approx(1e-4)
    assert res.completed
