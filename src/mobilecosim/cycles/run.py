"""One cycle run: a strategy on a cycle on a machine, and what it reports (docs/cycles.md).

:func:`run_cycle` builds the virtual operator (:class:`~mobilecosim.cycles.operator.Operator`) and the strategy
block (:class:`~mobilecosim.cycles.strategies.StrategyBlock`) as external blocks of the coupled system's master,
starts from the system's steady start at the cycle's first instant (levers in neutral), runs until the operator
has finished the last segment (the cycle time is a result), and returns a :class:`CycleRun`: the traces, the
per-segment record and the summary (fuel per cycle and per hour, cycle time, volumes, fuel per load work, lowest
speed and droop, stall events, time with the LS margin short, peak delivery pressure and the time above the
pressure compensator's setting, the under-speed cut (largest, time active), and the energy account from fuel to
load work).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import xarray as xr
from pydantic import BaseModel, ConfigDict, Field

from mobilecosim.cosim.scenario import Scenario
from mobilecosim.cycles.cycle import Cycle, load_cycle
from mobilecosim.cycles.operator import Operator
from mobilecosim.cycles.strategies import UNDERSPEED_INPUT, Strategy, StrategyBlock, StrategyInputs, parse_strategy
from mobilecosim.errors import InputError
from mobilecosim.hydraulics import kernel as HK
from mobilecosim.units import BAR_PA, KW_W, L_MIN_M3_S, RPM_RAD_S

MARGIN_SHORT_BAR = 2.0  # time with the LS margin short by more than 2 bar
TIME_CAP_FACTOR = 6.0  # a run stops at this multiple of the cycle's nominal time (a cycle that cannot end)
TIME_CAP_MIN_S = 30.0
J_PER_KWH = 3.6e6


class AntiStall(BaseModel):
    """Anti-stall switches of a cycle run: the pump's torque limiter (``torque_limit_Nm``, or a power limit
    ``power_limit_kW`` set as P / omega; none = off) and the engine-speed-sensing under-speed cut (on/off).
    Applied through the circuit inputs ``pump_torque_limit_Nm`` and ``underspeed_cut_on_1`` (docs/cycles.md)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    torque_limit_Nm: float | None = Field(default=None, gt=0.0, le=5000.0)
    power_limit_kW: float | None = Field(default=None, gt=0.0, le=5000.0)
    underspeed: bool = False

    @classmethod
    def parse(cls, spec) -> "AntiStall | None":
        """From None, a mapping, an AntiStall or text ``torque_limit_Nm=180,underspeed=on`` (``off`` / ``none``:
        no anti-stall)."""
        from mobilecosim.params.validation import validate_mapping

        if spec is None or isinstance(spec, AntiStall):
            return spec
        if isinstance(spec, str):
            if spec.strip().lower() in ("off", "none", ""):
                return None
            d = {}
            for tok in spec.split(","):
                k, eq, v = tok.partition("=")
                if not eq:
                    raise InputError(
                        f"anti-stall '{spec}': write KEY=VALUE,... (torque_limit_Nm, power_limit_kW, underspeed=on|off)"
                    )
                v = v.strip()
                try:
                    d[k.strip()] = float(v)
                except ValueError:
                    d[k.strip()] = {"on": True, "off": False}.get(v.lower(), v)
            spec = d
        return validate_mapping(cls, spec, "anti-stall")

    def label(self) -> str:
        parts = []
        if self.torque_limit_Nm is not None:
            parts.append(f"torque_limit_Nm={self.torque_limit_Nm:g}")
        if self.power_limit_kW is not None:
            parts.append(f"power_limit_kW={self.power_limit_kW:g}")
        parts.append(f"underspeed={'on' if self.underspeed else 'off'}")
        return ",".join(parts)


@dataclass
class CycleRun:
    """Result of :func:`run_cycle`: ``summary`` (dict, engineering units in the names), ``segments`` (per segment
    record), ``traces`` (xarray Dataset over time_s) and ``account`` (the energy account [J])."""

    summary: dict
    segments: list[dict]
    traces: xr.Dataset
    account: dict = field(default_factory=dict)


