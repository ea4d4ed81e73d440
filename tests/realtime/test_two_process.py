"""The closed loop between two processes on this machine (no kernel CAN device): the machine (`mobilecosim realtime`
on the dig cycle at the wall clock's pace, a loopback hub on python-can's serial interface) and the shipped example
controller (examples/bus_controller.py: the feed-forward strategy as a bus node sending TSC1). Nothing here depends
on timing: the TSC1 timeout is set to 1 s (this test is not about the timeout, tests/realtime/test_node.py is), so
that a controller held off by a loaded machine does not hand control back; the controller is in control (TSC1
accepted, the machine's targets are the controller's requests, not the machine's own 2200 r/min), the speed
follows them as the governor follows the same strategy in process, and the cycle runs to its end."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from mobilecosim.cycles.run import run_cycle

ROOT = Path(__file__).resolve().parents[2]
RT_FACTOR = "1"
OWN_TARGET_RPM = 2200.0  # the machine's own strategy (the default constant:2200)
SPEED_LSB_RPM = 0.125  # TSC1 requested speed resolution (SPN 898)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_controller_process_drives_the_machine_over_the_bus(tmp_path):
    port = _free_port()
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")])
    nc = tmp_path / "machine.nc"
    machine = subprocess.Popen(
        [sys.executable, "-m", "mobilecosim", "realtime", "dig_dump", "--bus", f"hub:{port}", "--rt-factor", RT_FACTOR]
        + ["--wait-controller", "120", "--tsc1-timeout-ms", "1000", "--json", "--out", str(nc)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        ctl = subprocess.run(
            [sys.executable, str(ROOT / "examples" / "bus_controller.py"), "--bus", f"tcp:127.0.0.1:{port}"]
            + ["--rt-factor", RT_FACTOR],
            capture_output=True,
            text=True,
            env=env,
            timeout=300,
        )
        if ctl.returncode != 0:
            machine.kill()
        out, err = machine.communicate(timeout=300)
    finally:
        if machine.poll() is None:
            machine.kill()
    assert ctl.returncode == 0, ctl.stderr[-2000:]
    assert machine.returncode == 0, err[-2000:]
    m, c = json.loads(out), json.loads(ctl.stdout)["controller"]
    assert m["completed"] and m["kind"] == "cycle"
    j = m["j1939"]
    assert j["accepted"] > 0 and j["override_frames"] > 0 and j["malformed"] == 0 and j["unknown_pgn"] == 0
    assert j["received_TSC1"] <= c["tsc1_sent"]
    assert c["received"]["EEC1"] > 0 and c["received"]["MC_LEVER"] > 0 and c["received"]["MC_HYD"] > 0
    ds = xr.open_dataset(nc)
    tgt, n = ds["target_speed_rpm"].values, ds["speed_rpm"].values
    per_frame = int(round(0.01 / float(ds.attrs["h_s"])))  # master ticks per 10 ms frame
    frame_over = ds["frame_override_1"].values == 1
    assert frame_over.sum() == j["override_frames"]
    over = frame_over[np.arange(tgt.size) // per_frame]
    # the wait for the controller makes its first request apply from the first frame
    assert over[0]
    # in override the targets are the controller's requests (the feed-forward speeds, below the machine's own
    # 2200 r/min), else the machine's own target (frames after a timeout, when the controller was late)
    lo, hi = c["requested_rpm_min"], c["requested_rpm_max"]
    assert np.all(tgt[over] >= lo - SPEED_LSB_RPM) and np.all(tgt[over] <= hi + SPEED_LSB_RPM)
    assert hi < OWN_TARGET_RPM
    assert np.all(tgt[~over] == OWN_TARGET_RPM)
    assert frame_over.all() and j["timeouts"] == 0
    # the speed follows: the governor's mean tracking error of the feed-forward target in process (2.3 % of the
    # mean target on this cycle), at most doubled by the request steps the bus delay bunches
    ref = run_cycle("dig_dump", "feed_forward").traces
    e_ref = np.abs(ref["speed_rpm"].values - ref["target_speed_rpm"].values).mean()
    assert np.abs(n - tgt).mean() < 2.0 * e_ref
