"""A shipped speed strategy as an external machine controller on the bus: it reads the machine's messages and sends
TSC1 speed requests to the engine (the controller side of the closed loop of docs/realtime.md).

:class:`BusController` keeps the last value of each signal it needs -- the engine speed (EEC1), the operator's
demanded flow (MC_LEVER), the LS pressure (MC_HYD) -- and, each time an EEC1 comes (every 10 ms, the last
message of a machine frame), calls the strategy (:class:`~mobilecosim.cycles.strategies.StrategyInputs` in SI, with the
controller's own clock as time) and sends TSC1 in speed control with the strategy's target. When it stops it sends
one TSC1 with the override disabled (J1939: a requester that gives up control sends at least one such message).
"""

from __future__ import annotations

import time

import can

from mobilecosim.cycles.strategies import StrategyInputs, parse_strategy
from mobilecosim.errors import InputError
from mobilecosim.realtime import j1939 as J
from mobilecosim.realtime.bus import recv_now
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S


class BusController:
    """``strategy`` (``NAME[:PARAMS]`` or a Strategy) as a bus node on ``bus``; ``system``: the coupled system the
    strategy is prepared on (its tables, limits); ``rt_factor``: simulated seconds per wall second of the machine
    (the strategy's time is the controller's clock times it); ``torque_limit_pct``: sent in TSC1 (None: not
    available, no limit)."""

    def __init__(self, strategy, system, bus, *, rt_factor: float = 1.0, torque_limit_pct: float | None = None):
        self.strategy = parse_strategy(strategy)
        self.strategy.prepare(system)
        self.strategy.reset()
        self.bus, self.rt_factor, self.torque_limit_pct = bus, float(rt_factor), torque_limit_pct
        self.speed_rad_s: float | None = None
        self.demand_m3_s = 0.0
        self.p_ls_Pa = 0.0
        self.sent: list[float] = []  # requested speeds [r/min], in the order sent
        self.received = {"EEC1": 0, "MC_LEVER": 0, "MC_HYD": 0}
        self._t0: float | None = None

    def handle(self, msg) -> bool:
        """One received frame; True when it was an EEC1 (a machine frame ended: time to send TSC1)."""
        if not msg.is_extended_id:
            return False
        d = J.decode(msg.arbitration_id, msg.data)
        if d is None or d.name not in self.received:
            return False
        self.received[d.name] += 1
        v = d.values
        if d.name == "EEC1" and "EngSpeed" in v:
            self.speed_rad_s = v["EngSpeed"] * RPM_RAD_S
            return True
        if d.name == "MC_LEVER" and "DemandFlow" in v:
            self.demand_m3_s = v["DemandFlow"] * L_MIN_M3_S
        if d.name == "MC_HYD" and "LsPressure" in v:
            self.p_ls_Pa = v["LsPressure"] * BAR_PA
        return False

    def request(self) -> float:
        """Call the strategy and send TSC1 (speed control); returns the requested speed [r/min]."""
        now = time.monotonic()
        if self._t0 is None:
            self._t0 = now
        t = (now - self._t0) * self.rt_factor
        inp = StrategyInputs(t, self.demand_m3_s, self.speed_rad_s or 0.0, self.p_ls_Pa)
        rpm = float(self.strategy(inp)) / RPM_RAD_S
        self.send_tsc1(J.MODE_SPEED, rpm)
        self.sent.append(rpm)
        return rpm

    def send_tsc1(self, mode: int, speed_rpm: float | None) -> None:
        """One TSC1 to the engine (DA 0x00) from the controller's address (0x27), highest override priority."""
        cid, data = J.encode(
            "TSC1",
            {
                "EngOverrideCtrlMode": mode,
                "EngRqedSpeedCtrlConditions": 0,
                "OverrideCtrlModePriority": 0,
                "EngRqedSpeed_SpeedLimit": speed_rpm,
                "EngRqedTorque_TorqueLimit": self.torque_limit_pct,
            },
            source_address=J.SA_CONTROLLER,
            destination=J.SA_ENGINE,
        )
        self.bus.send(can.Message(arbitration_id=cid, is_extended_id=True, data=data))

    def run(self, *, idle_end_s: float = 2.0, first_message_s: float = 60.0) -> dict:
        """Serve until the machine is silent for ``idle_end_s`` of wall time after it started (or never spoke
        within ``first_message_s``: InputError) or the bus closes; then release the engine (override disabled)
        where the bus is still there. Returns counts."""
        t_last = time.monotonic()
        started = False
        closed = False
        while True:
            try:
                msg = recv_now(self.bus)
                if msg is None:
                    wait = (idle_end_s if started else first_message_s) - (time.monotonic() - t_last)
                    if wait <= 0:
                        break
                    msg = self.bus.recv(timeout=min(wait, 0.05))
                    if msg is None:
                        continue
            except can.CanOperationError:  # the bus went away (the machine closed its hub at the end)
                closed = True
                break
            t_last = time.monotonic()
            started = True
            if self.handle(msg):
                self.request()
        if not started:
            raise InputError(f"no message from the machine within {first_message_s:g} s (is it on the same bus?)")
        if not closed:
            self.send_tsc1(J.MODE_DISABLED, None)
        return {
            "ended_by": "bus closed" if closed else f"machine silent for {idle_end_s:g} s",
            "strategy": self.strategy.spec,
            "tsc1_sent": len(self.sent),
            "received": dict(self.received),
            "requested_rpm_min": min(self.sent) if self.sent else None,
            "requested_rpm_max": max(self.sent) if self.sent else None,
        }