def circuit_input_names(system) -> set[str]:
    """Names of the inputs (and aliases) the master accepts for the system's circuit."""
    x = np.zeros(len(system.circuit.state_names))
    u = np.zeros(HK.N_U)
    blk = system._circuit_block(x, u)
    return set(blk.input_index) | set(blk.input_alias)


def nominal_time_s(cyc: Cycle) -> float:
    """The cycle's time if every volume came at its demanded flow [s] (for the run's time cap)."""
    t = 0.0
    for seg in cyc.flat_segments():
        if seg.duration_s is not None:
            t += seg.duration_s
        else:
            t += max(
                m.volume_l * 1e-3 / max(cyc.flow_m3_s(a, m, 0.0), 1e-9)
                for a, m in seg.actuators.items()
                if m.volume_l is not None
            )
        t += cyc.operator.reaction_time_s
    return t


def run_cycle(
    cycle,
    strategy="constant:2200",
    machine=None,
    *,
    system=None,
    anti_stall=None,
    time_cap_s: float | None = None,
    label: str | None = None,
    wrap_blocks=None,
) -> CycleRun:
    """Run ``strategy`` (``NAME[:PARAMS]``, a :class:`Strategy` or a callable ``fn(StrategyInputs) -> rad/s``) on
    ``cycle`` (a shipped name, a YAML file or a :class:`Cycle`) on ``machine`` (name, file or Machine; default the
    paper's) or on a given coupled ``system``; ``anti_stall``: :class:`AntiStall` switches (or their text).

    The run ends when the operator has finished its last segment, when the engine stalls or over-speeds (a
    result: ``summary['completed']`` is False and ``summary['event']`` says what), or at ``time_cap_s``
    (default: TIME_CAP_FACTOR x the nominal time). ``wrap_blocks(blocks) -> blocks``: the external blocks the master
    drives, from the operator and the strategy block (e.g. a bus node that wraps the strategy block and paces the
    run, :mod:`mobilecosim.realtime`); default the two as they are."""
    from mobilecosim.cosim.system import CoupledSystem
    from mobilecosim.machine import Machine

    cyc = load_cycle(cycle)
    if system is None:
        m = machine if isinstance(machine, Machine) else Machine.load(machine) if machine else Machine.load()
        system = CoupledSystem.from_machine(m)
    cyc.check_machine(system)
    strat = parse_strategy(strategy)
    strat.prepare(system)
    asl = AntiStall.parse(anti_stall)
    inputs = circuit_input_names(system)
    op = Operator(cyc)
    sb = StrategyBlock(
        strat,
        circuit_inputs=inputs,
        torque_limit_Nm=asl.torque_limit_Nm if asl else None,
        power_limit_W=asl.power_limit_kW * KW_W if asl and asl.power_limit_kW else None,
        underspeed=asl.underspeed if asl else (False if UNDERSPEED_INPUT in inputs else None),
    )
    if asl is not None and sb.not_applied:
        raise InputError(
            f"anti-stall {asl.label()}: machine '{system.machine.name}' has no " + " and no ".join(sb.not_applied)
        )
    strat.reset()
    rated = system.rated_speed_rpm * RPM_RAD_S
    n0 = strat.start_speed_rad_s(StrategyInputs(0.0, 0.0, rated, 0.0)) / RPM_RAD_S
    cap = time_cap_s or max(TIME_CAP_FACTOR * nominal_time_s(cyc), TIME_CAP_MIN_S)
    sc = Scenario.from_dict(
        {
            "name": f"cycle {cyc.name}",
            "duration_s": min(cap, 3600.0),
            "target_speed_rpm": float(n0),
            "flow_demand_l_min": 0.0,
            "load_pressure_bar": 0.0,
        },
        origin=f"cycle {cyc.origin}",
    )
    blocks = [op, sb] if wrap_blocks is None else list(wrap_blocks([op, sb]))
    st = system.scenario_start(sc, blocks)
    mst = system.master(st.e0, st.x0, st.u0, pump=st.pump)
    res = mst.run(
        sc.duration_s,
        st.omega_start,
        st.profiles,
        rack0=st.rack0,
        omega_history_rad_s=st.omega0,
        external=blocks,
        external_started=True,
        until=lambda: op.done,
    )
    ds = system._derive(res.data)
    bal = system.energy_balance(
        ds,
        st.e0,
        res.final_state["engine"],
        st.x0,
        res.final_state["circuit"],
        st.omega_start,
        res.final_state["shaft"][0],
        pump=st.pump,
    )
    sections = section_account(ds, op.acts)
    summary, account = _summary(system, cyc, strat, asl, sb, op, ds, bal, sections, res, label)
    traces = _traces(ds, op.acts, summary)
    return CycleRun(summary, op.results(), traces, account)


