"""The simulated machine as a J1939 bus node, paced to the wall clock (docs/realtime.md).

:class:`MachineNode` is an external block of the coupled system's master (:mod:`mobilecosim.cosim.external`) with
the period of a frame (10 ms by default, five 2 ms master ticks). The master calls it at every frame boundary; there
it

1. publishes the machine's outputs at the end of the frame just computed (EEC1, the proprietary hydraulics and lever
   messages every 10 ms, EEC2 every 50 ms, LFE1 every 100 ms),
2. waits for the wall-clock deadline of the next frame (:class:`~mobilecosim.realtime.pacing.Pacer`),
3. reads what came in on the bus since the last frame (TSC1, the spool commands), applies J1939's TSC1 semantics
   (:class:`~mobilecosim.realtime.j1939.Tsc1Receiver`) and returns the governor's target for the frame: the
   machine's own target (its speed strategy, which the node wraps, or the scenario's target profile) unless a
   TSC1 speed request overrides it.

A torque limit in TSC1 limits the fuel: the governor's upper rack bound is lowered, for as long as the request is in
force, to the rack fraction whose full-load torque is the limit (:meth:`MachineNode.rack_limit`), so that the PI
governor with its anti-windup keeps running under the limit. The node writes the bound into the governor
parameters the master reads at each chunk (:class:`LimitableGovernor` keeps one array for them).
"""

from __future__ import annotations

import math
from array import array
from typing import Callable, Mapping

import numpy as np

from mobilecosim.control.governor import GP_UMAX, GP_UMIN, Governor
from mobilecosim.cosim.external import ExternalBlock
from mobilecosim.engine.kinematics import FOUR_PI
from mobilecosim.errors import InputError
from mobilecosim.realtime import j1939 as J
from mobilecosim.realtime.bus import recv_now
from mobilecosim.realtime.pacing import Pacer
from mobilecosim.units import BAR_PA, L_MIN_M3_S, RPM_RAD_S

# density of the Diesel fuel for the volumetric fuel rate of LFE1 (EN 590: 820-845 kg/m^3 at 15 degC; the middle)
FUEL_DENSITY_KG_M3 = 832.5
N_LEVERS = 4  # lever signals of MC_LEVER (the cycle's first four sections)


class LimitableGovernor(Governor):
    """A governor whose packed parameters are one array for the whole run (``gp``): the master reads it at every
    chunk, so that a bus node can lower the rack bound (a TSC1 torque limit) while the run goes on."""

    def __init__(self, params):
        super().__init__(params)
        self.gp = np.array(super().kernel_args(), dtype=float)
        self.rack_max_1 = float(self.gp[GP_UMAX])

    def kernel_args(self) -> np.ndarray:
        return self.gp


def limitable(system):
    """The coupled system with a :class:`LimitableGovernor` (same parameters, same results)."""
    if isinstance(system.governor, LimitableGovernor):
        return system
    return system.with_governor(LimitableGovernor(system.governor.params))


