"""An external machine controller on the CAN bus: the demand feed-forward speed strategy as a J1939 node that reads
the machine's lever and pressure messages (MC_LEVER, MC_HYD) and its engine speed (EEC1) and sends TSC1 speed
requests to the engine, in a process of its own (docs/realtime.md, "A closed loop over the bus").

Start the machine first (it opens a loopback hub on the port and waits for the first TSC1), then this controller:

    mobilecosim realtime dig_dump --bus hub:29536 --wait-controller 60 --json > machine.json
    python examples/bus_controller.py --bus tcp:127.0.0.1:29536 > controller.json

It serves until the machine has been silent for two seconds (the cycle ended), then releases the engine (one TSC1
with the override disabled) and prints what it sent and received as JSON.
"""

import argparse
import json
import sys

import mobilecosim as mc
from mobilecosim.errors import MobilecosimError
from mobilecosim.realtime.bus import close_bus, open_bus
from mobilecosim.realtime.controller import BusController

ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("--bus", default="tcp:127.0.0.1:29536", help="the bus (tcp:HOST:PORT of the machine's hub, ...)")
ap.add_argument("--strategy", default="feed_forward", help="a shipped speed strategy NAME[:PARAMS]")
ap.add_argument("--machine", default=None, help="the machine the strategy is prepared on (default: the paper's)")
ap.add_argument("--rt-factor", type=float, default=1.0, help="the machine's simulated seconds per wall second")
ap.add_argument("--connect-timeout", type=float, default=120.0, help="wait this long [s] for the machine's hub")
ap.add_argument("--torque-limit-pct", type=float, default=None, help="TSC1 torque limit [%% of reference torque]")
args = ap.parse_args()

try:
    system = mc.CoupledSystem.from_machine(mc.load_machine(args.machine) if args.machine else mc.load_machine())
    bus = open_bus(args.bus, connect_timeout_s=args.connect_timeout)
    try:
        ctl = BusController(
            args.strategy, system, bus, rt_factor=args.rt_factor, torque_limit_pct=args.torque_limit_pct
        )
        result = ctl.run()
    finally:
        close_bus(bus)
except MobilecosimError as exc:
    print(f"error: {exc}", file=sys.stderr)
    sys.exit(2)
print(json.dumps(result, indent=2))