def section_account(ds: xr.Dataset, acts: list[str]) -> dict:
    """Per section: delivered volume [m^3], load work p_i Q_i [J] and compensator throttling (p_L - p_i) Q_i [J],
    from the valve volume of each tick shared in proportion to the held section demands; plus the link to the
    circuit's own load work p_L Q (they must sum to it) and the flow-sharing shortfall [m^3]."""
    v = ds["hyd_acc_valve_volume_m3"].values
    dv = np.diff(np.concatenate([[0.0], v]))
    p_l = ds["ext_operator_p_load_Pa"].values
    d = np.array([ds[f"ext_operator_demand_{a}_m3_s"].values for a in acts])
    dsum = d.sum(axis=0)
    share = np.divide(d, dsum, out=np.zeros_like(d), where=dsum > 0.0)
    out = {}
    for i, a in enumerate(acts):
        p_i = ds[f"ext_operator_p_{a}_Pa"].values
        dvi = share[i] * dv
        out[a] = {
            "volume_m3": float(dvi.sum()),
            "load_work_J": float(np.sum(p_i * dvi)),
            "compensator_loss_J": float(np.sum((p_l - p_i) * dvi)),
        }
    w_load = float(ds["hyd_acc_load_work_J"].values[-1]) if v.size else 0.0
    split = sum(s["load_work_J"] + s["compensator_loss_J"] for s in out.values())
    h = float(ds.attrs["h_s"])
    short = np.maximum(dsum * h - dv, 0.0)
    return {
        "sections": out,
        "load_work_circuit_J": w_load,
        "valve_block_link_error_pct": 100.0 * abs(split - w_load) / max(abs(w_load), 1.0),
        "shortfall_m3": float(short[dsum > 0.0].sum()),
    }


