"""A paced run of a scenario or a working cycle with the machine on a CAN bus (docs/realtime.md).

:func:`run_realtime` builds the coupled system of a machine (with the chosen hydraulic solver setting), the bus node
(:class:`~mobilecosim.realtime.node.MachineNode`) and the pacer, runs the scenario (the coupled system's ``simulate``)
or the cycle (:func:`mobilecosim.cycles.run.run_cycle`, the node wrapping the strategy block) through the one master
(the node is its first external block, so that each frame's work is the master's chunk between two of its
exchanges), and returns the record with the frame timings and the bus counters.

Solver settings (``solver``):

- ``adaptive``: the machine's circuit as its solver set has it (the extrapolated linearly implicit Euler redoes a
  step in ``switch_substeps_1`` sub-steps, and up to 64 when a filling node stiffens, when a non-smooth element
  switches or the Richardson estimate exceeds ``restep_tolerance_Pa``): the accurate setting, a variable number of
  re-steps per hydraulic step;
- ``bounded``: the same method without re-steps (``switch_substeps_1`` = 1, the parameter's own "1 = none") at the
  hydraulic step :data:`BOUNDED_HYD_DT_S`: every hydraulic step is one extrapolated step (three linear solves), a
  fixed number of them per master tick, so that the work per frame is fixed. Without re-steps the machine's own
  2.5e-4 s step fails in the first milliseconds of the dig cycle (the LS line filling from tank drives p_LS below
  zero); 1e-4 s runs it and meets the step test against the stiff reference (benchmarks/realtime.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from mobilecosim.errors import InputError
from mobilecosim.realtime import j1939 as J
from mobilecosim.realtime.node import MachineNode, limitable
from mobilecosim.realtime.pacing import Pacer

SOLVERS = ("adaptive", "bounded")
BOUNDED_HYD_DT_S = 1.0e-4  # hydraulic step of the bounded setting (module docstring): 20 steps per 2 ms tick
DEFAULT_FRAME_MS = 10.0


def with_solver(system, solver: str):
    """The coupled system with the hydraulic solver setting ``solver`` ('adaptive' as its machine has it,
    'bounded': no re-steps; module docstring)."""
    if solver not in SOLVERS:
        raise InputError(f"solver {solver!r} unknown; allowed: {', '.join(SOLVERS)}")
    if solver == "adaptive":
        return system
    from mobilecosim.cosim.system import CoupledSystem

    c = system.circuit
    cb = c.with_solver(c.solver.model_copy(update={"switch_substeps_1": 1.0}))
    out = CoupledSystem(
        system.engine,
        cb,
        system.governor,
        system.shaft,
        h_s=system.h,
        hyd_dt_s=BOUNDED_HYD_DT_S,
        ca_step_deg=system.ca_step_deg,
    )
    out._machine = system.machine.with_set("circuit", cb.circuit)
    return out


@dataclass
class RealtimeRun:
    """Result of :func:`run_realtime`: ``data`` (the record: traces over time_s, frame timings over frame, the
    summary in its attributes), ``summary`` (timing, bus counters and, for a cycle, the cycle's summary)."""

    data: xr.Dataset
    summary: dict

    @property
    def completed(self) -> bool:
        return bool(self.summary.get("completed", True))


def _is_cycle(source: str) -> bool:
    p = Path(str(source))
    if p.is_file():
        from mobilecosim.params.validation import read_yaml

        d = read_yaml(p, "scenario or cycle file")
        return isinstance(d, dict) and "segments" in d
    return True  # a name: a shipped cycle (load_cycle names the shipped ones otherwise)


def run_realtime(
    source,
    machine=None,
    *,
    strategy: str | None = None,
    duration_s: float | None = None,
    frame_ms: float = DEFAULT_FRAME_MS,
    rt_factor: float = 1.0,
    paced: bool = True,
    overrun: str = "catch_up",
    bus=None,
    solver: str = "adaptive",
    tsc1_timeout_s: float = J.TSC1_TIMEOUT_S,
    spool_commands: bool = False,
    live=None,
    system=None,
    extra_blocks=(),
    wait_controller_s: float | None = None,
) -> RealtimeRun:
    """Run ``source`` (a scenario YAML file, a cycle YAML file or a shipped cycle name) on ``machine`` paced to the
    wall clock in frames of ``frame_ms`` [ms] (``rt_factor`` simulated seconds per wall second; ``paced=False``: as
    fast as it goes, the same frames), the machine a node on ``bus`` (a spec of :func:`~mobilecosim.realtime.bus.
    open_bus` or an open python-can bus; None: no bus). ``strategy``: the cycle's own speed strategy (default
    constant:2200), the target a TSC1 request overrides; ``duration_s``: the run's simulated time (a cycle is
    repeated to fill it and cut there; default one pass of the cycle or the scenario's duration).
    ``extra_blocks``: more external blocks, driven after the node (e.g. an in-process controller on the same
    bus); ``wait_controller_s``: hold the start (the machine publishing its start state) until a first TSC1
    arrives, at most this long (InputError after it)."""
    from mobilecosim.cosim.system import CoupledSystem
    from mobilecosim.machine import Machine
    from mobilecosim.realtime.bus import close_bus, open_bus

    if not (math.isfinite(frame_ms) and 2.0 <= frame_ms <= 1000.0):
        raise InputError(f"frame_ms={frame_ms!r} ms outside [2, 1000] ms", key="frame_ms", value=frame_ms)
    if duration_s is not None and not (math.isfinite(duration_s) and duration_s > 0):
        raise InputError(
            f"duration_s={duration_s!r} s must be a positive number of seconds", key="duration_s", value=duration_s
        )
    if system is None:
        m = machine if isinstance(machine, Machine) else Machine.load(machine) if machine else Machine.load()
        system = CoupledSystem.from_machine(m)
    system = limitable(with_solver(system, solver))
    frame_s = frame_ms * 1e-3
    ticks = frame_s / system.h
    if abs(ticks - round(ticks)) > 1e-9 * ticks:
        raise InputError(
            f"frame_ms={frame_ms:g} ms must be a whole number of master steps ({system.h * 1e3:g} ms)",
            key="frame_ms",
            value=frame_ms,
        )
    pacer = Pacer(frame_s, rt_factor, overrun) if paced else None
    if pacer is None and overrun not in ("catch_up", "skip"):
        raise InputError(f"overrun={overrun!r} unknown; allowed: catch_up, skip")
    cycle = _is_cycle(source)
    own_bus = isinstance(bus, str) or bus is None
    can_bus = open_bus(bus) if own_bus else bus
    node: MachineNode | None = None
    common = dict(
        frame_s=frame_s,
        pacer=pacer,
        bus=can_bus,
        tsc1_timeout_s=tsc1_timeout_s,
        live=live,
        wait_controller_s=wait_controller_s,
    )
    try:
        if cycle:
            from mobilecosim.cycles.cycle import load_cycle
            from mobilecosim.cycles.run import nominal_time_s, run_cycle

            if spool_commands:
                raise InputError(
                    "spool commands over the bus apply to scenario runs (a cycle's operator sets the valve)"
                )
            cyc = load_cycle(source)
            cap = None
            if duration_s is not None:
                reps = max(cyc.repetitions, math.ceil(duration_s / nominal_time_s(cyc) * cyc.repetitions))
                cyc = cyc.model_copy(update={"repetitions": reps})
                cap = float(duration_s)

            def wrap(blocks):
                nonlocal node
                op, sb = blocks
                node = MachineNode(system, inner=sb, operator=op, **common)
                return [node, op, *extra_blocks]

            cr = run_cycle(cyc, strategy or "constant:2200", system=system, time_cap_s=cap, wrap_blocks=wrap)
            ds = cr.traces
            summary = {"kind": "cycle", **cr.summary}
            if duration_s is not None:
                # a run cut at --duration did not finish its (repeated) cycle: that is the request, not an event
                summary["completed"] = summary["event"] is None
        else:
            from mobilecosim.cosim.scenario import Scenario

            if strategy is not None:
                raise InputError("--strategy applies to cycles; a scenario has its own target-speed profile")
            sc = Scenario.from_yaml(source)
            if duration_s is not None:
                sc = sc.model_copy(update={"duration_s": float(duration_s)})
            node = MachineNode(system, spool_commands=spool_commands, **common)
            ds = system.simulate(sc, external=[node, *extra_blocks])
            fuel = float(ds["engine_acc_fuel_injected_kg"].values[-1]) if "engine_acc_fuel_injected_kg" in ds else None
            summary = {
                "kind": "scenario",
                "scenario": sc.name,
                "machine": system.machine.name,
                "completed": bool(ds.attrs.get("completed", 1)),
                "event": {k[6:]: v for k, v in ds.attrs.items() if k.startswith("event_")} or None,
                "run_time_s": float(ds.sizes["time_s"] * system.h),
                "fuel_g_total": fuel * 1e3 if fuel is not None else None,
            }
    finally:
        if own_bus:
            close_bus(can_bus)
    summary.update(
        {
            "solver": solver,
            "paced": bool(paced),
            "bus": bus if isinstance(bus, str) or bus is None else type(bus).__name__,
        }
    )
    if pacer is not None:
        summary["timing"] = pacer.summary()
    summary["j1939"] = node.counters() if node is not None else {}
    summary["tsc1_timeout_s"] = tsc1_timeout_s
    return RealtimeRun(_with_frames(ds, pacer, node, summary), summary)


def _with_frames(ds: xr.Dataset, pacer: Pacer | None, node: MachineNode | None, summary: dict) -> xr.Dataset:
    """The record with the frames (start time, TSC1 override and lateness over ``frame``; compute and overrun over
    ``frame_done``, the frames whose end was observed: every frame but the last) and the summary's figures as
    attributes."""
    out = ds.copy()
    if node is not None:
        out["frame_time_s"] = ("frame", np.frombuffer(node.frame_t, dtype=float).copy(), {"units": "s"})
        out["frame_override_1"] = (
            "frame",
            np.frombuffer(node.frame_override, dtype=np.int8).copy(),
            {"units": "1", "long_name": "1 while a TSC1 request was in force in the frame"},
        )
    if pacer is not None:
        lat = np.frombuffer(pacer.lateness_ns, dtype=np.int64).astype(float) * 1e-6
        comp = np.frombuffer(pacer.compute_ns, dtype=np.int64).astype(float) * 1e-6
        cpu = np.frombuffer(pacer.cpu_ns, dtype=np.int64).astype(float) * 1e-6
        over = np.frombuffer(pacer.overrun_flags, dtype=np.int8).astype(np.int8)
        out["frame_lateness_ms"] = (
            "frame",
            lat,
            {"units": "ms", "long_name": "release of the frame after its deadline"},
        )
        out["frame_compute_ms"] = (
            "frame_done",
            comp,
            {"units": "ms", "long_name": "wall time from the frame's release to the end of its work"},
        )
        out["frame_compute_cpu_ms"] = (
            "frame_done",
            cpu,
            {"units": "ms", "long_name": "CPU time of the run's thread over the frame's compute"},
        )
        out["frame_overrun_1"] = (
            "frame_done",
            over,
            {"units": "1", "long_name": "1: the frame's work ended after the next frame's deadline"},
        )
    flat = {}
    for k, v in summary.items():
        if isinstance(v, dict):
            for k2, v2 in v.items():
                if isinstance(v2, (int, float, str, bool)) and not isinstance(v2, bool):
                    flat[f"{k}_{k2}"] = v2
                elif isinstance(v2, bool):
                    flat[f"{k}_{k2}"] = int(v2)
        elif isinstance(v, bool):
            flat[k] = int(v)
        elif isinstance(v, (int, float, str)):
            flat[k] = v
    out.attrs.update({k: v for k, v in flat.items() if not (isinstance(v, float) and not math.isfinite(v))})
    return out
