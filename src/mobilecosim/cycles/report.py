"""The Markdown report of a cycle study: the cycle and its sources, the table, the energy account, the figures."""

from __future__ import annotations

from pathlib import Path

import xarray as xr

from mobilecosim.fileio import atomic_write_text

REPORT_COLUMNS = (
    ("strategy", "strategy", "{}"),
    ("fuel_g_per_cycle", "fuel/cycle [g]", "{:.2f}"),
    ("cycle_time_s", "cycle time [s]", "{:.2f}"),
    ("fuel_g_per_h", "fuel [g/h]", "{:.0f}"),
    ("fuel_vs_reference_pct", "fuel/cycle vs ref [%]", "{:+.1f}"),
    ("cycle_time_vs_reference_pct", "time vs ref [%]", "{:+.1f}"),
    ("fuel_g_per_kWh_load", "fuel/load work [g/kWh]", "{:.0f}"),
    ("volume_missed_l", "missed [l]", "{:.2f}"),
    ("fuel_g_per_l_delivered", "fuel/delivered [g/l]", "{:.2f}"),
    ("min_speed_rpm", "min speed [r/min]", "{:.0f}"),
    ("max_droop_rpm", "max droop [r/min]", "{:.0f}"),
    ("stall_events", "stalls", "{:.0f}"),
    ("margin_short_time_s", "margin short [s]", "{:.2f}"),
    ("p_delivery_peak_bar", "peak p_D [bar]", "{:.0f}"),
    ("p_delivery_above_pc_time_s", "p_D > PC [s]", "{:.2f}"),
    ("underspeed_cut_max_1", "under-speed cut max", "{:.2f}"),
    ("energy_balance_error_pct", "balance err [%]", "{:.3f}"),
    ("pareto", "Pareto", "{}"),
)


def _cell(fmt: str, v) -> str:
    if v is None:
        return "-"
    try:
        return fmt.format(v)
    except (TypeError, ValueError):
        return str(v)


def write_report(path, ds: xr.Dataset, summary: dict) -> Path:
    """Write report.md atomically."""
    import json

    cyc = json.loads(ds.attrs["cycle_content"])
    lines = [
        f"# Cycle study: {summary['cycle']} on machine '{summary['machine']}'",
        "",
        cyc.get("description", "").strip(),
        "",
        "Strategies are named without their parameters at the defaults (docs/cycles.md lists them; "
        "summary.json has the full names).",
        "",
        f"Reference: `{summary['reference_strategy']}`; anti-stall: {summary['anti_stall']}; "
        f"{summary['timing']['runs'] if 'timing' in summary else len(summary['table'])} runs.",
        "",
        "## Sources and assumptions of the cycle",
        "",
    ]
    lines += [f"- {s}" for s in cyc.get("sources", [])] + [f"- assumed: {s}" for s in cyc.get("assumptions", [])]
    lines += [
        "",
        "## Table",
        "",
        "| " + " | ".join(c[1] for c in REPORT_COLUMNS) + " |",
        "|" + "---|" * len(REPORT_COLUMNS),
    ]
    from mobilecosim.cycles.strategies import short_label

    for r in summary["table"]:
        lines.append(
            "| "
            + " | ".join(_cell(f, short_label(r[k]) if k == "strategy" else r.get(k)) for k, _, f in REPORT_COLUMNS)
            + " |"
        )
    if summary.get("bound"):
        lines += bound_section(summary)
    incomplete = [r for r in summary["runs"] if not r["completed"]]
    if incomplete:
        lines += ["", "Runs that did not complete the cycle:"]
        lines += [
            f"- `{r['strategy']}`: "
            + (r["event"]["message"] if r["event"] else f"not finished within {r['run_time_s']:g} s")
            for r in incomplete
        ]
    lines += [
        "",
        "## Energy account [kJ]",
        "",
        "From the fuel energy to the load work; every term is an accumulated balance of the coupled model "
        "(engine, shaft, circuit) or of the valve block's sections; the closure error is the fuel minus all "
        "sinks in percent of the fuel energy.",
        "",
    ]
    terms = [str(t) for t in ds.term.values]
    lines.append("| term | " + " | ".join(f"`{short_label(str(s))}`" for s in ds.strategy.values) + " |")
    lines.append("|---|" + "---|" * ds.sizes["run"])
    for j, t in enumerate(terms):
        lines.append(f"| {t} | " + " | ".join(f"{v / 1e3:.1f}" for v in ds.energy_J.values[:, j]) + " |")
    lines.append("| closure error [%] | " + " | ".join(f"{v:.3f}" for v in ds.account_closure_error_pct.values) + " |")
    outs = summary.get("outputs", {})
    if outs.get("figures"):
        lines += ["", "## Figures", ""] + [f"![{Path(f).stem}]({Path(f).name})" for f in outs["figures"]]
    lines += [
        "",
        "Definitions: docs/cycles.md (fuel per cycle = fuel over the run / repetitions; the cycle time is "
        "a result of the volume-given segments; droop = target minus measured speed; margin short = demand "
        "on and delivery minus load pressure more than 2 bar below the LS margin).",
        "",
    ]
    atomic_write_text(path, "\n".join(lines))
    return Path(path)