def _summary(system, cyc, strat: Strategy, asl, sb, op: Operator, ds, bal, sec, res, label):
    h = float(ds.attrs["h_s"])
    n_ticks = ds.sizes["time_s"]
    t_end = n_ticks * h
    finished = bool(op.done)
    reps = cyc.repetitions
    fuel_kg = float(ds["engine_acc_fuel_injected_kg"].values[-1])
    fuel_g = fuel_kg * 1e3
    w_load_sections = sum(s["load_work_J"] for s in sec["sections"].values())
    speed = ds["speed_rpm"].values
    target = ds["target_speed_rpm"].values
    demand = ds["ext_operator_flow_demand_m3_s"].values
    margin_set = system.circuit.circuit.margin_setting_Pa / BAR_PA
    short = (demand > 0.0) & (ds["margin_bar"].values < margin_set - MARGIN_SHORT_BAR)
    delivered = {a: s["volume_m3"] * 1e3 for a, s in sec["sections"].items()}
    missed = {a: 0.0 for a in op.acts}
    for r in op.records:
        for a, v in r.missed_m3().items():
            missed[a] += v * 1e3
    ev = res.event
    cycle_time = t_end / reps
    pfig = system.delivery_pressure_figures(ds)
    cut = ds["hyd_acc_underspeed_cut_1"].values if "hyd_acc_underspeed_cut_1" in ds else np.zeros(n_ticks)
    acc = account_from(bal, sec)
    summary = {
        "strategy": label or strat.spec,
        "cycle": cyc.name,
        "machine": system.machine.name,
        "anti_stall": asl.label() if asl else "off",
        "completed": finished and ev is None,
        "event": ev.to_dict() if ev is not None else None,
        "fuel_g_per_cycle": fuel_g / reps,
        "cycle_time_s": cycle_time,
        "fuel_g_per_h": fuel_g / t_end * 3600.0,
        "cycles_per_h": 3600.0 / cycle_time,
        "fuel_g_total": fuel_g,
        "run_time_s": t_end,
        "repetitions": reps,
        "volume_delivered_l": sum(delivered.values()),
        "volume_missed_l": sum(missed.values()),
        "volume_delivered_by_actuator_l": delivered,
        "volume_missed_by_actuator_l": missed,
        "fuel_g_per_l_delivered": fuel_g / sum(delivered.values()) if sum(delivered.values()) > 0 else None,
        "flow_shortfall_l": sec["shortfall_m3"] * 1e3,
        "load_work_kJ": w_load_sections / 1e3,
        "fuel_g_per_kWh_load": fuel_g / (w_load_sections / J_PER_KWH) if w_load_sections > 0 else None,
        "min_speed_rpm": float(speed.min()),
        "max_droop_rpm": float(np.max(target - speed)),
        "stall_events": int(ev is not None and ev.kind == "stall"),
        "margin_short_time_s": float(short.sum() * h),
        "energy_balance_error_pct": float(bal["energy_balance_error_pct"]),
        "valve_block_link_error_pct": sec["valve_block_link_error_pct"],
        "idle_time_s": float(sum(r.duration_s for r in op.records if r.kind == "idle")),
        "p_delivery_peak_bar": pfig["p_delivery_peak_bar"],
        "p_delivery_above_pc_time_s": pfig["p_delivery_above_pc_time_s"],
        "pc_setting_bar": pfig["pc_setting_bar"],
        "underspeed_cut_max_1": float(cut.max()) if cut.size else 0.0,
        "underspeed_cut_time_s": float(np.count_nonzero(cut > 0.0) * h),
        "limits_applied": sb.applied,
        "wall_s": float(ds.attrs.get("wall_s", math.nan)),
    }
    return summary, acc


# the account's terms in the order of the chain from fuel to load work (label, key)
ACCOUNT_TERMS = (
    ("wall heat", "wall_heat"),
    ("exhaust", "exhaust"),
    ("manifold heat", "manifold_heat"),
    ("gas content change", "gas_content_change"),
    ("friction", "friction"),
    ("shaft kinetic change", "kinetic_change"),
    ("pump losses", "pump_loss"),
    ("pilot flow", "pilot"),
    ("oil storage change", "oil_storage"),
    ("margin loss", "margin_loss"),
    # the netlist's own sinks (kernel.ACC_NET_NAMES: the main relief valve's loss relief_loss_J -> relief_loss)
    *((n.removesuffix("_J").replace("_", " "), n.removesuffix("_J")) for n in HK.ACC_NET_NAMES),
)


