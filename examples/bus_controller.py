"""An external machine controller on the CAN bus: the demand feed-forward speed strategy as a J1939 node that reads
the machine's lever and pressure messages (MC_LEVER, MC_HYD) and its engine speed (EEC1) and sends TSC1 speed
requests to the engine, in a process of its own (docs/realtime.md, "A closed loop over the bus").

On its own it starts the machine too (`mobilecosim realtime dig_dump` in a second process, on a loopback hub),
drives it through one dig cycle at the wall clock's pace and prints both sides' figures (the machine's record goes
to OUT/machine.nc):

    python examples/bus_controller.py [OUT]

Or start the machine yourself (it opens the hub and waits for the first TSC1) and join it:

    mobilecosim realtime dig_dump --bus hub:29536 --wait-controller 60
    python examples/bus_controller.py --bus tcp:127.0.0.1:29536

The controller serves until the machine has gone (its hub closed, or two seconds of silence), then releases the
engine (one TSC1 with the override disabled) where the bus is still there.
"""

import argparse
import json
import socket
import subprocess
import sys
from pathlib import Path

import mobilecosim as mc
from mobilecosim.errors import MobilecosimError
from mobilecosim.realtime.bus import close_bus, open_bus
from mobilecosim.realtime.controller import BusController

ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("out", nargs="?", default=None, help="folder for the machine's record (when this starts the machine)")
ap.add_argument("--bus", default=None, help="join a running machine: tcp:HOST:PORT of its hub (or another bus)")
ap.add_argument("--strategy", default="feed_forward", help="a shipped speed strategy NAME[:PARAMS]")
ap.add_argument("--machine", default=None, help="the machine (default: the paper's)")
ap.add_argument("--rt-factor", type=float, default=1.0, help="the machine's simulated seconds per wall second")
ap.add_argument("--connect-timeout", type=float, default=120.0, help="wait this long [s] for the machine's hub")
ap.add_argument("--torque-limit-pct", type=float, default=None, help="TSC1 torque limit [%% of reference torque]")
args = ap.parse_args()

machine_name = args.machine or "paper_yanmar_casappa"
proc = None
bus_spec = args.bus
if bus_spec is None:  # start the machine: the shipped command on a hub at a free port
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    out = Path(args.out or "bus_controller_output")
    out.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "mobilecosim", "realtime", "dig_dump", "--machine", machine_name]
    cmd += ["--bus", f"hub:{port}", "--wait-controller", "120", "--rt-factor", str(args.rt_factor)]
    cmd += ["--json", "--no-live", "--out", str(out / "machine.nc")]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    bus_spec = f"tcp:127.0.0.1:{port}"

try:
    system = mc.CoupledSystem.from_machine(mc.load_machine(machine_name))
    bus = open_bus(bus_spec, connect_timeout_s=args.connect_timeout)
    try:
        ctl = BusController(
            args.strategy, system, bus, rt_factor=args.rt_factor, torque_limit_pct=args.torque_limit_pct
        )
        result = {"controller": ctl.run()}
    finally:
        close_bus(bus)
except MobilecosimError as exc:
    print(f"error: {exc}", file=sys.stderr)
    if proc is not None:
        proc.kill()
    sys.exit(2)
if proc is not None:
    m_out, _ = proc.communicate(timeout=300)
    if proc.returncode != 0:
        print(f"error: the machine process ended with exit code {proc.returncode}", file=sys.stderr)
        sys.exit(proc.returncode)
    m = json.loads(m_out)
    result["machine"] = {
        k: m[k] for k in ("cycle", "strategy", "completed", "fuel_g_per_cycle", "cycle_time_s", "timing", "j1939")
    }
print(json.dumps(result, indent=2))