def bound_section(summary: dict) -> list[str]:
    """The report's lines on the bound: its figures, the re-simulation, every run's gap and share of the saving."""
    from mobilecosim.cycles.strategies import short_label

    b = summary["bound"]
    price = b.get("time_price_g_s")
    if b.get("max_time_s") is not None:
        prod = f"cycle time at most {b['max_time_s']:.2f} s (the constant highest speed's on the same plant)"
    else:
        prod = f"a price of {price:g} g per second of cycle time"
    lines = [
        "",
        "## The bound (fuel-optimal engine-speed trajectory)",
        "",
        f'Dynamic programming over the whole cycle on the quasi-static plant (docs/cycles.md, "The bound"): '
        f"speed grid {b['speed_step_rpm']:g} r/min in [{b['min_rpm']:g}, {b['max_rpm']:g}] r/min, stage "
        f"{b['stage_s']:g} s, torque reserve {b['torque_reserve_pct']:g} % of full load, end speed = start speed "
        f"({b['start_speed_rpm']:.0f} r/min), {prod}; computed in {b['wall_s']:.2f} s.",
        "",
        f"- bound: {b['fuel_g_per_cycle']:.2f} g per cycle in {b['cycle_time_s']:.2f} s; the constant highest speed "
        f"on the same plant {b['reference_fuel_g_per_cycle']:.2f} g in {b['reference_cycle_time_s']:.2f} s: "
        f"{b['fuel_vs_reference_pct']:+.1f} % is what engine-speed management can give on this plant.",
    ]
    if b.get("other_reserve_fuel_g_per_cycle") is not None:
        lines.append(
            f"- with a torque reserve of {b['other_reserve_pct']:g} % the bound is "
            f"{b['other_reserve_fuel_g_per_cycle']:.2f} g ({b['other_reserve_fuel_vs_reference_pct']:+.1f} %); a "
            f"run that uses more of the torque than a bound's reserve leaves can come below that bound."
        )
    if b.get("dual_fuel_g_per_cycle") is not None:
        lines.append(
            f"- dual bound (a lower bound of the constrained optimum on the grid): {b['dual_fuel_g_per_cycle']:.2f} g."
        )
    if "resimulated_fuel_g_per_cycle" in b:
        lines.append(
            f"- re-simulated (the trajectory as the speed schedule `schedule:bound` in the coupled model): "
            f"{b['resimulated_fuel_g_per_cycle']:.2f} g per cycle in {b['resimulated_cycle_time_s']:.2f} s "
            f"({b['resimulated_vs_bound_pct']:+.1f} % against the bound's own figure). The difference is the "
            f"plants': the coupled model's governor follows the schedule with its lag (the speed is below the "
            f"target while it accelerates), its engine runs on crank-angle cycles rather than the steady map, "
            f"and its pump and valve have dynamics the algebraic circuit has not."
        )
    lines += [
        f"- carried to the coupled model (the reference run times the bound's ratio to its reference on the "
        f"quasi-static plant): {b['cosim_equivalent_fuel_g_per_cycle']:.2f} g per cycle in "
        f"{b['cosim_equivalent_cycle_time_s']:.2f} s. Fuel per cycle and the saving reached are against the "
        f"optimal front at the run's own cycle time (a slower run is held to the optimum that may take as long); "
        f"fuel per hour and cycle time against the bound.",
        "",
        "| strategy | bound at its cycle time [g] | fuel/cycle vs bound [%] | fuel/h vs bound [%] "
        "| cycle time vs bound [%] | saving reached [%] |",
        "|---|---|---|---|---|---|",
    ]
    for r in summary["table"]:
        lines.append(
            f"| {short_label(r['strategy'])} | {_cell('{:.2f}', r.get('bound_at_own_time_g_per_cycle'))} | "
            f"{_cell('{:+.1f}', r.get('fuel_vs_bound_pct'))} | "
            f"{_cell('{:+.1f}', r.get('fuel_g_per_h_vs_bound_pct'))} | "
            f"{_cell('{:+.1f}', r.get('cycle_time_vs_bound_pct'))} | {_cell('{:.0f}', r.get('saving_reached_pct'))} |"
        )
    lines += [""]
    ref = next(r for r in summary["table"] if r["strategy"] == summary["reference_strategy"])
    for r in summary["table"]:
        if r["strategy"] == summary["reference_strategy"] or r.get("saving_reached_pct") is None:
            continue
        possible = 100.0 * (1.0 - r["bound_at_own_time_g_per_cycle"] / ref["fuel_g_per_cycle"])
        lines.append(
            f"- `{short_label(r['strategy'])}` reaches {r['saving_reached_pct']:.0f} % of the possible saving "
            f"({-r['fuel_vs_reference_pct']:.1f} % of {possible:.1f} % fuel per cycle at its cycle time, "
            f"{r['cycle_time_vs_bound_pct']:+.1f} % against the bound's)."
        )
    return lines