def account_from(bal: dict, sec: dict) -> dict:
    """The energy account [J] from fuel to load work: engine losses by kind, shaft, pump, oil, margin loss (the
    circuit's valve loss), the netlist's own sinks (relief_loss: the main relief valve's), compensator throttling
    and load work per section; ``closure_error_pct`` is the coupled system's energy balance (fuel minus every sink,
    in percent of the fuel energy)."""
    acc = {
        "fuel": bal["energy_fuel_J"],
        "wall_heat": bal["energy_wall_heat_J"],
        "exhaust": bal["energy_exhaust_J"],
        "manifold_heat": bal["energy_manifold_heat_J"],
        "gas_content_change": bal["energy_gas_content_change_J"],
        "friction": bal["energy_friction_J"],
        "kinetic_change": bal["energy_kinetic_change_J"],
        "pump_loss": bal["energy_pump_loss_J"],
        "pilot": bal["energy_pilot_J"],
        "oil_storage": bal["energy_oil_storage_J"],
        "margin_loss": bal["energy_valve_loss_J"],
    }
    for n in HK.ACC_NET_NAMES:  # the netlist's own sinks (the relief valve's loss, ...)
        acc[n.removesuffix("_J")] = bal[f"energy_{n}"]
    for a, s in sec["sections"].items():
        acc[f"compensator_{a}"] = s["compensator_loss_J"]
        acc[f"load_{a}"] = s["load_work_J"]
    sinks = sum(v for k, v in acc.items() if k != "fuel")
    acc["sinks"] = sinks
    acc["closure_error_pct"] = 100.0 * abs(acc["fuel"] - sinks) / max(acc["fuel"], 1.0)
    acc["energy_balance_error_pct"] = bal["energy_balance_error_pct"]
    acc["engine_link_error_pct"] = bal["engine_link_error_pct"]
    acc["hydraulic_link_error_pct"] = bal.get("hydraulic_link_error_pct", 0.0)
    acc["valve_block_link_error_pct"] = sec["valve_block_link_error_pct"]
    return acc


TRACE_VARS = (
    "speed_rpm",
    "target_speed_rpm",
    "fuel_mg_per_cycle",
    "p_delivery_bar",
    "p_load_bar",
    "margin_bar",
    "flow_l_min",
    "pump_flow_l_min",
    "fuel_rate_g_s",
    "pump_torque_Nm",
    "engine_torque_Nm",
    "rack_1",
    "swash_fraction_1",
    "shaft_power_kW",
)


def _traces(ds: xr.Dataset, acts: list[str], summary: dict) -> xr.Dataset:
    """The traces a cycle study keeps (engineering units), with the demand and each section's flows."""
    # the variables are gathered first and the Dataset is built once (an assignment per variable merged it each
    # time: about a tenth of a 20 s cycle run's wall time)
    data = {v: ds[v].variable.copy() for v in TRACE_VARS if v in ds}
    if "hyd_acc_underspeed_cut_1" in ds:
        data["underspeed_cut_1"] = (
            "time_s",
            ds["hyd_acc_underspeed_cut_1"].values.copy(),
            {"units": "1", "long_name": "under-speed displacement cut (fraction of full displacement; 0 = none)"},
        )
    data["demand_flow_l_min"] = (
        "time_s",
        ds["ext_operator_flow_demand_m3_s"].values / L_MIN_M3_S,
        {"units": "l/min", "long_name": "operator's demanded flow (sum of the sections)"},
    )
    data["segment_1"] = (
        "time_s",
        ds["ext_operator_segment_1"].values,
        {"units": "1", "long_name": "index of the running segment"},
    )
    dq = ds["ext_operator_flow_demand_m3_s"].values
    q = ds["flow_l_min"].values
    for a in acts:
        d = ds[f"ext_operator_demand_{a}_m3_s"].values
        data[f"demand_{a}_l_min"] = ("time_s", d / L_MIN_M3_S, {"units": "l/min", "long_name": f"{a}: demanded"})
        share = np.divide(d, dq, out=np.zeros_like(d), where=dq > 0.0)
        data[f"flow_{a}_l_min"] = ("time_s", share * q, {"units": "l/min", "long_name": f"{a}: delivered (shared)"})
        data[f"p_{a}_bar"] = (
            "time_s",
            ds[f"ext_operator_p_{a}_Pa"].values / BAR_PA,
            {"units": "bar", "long_name": f"{a}: load pressure"},
        )
    out = xr.Dataset(data, coords={"time_s": ds["time_s"].variable.copy()})
    out.attrs = {k: v for k, v in ds.attrs.items() if isinstance(v, (str, int, float))}
    out.attrs["strategy"] = summary["strategy"]
    return out
