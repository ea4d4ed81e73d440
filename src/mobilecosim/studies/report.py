"""Markdown reports: the steady-state study (headline numbers and the figures) and its sensitivity."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from mobilecosim.fileio import atomic_write_text

PAPER_HEADLINE = "variable speed reduces the overall specific fuel consumption by up to 10 %"
MAX_FAILURES_LISTED = 50  # failed tasks listed in report.md (all of them are in the summary)


def machine_section(machine) -> list[str]:
    """Markdown lines naming the machine of a result: name, content hash, every component's set and origin, and
    the file with the resolved machine (every parameter with value, source and set)."""
    L = [
        "## Machine",
        "",
        f"`{machine.name}` (content hash `{machine.content_hash()}`): {machine.description}",
        "",
        "| component | set | from |",
        "|---|---|---|",
    ]
    L += [f"| {r['component']} | `{r['set']}` | {r['origin']} |" for r in machine.summary()]
    L += ["", "Every parameter with its value, source and set: `machine.json` in this folder.", ""]
    return L


def write_machine_json(machine, out_dir: Path) -> Path:
    """Write the resolved machine as ``machine.json`` in ``out_dir`` (atomically)."""
    import json

    path = Path(out_dir) / "machine.json"
    atomic_write_text(path, json.dumps(machine.resolved(), indent=1, sort_keys=True))
    return path


def write_report(
    ds: xr.Dataset,
    head: dict,
    figs: dict[str, Path],
    out_dir: Path,
    *,
    timing: dict | None = None,
    check: dict | None = None,
    by_power: list[dict] | None = None,
    machine=None,
    failures: list[dict] | None = None,
) -> Path:
    """Write ``report.md`` (and, with ``machine``, ``machine.json``) in ``out_dir`` atomically; returns its path.
    ``failures``: the failed tasks (:func:`~mobilecosim.studies.steady_map.failed_tasks`), listed after the
    headline. The paper's own headline is quoted only for the paper's machine."""
    from mobilecosim.studies.config import is_paper_machine

    out_dir = Path(out_dir)
    L = [
        "# Steady-state fuel study",
        "",
        f"Method: **{ds.attrs.get('method', '?')}**; mobilecosim {ds.attrs.get('software_version', '?')}; "
        f"machine `{ds.attrs.get('machine', '?')}`: engine set `{ds.attrs.get('engine_set', '?')}`, "
        f"pump set `{ds.attrs.get('pump_set', '?')}`.",
        "",
        f"Grid: p_LS {ds.p_ls_bar.values.min():g}–{ds.p_ls_bar.values.max():g} bar ({ds.p_ls_bar.size} values) × "
        f"Q {ds.flow_l_min.values.min():g}–{ds.flow_l_min.values.max():g} l/min ({ds.flow_l_min.size} values); "
        f"speeds {ds.speed_rpm.values.min():g}–{ds.speed_rpm.values.max():g} r/min ({ds.speed_rpm.size} values); "
        f"margin {ds.attrs.get('margin_bar', '?')} bar.",
        "",
        "## Headline",
        "",
        "| figure | value |",
        "|---|---|",
    ]
    for k, v in head.items():
        L.append(f"| {k} | {v:.2f} |" if isinstance(v, float) else f"| {k} | {v} |")
    L.append("")
    if machine is not None and is_paper_machine(machine):
        L += [f"Paper (section 5): {PAPER_HEADLINE}.", ""]
    if failures:
        L += [
            f"**{len(failures)} tasks failed** (not counted as points a speed cannot serve; the study exits "
            "with code 1 unless `--allow-failed`):",
            "",
            "| p_LS [bar] | Q [l/min] | speed [r/min] | reason |",
            "|---|---|---|---|",
        ]
        L += [
            f"| {f['p_ls_bar']:g} | {f['flow_l_min']:g} | {f['speed_rpm']:g} | {f['reason']} |"
            for f in failures[:MAX_FAILURES_LISTED]
        ]
        if len(failures) > MAX_FAILURES_LISTED:
            L.append(f"| … | | | {len(failures) - MAX_FAILURES_LISTED} more (summary `failed_tasks`) |")
        L.append("")
    if by_power:
        keys = list(by_power[0])
        L += [
            "### Improvement by load power p_LS·Q (served points)",
            "",
            "| " + " | ".join(keys) + " |",
            "|" + "---|" * len(keys),
        ]
        for r in by_power:
            L.append(
                "| "
                + " | ".join(
                    f"{r[k]:.1f}" if isinstance(r[k], float) else ("–" if r[k] is None else str(r[k])) for k in keys
                )
                + " |"
            )
        L.append("")
    if timing:
        L += ["## Run", "", "| figure | value |", "|---|---|"]
        L += [f"| {k} | {v:.4g} |" if isinstance(v, float) else f"| {k} | {v} |" for k, v in timing.items()]
        L.append("")
    if check:
        L += ["## Fast path vs simulation (sampled points)", "", "| figure | value |", "|---|---|"]
        L += [
            f"| {k} | {v:.4g} |" if isinstance(v, float) else f"| {k} | {v} |"
            for k, v in check.items()
            if k != "points"
        ]
        L.append("")
    return _finish(L, figs, out_dir, machine)


def _finish(L: list[str], figs: dict[str, Path], out_dir: Path, machine) -> Path:
    """The machine section (and ``machine.json``), the figures, and ``report.md`` written atomically."""
    if machine is not None:
        L += machine_section(machine)
        write_machine_json(machine, out_dir)
    L += ["## Figures", ""]
    for name, p in figs.items():
        L += [f"### {name.replace('_', ' ')}", "", f"![{name}]({Path(p).name})", ""]
    path = Path(out_dir) / "report.md"
    atomic_write_text(path, "\n".join(L) + "\n")
    return path


def _fmt(v, digits: int = 2) -> str:
    if v is None:
        return "–"
    if isinstance(v, float):
        return "–" if v != v else f"{v:.{digits}f}"
    return str(v)


def _rejected_section(ds, summary: dict) -> list[str]:
    """The infeasible joint samples: the rule, the rejected trajectories and each infeasible run's values and
    reason (nothing when no trajectory was rejected and all requested were used)."""
    n_req = summary.get("morris_trajectories", 0)
    n_used = summary.get("morris_trajectories_used", 0)
    bad = summary.get("morris_rejected", [])
    if not n_req or (not bad and n_used >= n_req):
        return []
    L = [
        "## Infeasible joint samples",
        "",
        f"{summary['morris_trajectories_rejected']} trajectories rejected: a run of each could not be evaluated "
        "(the calibration finds no engine that meets the data sheet with those parameter values together, or no "
        "point is served); each was replaced by the next trajectory of the same design (acceptance-rejection "
        "sampling of the feasible domain, docs/theory/steady_study.md), so Morris' indices hold for the engines "
        "consistent with the data sheet.",
        "",
    ]
    if n_used < n_req:
        L += [
            f"**Only {n_used} of {n_req} trajectories are feasible** in the drawn design "
            f"({ds.attrs.get('morris_spares_per_trajectory', 0)} spare per trajectory): the indices rest on fewer "
            "trajectories than asked for.",
            "",
        ]
    if bad:
        names = list(bad[0]["values"])
        labels = dict(zip([str(n) for n in ds.parameter.values], [str(x) for x in ds.label.values]))
        nominal = dict(zip([str(n) for n in ds.parameter.values], ds.nominal_value.values))
        head = " | ".join(f"traj. {b['trajectory']} run {b['run']}" for b in bad)
        L += [f"| parameter | nominal | {head} |", "|---|---|" + "---|" * len(bad)]
        for n in names:
            L.append(f"| {labels[n]} | {nominal[n]:.4g} | " + " | ".join(f"{b['values'][n]:.4g}" for b in bad) + " |")
        L += ["", "Reasons:", ""]
        L += [f"- trajectory {b['trajectory']} run {b['run']}: {b['reason']}" for b in bad]
        L.append("")
    return L


def write_sensitivity_report(
    ds: xr.Dataset, summary: dict, figs: dict[str, Path], out_dir: Path, *, machine=None
) -> Path:
    """Write ``report.md`` of a sensitivity study in ``out_dir``: the steady study's headline (fast path, nominal
    machine) and beside it how far each assumption moves it (one-at-a-time table, top three, Morris screening,
    tornado figure); one report with both. With ``machine`` also ``machine.json``."""
    import json

    from mobilecosim.plots.sensitivity import figure_title

    out_dir = Path(out_dir)
    cfg = json.loads(ds.attrs["study_config"])
    f0 = summary["figure"]
    figs_all = list(ds.figure.values)
    L = [
        "# Steady-state fuel study: headline and its sensitivity",
        "",
        f"Fast path of the steady study (engine map + algebraic pump steady state); mobilecosim "
        f"{ds.attrs.get('software_version', '?')}; machine `{ds.attrs['machine']}`; ranges "
        f"`{ds.attrs['ranges_name']}`. Grid: p_LS {cfg['p_ls_min_bar']:g}–{cfg['p_ls_max_bar']:g} bar "
        f"({cfg['n_p_ls']}) × Q {cfg['flow_min_l_min']:g}–{cfg['flow_max_l_min']:g} l/min ({cfg['n_flow']}), "
        f"speeds {cfg['speed_min_rpm']:g}–{cfg['speed_max_rpm']:g} r/min every {cfg['speed_step_rpm']:g}; margin "
        f"{ds.attrs['margin_bar']:g} bar.",
        "",
        "## Headline (nominal machine)",
        "",
        "| figure | value |",
        "|---|---|",
    ]
    L += [f"| {figure_title(f)} | {summary['nominal'][f]:.2f} |" for f in figs_all]
    L += [
        "",
        "The same machine with its engine re-calibrated to its data sheet (no parameter changed) moves these "
        "figures by at most "
        f"{max(abs(v) for v in summary['nominal_recalibrated_change_pp'].values()):.2g} "
        "percentage points: the re-calibration itself does not move the answer.",
        "",
        "## How far each assumption moves it (one at a time)",
        "",
        "Each parameter is set to the low and the high end of its range, the others nominal. Engine sub-model "
        "parameters (marked re-cal.) are followed by re-calibration of the engine to the data sheet "
        "(`engine.calibration.calibrate`); ambient temperature changes the calibrated engine; pump, circuit and "
        "margin parameters leave the engine as calibrated. Sorted by the largest change of the "
        f"{figure_title(f0).replace(' [%]', '')}.",
        "",
    ]
    tags = [f for f in figs_all if f.endswith("_mean_pct")]
    hdr = (
        ["parameter", "range", "re-cal."]
        + [f"{figure_title(f).replace(' [%]', '')} low / high [%]" for f in tags]
        + ["largest change [pp]", "points served low / high [%]"]
    )
    L += ["| " + " | ".join(hdr) + " |", "|" + "---|" * len(hdr)]
    for r in summary["table"]:
        u = "" if r["unit"] in ("", "1") else f" {r['unit']}"
        cells = [
            r["label"],
            f"{r['low']:.3g} – {r['high']:.3g}{u} (nominal {r['nominal']:.3g})",
            "yes" if r["recalibrated"] else "no",
        ]
        cells += [f"{_fmt(r[f + '_low'])} / {_fmt(r[f + '_high'])}" for f in tags]
        cells += [
            _fmt(r["largest_change_pp"]),
            f"{_fmt(r['points_served_pct_low'], 1)} / {_fmt(r['points_served_pct_high'], 1)}",
        ]
        L.append("| " + " | ".join(cells) + " |")
    top = summary["top_three"]
    L += [
        "",
        f"**The three assumptions that move the {figure_title(f0).replace(' [%]', '')} most** (nominal "
        f"{summary['nominal'][f0]:.2f} %): "
        + "; ".join(
            f"{t['label']} ({_fmt(t['largest_change_pp'])} percentage points: {_fmt(t['low'])} % at the low end, "
            f"{_fmt(t['high'])} % at the high end)"
            for t in top
        )
        + ".",
        "",
    ]
    if "morris_mu_star" in ds:
        L += [
            "## Global screening (Morris)",
            "",
            f"{ds.attrs['morris_trajectories_used']} of {ds.attrs['morris_trajectories']} trajectories "
            f"({ds.attrs['morris_levels']} levels, seed {ds.attrs['morris_seed']}; SALib), all parameters varied "
            "together over their ranges; mu* = mean absolute elementary effect over the whole range, sigma its "
            "spread (interactions and non-linearity), in percentage points of the figure.",
            "",
            "| parameter | mu* ± 95 % [pp] | sigma [pp] | mu (signed) [pp] |",
            "|---|---|---|---|",
        ]
        ms = ds.morris_mu_star.sel(figure=f0).values
        for i in np.argsort(-ms):
            L.append(
                f"| {ds.label.values[i]} | {ms[i]:.2f} ± {float(ds.morris_mu_star_conf.sel(figure=f0)[i]):.2f}"
                f" | {float(ds.morris_sigma.sel(figure=f0)[i]):.2f} | {float(ds.morris_mu.sel(figure=f0)[i]):.2f} |"
            )
        L.append(f"\n(figure: {figure_title(f0)}; the NetCDF file holds the indices of every figure.)\n")
    elif summary.get("morris_trajectories", 0):
        n_used, n_req = summary.get("morris_trajectories_used", 0), summary["morris_trajectories"]
        L += [
            "## Global screening (Morris)",
            "",
            f"**No ranking: {n_used} of {n_req} trajectories are feasible** (Morris' indices need at least two); "
            "the runs that could not be evaluated, and why, are listed below. Ranges that reach values at which the "
            "engine cannot meet its data sheet make every trajectory that visits them infeasible.",
            "",
        ]
    L += _rejected_section(ds, summary)
    t = summary["timing"]
    L += ["## Run", "", "| figure | value |", "|---|---|"]
    L += [f"| {k} | {v:.4g} |" if isinstance(v, float) else f"| {k} | {v} |" for k, v in t.items()]
    L += ["", "## Sources of the ranges", "", "| parameter | key | range | source |", "|---|---|---|---|"]
    for i in range(ds.parameter.size):
        L.append(
            f"| {ds.label.values[i]} | `{ds.component.values[i]}.{ds.parameter.values[i]}` | "
            f"{ds.value.values[i, 0]:.3g} – {ds.value.values[i, 1]:.3g} {ds.unit.values[i]} | "
            f"{ds.source.values[i]} |"
        )
    L.append("")
    return _finish(L, figs, out_dir, machine)