class MachineNode(ExternalBlock):
    """The machine's bus node and pacer as an external block (module docstring).

    ``system``: the coupled system (its governor a :class:`LimitableGovernor` for the torque limit); ``frame_s``:
    frame period [s]; ``pacer``: a :class:`Pacer` (None: unpaced, as fast as the model runs); ``bus``: a python-can
    bus (None: no bus); ``inner``: the strategy block whose target the node passes on (None: the target-speed
    profile, read through); ``operator``: the cycle's virtual operator (its section demands go out as levers);
    ``spool_commands``: the valve opening follows MC_CMD's SpoolCmd1 while it keeps coming (scenario runs);
    ``live(status)``: called about every ``live_every_s`` of simulated time with a dict (time_s, speed_rpm,
    p_delivery_bar, overruns, override)."""

    name = "bus"

    def __init__(
        self,
        system,
        *,
        frame_s: float = 0.01,
        pacer: Pacer | None = None,
        bus=None,
        inner: ExternalBlock | None = None,
        operator=None,
        tsc1_timeout_s: float = J.TSC1_TIMEOUT_S,
        spool_commands: bool = False,
        live: Callable[[dict], None] | None = None,
        live_every_s: float = 0.5,
        wait_controller_s: float | None = None,
    ):
        self.system, self.pacer, self.bus, self.inner, self.operator = system, pacer, bus, inner, operator
        self.period_s = float(frame_s)
        self.tsc1 = J.Tsc1Receiver(tsc1_timeout_s)
        self.live, self.live_every_s = live, float(live_every_s)
        if wait_controller_s is not None and (bus is None or not wait_controller_s > 0):
            raise InputError(f"wait_controller_s={wait_controller_s!r}: needs a bus and a positive time [s]")
        self.wait_controller_s = wait_controller_s
        gov = system.governor
        self._gp = gov.gp if isinstance(gov, LimitableGovernor) else None
        self._rack_max = float(gov.kernel_args()[GP_UMAX])
        self._rack_min = float(gov.kernel_args()[GP_UMIN])
        self.speed_lo_rpm, self.speed_hi_rpm = system.engine.speed_range_rpm
        ds = system.machine.datasheet
        self._curve = ds.full_load_curve() if ds is not None else None
        self.reference_torque_Nm = float(ds.max_torque_Nm) if ds is not None else None
        self.n_cyl = int(system.engine.params.n_cylinders_1)
        own = [
            "time_s",
            "speed_rad_s",
            "engine_torque_Nm",
            "fuel_kg_per_cyl_cycle",
            "rack_1",
            "circuit.p_D_Pa",
            "circuit.p_LS_Pa",
            "circuit.alpha_rad",
            "circuit_acc.valve_volume_m3",
            "p_load_Pa",
            "flow_demand_m3_s",
        ]
        self.spool_commands = bool(spool_commands)
        if inner is not None:
            outs = list(inner.outputs)
            if spool_commands:
                raise InputError(
                    "spool commands over the bus apply to scenario runs (a cycle's operator sets the valve)"
                )
        else:
            own.append("target_speed_rad_s")
            # the master copies target_speed_rad_s into the pump control's governor_target_rad_s (one path)
            outs = ["target_speed_rad_s"]
            if spool_commands:
                own.append("valve_opening_1")
                outs.append("valve_opening_1")
        names = list(dict.fromkeys([*own, *(inner.inputs if inner is not None else ())]))
        self.inputs = tuple(names)
        self.outputs = tuple(outs)
        self.record = ("override_1", "own_target_rad_s", "rack_limit_1")
        self.record_units = {"override_1": "1", "own_target_rad_s": "rad/s", "rack_limit_1": "1"}
        self._inner_inputs = tuple(inner.inputs) if inner is not None else ()
        self._frame = 0
        self._published = False
        self._v_prev: float | None = None
        self._t_live = -math.inf
        self._spool: tuple[float, float] | None = None  # (time [s], opening [-]) of the last MC_CMD
        # in the order sent at a frame end: EEC1 last, so that a controller that answers EEC1 has the frame's
        # other messages already
        self.sent = {m: 0 for m in ("MC_HYD", "MC_LEVER", "EEC2", "LFE1", "EEC1")}
        self.received: dict[str, int] = {}
        self.override_frames = 0
        # frames in override by how many TSC1 came since the frame before: none (the last request held: the
        # controller's answer came after the frame start), one, several (answers bunched after a delay)
        self.tsc1_per_frame = {"none": 0, "one": 0, "several": 0}
        self.frame_t = array("d")  # per frame: its start time [s] and 1 while a TSC1 request is in force
        self.frame_override = array("b")
        self.max_rack_limit_applied = None
        self._every = {m: max(1, round(J.PERIOD_S[m] / self.period_s)) for m in self.sent}

    # ---- the torque limit -------------------------------------------------------------------------------------
    def full_load_torque_Nm(self, speed_rpm: float) -> float | None:
        """The data sheet's full-load torque at ``speed_rpm`` [N m] (None without a data sheet)."""
        if self._curve is None:
            return None
        return float(self._curve.torque_Nm(min(max(speed_rpm, self.speed_lo_rpm), self.speed_hi_rpm)))

    def rack_limit(self, torque_limit_pct: float, speed_rpm: float) -> float:
        """The governor's upper rack bound [-] for a TSC1 torque limit [% of the reference torque] at
        ``speed_rpm``: the limit torque over the full-load torque at that speed (brake torque taken proportional
        to the fuel: with friction the brake torque under the bound stays at or below the limit), within the
        governor's own bounds."""
        t_full = self.full_load_torque_Nm(speed_rpm)
        if t_full is None or self.reference_torque_Nm is None:
            return self._rack_max
        lim = torque_limit_pct / 100.0 * self.reference_torque_Nm / t_full
        return min(max(lim, self._rack_min), self._rack_max)

    # ---- the block ------------------------------------------------------------------------------------------
    def start(self, t_s: float, values: Mapping[str, float]) -> dict[str, float]:
        if self.inner is not None:
            return dict(self.inner.start(t_s, {n: values[n] for n in self._inner_inputs if n in values}))
        out = {o: float(values[o]) for o in self.outputs if o in values}
        return out

    def step(self, t_s: float, values: Mapping[str, float]) -> dict[str, float]:
        if self.bus is not None:
            self._publish(values)
            if self._frame == 1 and self.wait_controller_s is not None:
                self._wait_for_controller(t_s, values)
        if self.pacer is not None:
            self.pacer.wait()
        n_before = self.tsc1.counters.accepted
        if self.bus is not None:
            self._poll(t_s)
        self.tsc1.update(t_s)
        if self.tsc1.active:
            n = self.tsc1.counters.accepted - n_before
            self.tsc1_per_frame["none" if n == 0 else "one" if n == 1 else "several"] += 1
        if self.inner is not None:
            out = dict(self.inner.step(t_s, {n: values[n] for n in self._inner_inputs}))
        else:
            out = {o: float(values[o]) for o in self.outputs}
        own = float(out["target_speed_rad_s"])
        target = own
        if self.tsc1.active:
            rpm = self.tsc1.target_rpm(own / RPM_RAD_S)
            target = min(max(rpm, self.speed_lo_rpm), self.speed_hi_rpm) * RPM_RAD_S
            self.override_frames += 1
        out["target_speed_rad_s"] = target
        lim = self._rack_max
        if self.tsc1.active and self.tsc1.torque_limit_pct is not None:
            lim = self.rack_limit(self.tsc1.torque_limit_pct, float(values["speed_rad_s"]) / RPM_RAD_S)
        if self._gp is not None:
            self._gp[GP_UMAX] = lim
        if self.spool_commands:
            if self._spool is not None and t_s - self._spool[0] <= self.tsc1.timeout_s + 1e-12:
                out["valve_opening_1"] = self._spool[1]
        out["override_1"] = 1.0 if self.tsc1.active else 0.0
        self.frame_t.append(t_s)
        self.frame_override.append(1 if self.tsc1.active else 0)
        out["own_target_rad_s"] = own
        out["rack_limit_1"] = lim
        if self.live is not None and t_s - self._t_live >= self.live_every_s - 1e-9:
            self._t_live = t_s
            self.live(
                {
                    "time_s": t_s,
                    "speed_rpm": float(values["speed_rad_s"]) / RPM_RAD_S,
                    "p_delivery_bar": float(values["circuit.p_D_Pa"]) / BAR_PA,
                    "overruns": self.pacer.n_overruns if self.pacer is not None else 0,
                    "override": self.tsc1.active,
                }
            )
        return out

    # ---- the bus ----------------------------------------------------------------------------------------------
    def _send(self, name: str, values: dict) -> None:
        import can

        cid, data = J.encode(name, values)
        self.bus.send(can.Message(arbitration_id=cid, is_extended_id=True, data=data))
        self.sent[name] += 1

    def frame_values(self, values: Mapping[str, float]) -> dict[str, dict[str, float | None]]:
        """The signal values (DBC units) of the machine's messages for the signals ``values`` at a frame end."""
        n = float(values["speed_rad_s"]) / RPM_RAD_S
        t_eng = float(values["engine_torque_Nm"])
        t_ref = self.reference_torque_Nm
        t_full = self.full_load_torque_Nm(n)
        rack = float(values["rack_1"])
        pct = (lambda t: 100.0 * t / t_ref) if t_ref else (lambda t: None)
        fuel_kg_s = float(values["fuel_kg_per_cyl_cycle"]) * self.n_cyl * float(values["speed_rad_s"]) / FOUR_PI
        v = float(values["circuit_acc.valve_volume_m3"])
        q = 0.0 if self._v_prev is None else (v - self._v_prev) / self.period_s
        self._v_prev = v
        levers: list[float | None] = [None] * N_LEVERS
        op = self.operator
        if op is not None:
            cmd = op.cmd  # the operator's commanded section flows [m^3/s] of this exchange, by actuator
            for i, a in enumerate(op.acts[:N_LEVERS]):
                q_max = op.cycle.actuators[a].max_flow_l_min * L_MIN_M3_S
                levers[i] = 100.0 * min(max(cmd[a] / q_max, 0.0), 1.0)
        demand = max(float(values["flow_demand_m3_s"]), 0.0)
        return {
            "EEC1": {
                "EngTorqueMode": None,
                "DriversDemandEngPercentTorque": pct(rack * t_full) if t_full else None,
                "ActualEngPercentTorque": pct(t_eng),
                "EngSpeed": n,
                "SrcAddrssOfCtrllngDvcForEngCtrl": float(self.tsc1.source_address if self.tsc1.active else J.SA_ENGINE),
                "EngDemandPercentTorque": pct(rack * t_full) if t_full else None,
            },
            "EEC2": {
                "AccelPedalPos1": None,
                "EngPercentLoadAtCurrentSpeed": min(max(100.0 * t_eng / t_full, 0.0), 125.0) if t_full else None,
            },
            "LFE1": {
                "EngFuelRate": fuel_kg_s / FUEL_DENSITY_KG_M3 * 1e3 * 3600.0,
                "EngInstantaneousFuelEconomy": None,
            },
            "MC_HYD": {
                "DeliveryPressure": float(values["circuit.p_D_Pa"]) / BAR_PA,
                "LsPressure": float(values["circuit.p_LS_Pa"]) / BAR_PA,
                "SwashAngle": math.degrees(float(values["circuit.alpha_rad"])),
                "DeliveredFlow": max(q, 0.0) / L_MIN_M3_S,
            },
            "MC_LEVER": {
                "DemandFlow": demand / L_MIN_M3_S,
                "LoadPressure": float(values["p_load_Pa"]) / BAR_PA,
                **{f"Lever{i + 1}": x for i, x in enumerate(levers)},
            },
        }

    def _publish(self, values: Mapping[str, float]) -> None:
        f = self._frame
        self._frame += 1
        sig = self.frame_values(values)
        for name, every in self._every.items():
            if f % every == 0:
                self._send(name, sig[name])

    def _wait_for_controller(self, t_s: float, values) -> None:
        """Before the first frame: publish the start state every frame period until a TSC1 has come (it is then
        applied in the first frame), at most ``wait_controller_s`` of wall time."""
        import time

        t_end = time.monotonic() + self.wait_controller_s
        while self.tsc1.counters.received == 0:
            time.sleep(self.period_s)
            self._poll(t_s)
            if self.tsc1.counters.received:
                return
            if time.monotonic() > t_end:
                raise InputError(
                    f"wait_controller_s={self.wait_controller_s:g} s: no TSC1 came on the bus (is the controller "
                    f"running and on the same bus?)"
                )
            self._frame = 0
            self._publish(values)

    def _poll(self, t_s: float) -> None:
        c = self.tsc1.counters
        while True:
            msg = recv_now(self.bus)
            if msg is None:
                return
            if not msg.is_extended_id or msg.is_error_frame or msg.is_remote_frame:
                c.malformed += 1
                continue
            d = J.decode(msg.arbitration_id, msg.data)
            if d is None:
                c.unknown_pgn += 1
                continue
            if len(msg.data) < J.message(d.name).length:
                c.malformed += 1
                continue
            self.received[d.name] = self.received.get(d.name, 0) + 1
            if d.name == "TSC1":
                if J.destination_of(msg.arbitration_id) not in (J.SA_ENGINE, 0xFF):
                    continue  # to another engine
                self.tsc1.receive(t_s, d)
            elif d.name == "MC_CMD":
                c.not_available += len(d.not_available)
                c.out_of_range += len(d.out_of_range)
                x = d.values.get("SpoolCmd1")
                if x is not None:
                    self._spool = (float(t_s), x / 100.0)

    def counters(self) -> dict:
        """What the node sent and received, and the TSC1 receiver's counters."""
        return {
            **{f"sent_{k}": v for k, v in self.sent.items()},
            **{f"received_{k}": v for k, v in self.received.items()},
            "override_frames": self.override_frames,
            **{f"override_frames_new_tsc1_{k}": v for k, v in self.tsc1_per_frame.items()},
            **self.tsc1.counters.as_dict(),
        }
