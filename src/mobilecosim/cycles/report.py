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
