"""`mobilecosim engine ...` commands: full-load curve, single operating points, calibration, figures.

Each command parses its options and calls the public API (:mod:`mobilecosim.machine`, :mod:`mobilecosim.engine`).
Every command takes ``--machine NAME_OR_FILE``; ``--set`` replaces the machine's engine set by another one.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mobilecosim.cli._common import cli_errors, emit_json, load_machine, machine_option, output_path, print_table

app = typer.Typer(no_args_is_help=True, rich_markup_mode=None)

_SET_HELP = "engine parameter set (shipped name or YAML path) instead of the machine's"
# short column headers of the human-readable full-load table (the JSON keeps the full names)
_SHORT = {
    "speed_rpm": "n r/min",
    "torque_Nm": "T N m",
    "power_kW": "P kW",
    "bsfc_g_kWh": "bsfc g/kWh",
    "soi_deg_btdc": "SOI deg",
    "fuel_mg_per_cycle": "fuel mg",
    "imep_bar": "imep bar",
    "pmax_bar": "pmax bar",
    "lambda": "lambda",
    "volumetric_efficiency": "vol.eff",
    "exhaust_temperature_K": "T_exh K",
}


def _short_rows(rows):
    return [{_SHORT.get(k, k): v for k, v in r.items()} for r in rows]


def _engine(machine: str, param_set: str | None, calibrated: bool = True):
    """(machine, engine) of a command: the machine's engine, or the given set."""
    from mobilecosim.engine import Engine

    m = load_machine(machine)
    return m, (Engine.from_set(param_set) if param_set else m.engine(calibrated=calibrated))


@app.command("full-load")
@cli_errors
def full_load(
    json_out: bool = typer.Option(False, "--json", help="print JSON instead of a table"),
    plot: Optional[Path] = typer.Option(None, "--plot", help="write the engine figures (PNG) into this folder"),
    ca_step: float = typer.Option(1.0, "--ca-step", help="inner crank-angle step [deg CA]"),
    machine: str = machine_option(),
    param_set: Optional[str] = typer.Option(None, "--set", help=_SET_HELP),
) -> None:
    """Full-load curve over the calibrated table speeds with the calibrated fuel curve and MBT SOI."""
    from mobilecosim.errors import check_range

    plot = output_path(plot, "--plot") if plot is not None else None
    m, eng = _engine(machine, param_set)
    check_range("ca_step_deg", ca_step, 0.05, 5.0, unit="deg CA")
    pts = eng.full_load(ca_step_deg=ca_step)
    rows = [p.to_dict(balance=False) for p in pts]
    if json_out:
        emit_json(rows)
    else:
        print_table(_short_rows(rows), title=f"full load, machine '{m.name}', engine set '{eng.params.name}'")
    if plot is not None:
        from mobilecosim.plots.engine import write_engine_figures

        files = write_engine_figures(eng, plot, full_load=pts, datasheet=m.datasheet)
        typer.echo("figures: " + ", ".join(str(f) for f in files), err=True)


@app.command("point")
@cli_errors
def point(
    speed: float = typer.Option(..., "--speed", help="engine speed [r/min]"),
    fuel: float = typer.Option(..., "--fuel", help="injected fuel [mg per cylinder and cycle]"),
    soi: Optional[float] = typer.Option(None, "--soi", help="start of injection [deg BTDC]; default: MBT table"),
    ca_step: float = typer.Option(1.0, "--ca-step", help="inner crank-angle step [deg CA]"),
    json_out: bool = typer.Option(False, "--json", help="print JSON instead of a table"),
    machine: str = machine_option(),
    param_set: Optional[str] = typer.Option(None, "--set", help=_SET_HELP),
) -> None:
    """One operating point run to cyclic convergence, with its energy balance per engine cycle [J]."""
    _, eng = _engine(machine, param_set)
    res = eng.run_point(speed, fuel, soi, ca_step)
    d = res.to_dict()
    if json_out:
        emit_json(d)
    else:
        print_table([{"quantity": k, "value": v} for k, v in d.items()], title="engine operating point")


@app.command("calibrate")
@cli_errors
def calibrate(
    out: Path = typer.Option(..., "--out", help="write the calibrated engine set here (YAML)"),
    machine: str = machine_option(),
    param_set: Optional[str] = typer.Option(
        None, "--set", help="start from this engine set instead of the machine's (or the one built from its data sheet)"
    ),
    table_step: float = typer.Option(100.0, "--table-step", help="speed step of the calibrated tables [r/min]"),
    name: Optional[str] = typer.Option(None, "--name", help="name of the written set (default: the engine's)"),
    json_out: bool = typer.Option(False, "--json", help="print the data-sheet check as JSON"),
    quiet: bool = typer.Option(False, "--quiet", help="no progress lines"),
) -> None:
    """Calibrate Watson duration, friction and the full-load fuel / MBT SOI tables against the machine's data
    sheet (paper sec. 2.1.1); write the new set to OUT and print the model against the data sheet."""
    from mobilecosim.engine import Engine
    from mobilecosim.engine.calibration import calibrate as run_cal
    from mobilecosim.engine.calibration import calibrated_params, datasheet_check
    from mobilecosim.errors import check_range

    target = output_path(out, kind="file")
    check_range("table_step_rpm", table_step, 10.0, 1000.0, unit="r/min")
    m, eng = _engine(machine, param_set, calibrated=False)
    log = None if quiet else (lambda s: typer.echo(s, err=True))
    _, res = run_cal(eng, m.datasheet, table_step_rpm=table_step, log=log or (lambda *_: None))
    new = calibrated_params(eng.params, res, name=name, origin=str(target))
    new.to_yaml(target)
    check = datasheet_check(Engine(new), m.datasheet)
    if json_out:
        emit_json({"written": str(target), **check})
        return
    rows = [{"figure": k, "value": v} for k, v in check.items() if not isinstance(v, list)]
    print_table(rows, title=f"engine set '{new.name}' against data sheet '{m.datasheet.name}'")
    if check["full_load_points"]:
        print_table(check["full_load_points"], title="full-load points of the data sheet")
    if check["bsfc_points"]:
        print_table(check["bsfc_points"], title="BSFC points of the data sheet (compared, not fitted)")
    typer.echo(f"calibrated set written to {target}")


@app.command("report")
@cli_errors
def report(
    out_dir: Path = typer.Option(Path("engine_report"), "--out", help="folder for the figures and full_load.json"),
    machine: str = machine_option(),
    param_set: Optional[str] = typer.Option(None, "--set", help=_SET_HELP),
) -> None:
    """Full-load table plus all engine figures (PNG), full_load.json and machine.json in one folder."""
    from mobilecosim.cli._common import to_json_text
    from mobilecosim.fileio import atomic_write_text
    from mobilecosim.plots.engine import write_engine_figures
    from mobilecosim.studies.report import write_machine_json

    out_dir = output_path(out_dir)
    m, eng = _engine(machine, param_set)
    pts = eng.full_load()
    rows = [p.to_dict(balance=False) for p in pts]
    print_table(_short_rows(rows), title=f"full load, machine '{m.name}', engine set '{eng.params.name}'")
    out_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out_dir / "full_load.json", to_json_text(rows))
    mj = write_machine_json(m, out_dir)
    files = write_engine_figures(eng, out_dir, full_load=pts, datasheet=m.datasheet)
    typer.echo("written: " + ", ".join(str(f) for f in [out_dir / "full_load.json", mj, *files]))


def _speed_list(text: str) -> list[float]:
    from mobilecosim.errors import InputError

    try:
        vals = [float(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise InputError(f"--speeds={text!r}: expected comma-separated speeds in r/min, e.g. 1200,1700,2200") from None
    if not vals:
        raise InputError(f"--speeds={text!r}: expected at least one speed in r/min")
    return vals


@app.command("part-load")
@cli_errors
def part_load(
    speeds: str = typer.Option("1200,1700,2200", "--speeds", help="comma-separated engine speeds [r/min]"),
    json_out: bool = typer.Option(False, "--json", help="print JSON instead of tables"),
    plot: Optional[Path] = typer.Option(None, "--plot", help="write engine_bsfc_vs_load.png into this folder"),
    machine: str = machine_option(),
    param_set: Optional[str] = typer.Option(None, "--set", help=_SET_HELP),
) -> None:
    """BSFC against load at fixed speeds (load characteristic): minimum BSFC, its load, rise to full load."""
    from mobilecosim.cli._common import list_in_user_words
    from mobilecosim.engine.part_load import part_load as run_part_load
    from mobilecosim.errors import InputError

    plot = output_path(plot, "--plot") if plot is not None else None
    _, eng = _engine(machine, param_set)
    vals = _speed_list(speeds)
    try:
        curves = run_part_load(eng, vals)
    except InputError as exc:
        raise list_in_user_words(exc, "--speeds", speeds, vals) from None
    if json_out:
        emit_json([c.to_dict() for c in curves])
    else:
        print_table([c.summary() for c in curves], title=f"BSFC vs load, engine set '{eng.params.name}'")
        for c in curves:
            print_table(
                [
                    {
                        k: r[k]
                        for k in (
                            "load",
                            "torque_Nm",
                            "bsfc_g_kWh",
                            "lambda",
                            "pmax_bar",
                            "burn_duration_deg",
                            "combustion_efficiency",
                            "indicated_efficiency",
                            "mechanical_efficiency",
                        )
                    }
                    for r in c.rows()
                ],
                title=f"{c.speed_rpm:g} r/min",
            )
    if plot is not None:
        from mobilecosim.plots.engine import part_load_figure

        fig = part_load_figure(curves, plot, engine_set=eng.params.name)
        typer.echo(f"figure: {fig}", err=True)


@app.command("map")
@cli_errors
def engine_map(
    out_dir: Path = typer.Option(..., "--out", help="folder for engine_map.nc and engine_map.png"),
    machine: str = machine_option(),
    param_set: Optional[str] = typer.Option(None, "--set", help=_SET_HELP),
    study: Optional[Path] = typer.Option(None, "--study", help="steady_map.nc of a study: draw its optima"),
    run: Optional[Path] = typer.Option(
        None, "--run", help="run.nc of `mobilecosim simulate`: draw the time spent at each point as a density"
    ),
    speed_step: float = typer.Option(
        100.0, "--speed-step", help="speed spacing of the map [r/min] (the fast path's 100 r/min shares its cache)"
    ),
    fuel_steps: int = typer.Option(
        10,
        "--fuel-steps",
        help="fuel levels per speed, 1/N .. 1 of full-load fuel (the fast path's 10 shares its cache)",
    ),
    json_out: bool = typer.Option(False, "--json", help="print JSON instead of a table"),
) -> None:
    """Fuel map over speed x brake torque up to full load (BSFC, fuel rate, efficiencies, air/fuel ratio, peak
    pressure, exhaust temperature) from the crank-angle model at the calibrated timing; NetCDF + iso-BSFC figure."""
    from mobilecosim.studies.engine_map import map_grid, run_engine_map

    out_dir = output_path(out_dir, "--out")
    m, eng = _engine(machine, param_set)
    speeds, fractions = map_grid(eng, speed_step_rpm=speed_step, fuel_steps=fuel_steps)
    log = None if json_out else (lambda i, n: typer.echo(f"  speed {i}/{n}", err=True))
    d = run_engine_map(
        eng,
        out_dir,
        speeds_rpm=speeds,
        fractions=fractions,
        study=study,
        run=run,
        progress=log,
        attrs=m.attrs() if param_set is None else None,
    )
    if json_out:
        emit_json(d)
    else:
        print_table(
            [{"figure": k, "value": v} for k, v in d.items() if k != "variables"],
            title=f"engine map, machine '{m.name}', engine set '{eng.params.name}'",
        )
        typer.echo("variables: " + ", ".join(d["variables"]))


@app.command("compare-map")
@cli_errors
def compare_map(
    map_file: str = typer.Option(..., "--map", help="measured map: shipped name or CSV file (docs/measured_maps.md)"),
    out_dir: Path = typer.Option(..., "--out", help="folder for compare_map.nc, .json, the report and the figures"),
    machine: str = machine_option(),
    param_set: Optional[str] = typer.Option(None, "--set", help=_SET_HELP),
    powers: Optional[str] = typer.Option(
        None,
        "--powers",
        help="constant-power levels [kW], comma-separated (default: 25, 50, 75 % of the map's largest full-load power)",
    ),
    json_out: bool = typer.Option(False, "--json", help="print the summary as JSON instead of the report"),
) -> None:
    """The engine model against a measured fuel map: BSFC error at every data cell (RMS and largest, overall and by
    load band), least BSFC, its load and the rise to full load per measured speed, BSFC along constant power; model
    beside measured. Writes NetCDF, JSON, a text report and four figures into OUT."""
    from mobilecosim.errors import InputError
    from mobilecosim.studies.compare_map import compare_map as run_compare

    out_dir = output_path(out_dir, "--out")
    levels = None
    if powers is not None:
        try:
            levels = [float(s) for s in powers.split(",") if s.strip()]
        except ValueError:
            raise InputError(f"--powers={powers!r}: expected comma-separated powers in kW, e.g. 10,20,30") from None
        if not levels or any(not (p > 0 and p < float("inf")) for p in levels):
            raise InputError(f"--powers={powers!r}: expected positive powers in kW, e.g. 10,20,30")
    try:
        res = run_compare(load_machine(machine), map_file, param_set=param_set, power_levels_kW=levels)
    except InputError as exc:
        raise exc.relabeled("--map") from None
    files = res.write(out_dir)
    if json_out:
        emit_json({**res.summary(), "files": [str(f) for f in files]})
    else:
        typer.echo(res.report_text(), nl=False)
        typer.echo("written: " + ", ".join(str(f) for f in files), err=True)


# ---- identify: engine parameters from a measured BSFC map -------------------------------------------------------


@app.command("identify")
@cli_errors
def identify(
    map_file: Path = typer.Option(..., "--map", help="measured map file (CSV with header, docs: measured maps)"),
    out: Path = typer.Option(..., "--out", help="write the identified, calibrated engine set here (YAML)"),
    machine: str = machine_option(),
    params: Optional[str] = typer.Option(
        None, "--params", help="comma-separated candidate parameters (default: all of engine.identify.CANDIDATES)"
    ),
    table_step: float = typer.Option(100.0, "--table-step", help="speed step of the written set's tables [r/min]"),
    name: Optional[str] = typer.Option(None, "--name", help="name of the written set (default: the engine's)"),
    max_minutes: Optional[float] = typer.Option(
        None, "--max-minutes", help="stop at the best iterate so far after this much model time [min]"
    ),
    json_out: bool = typer.Option(False, "--json", help="print the whole result as JSON"),
    quiet: bool = typer.Option(False, "--quiet", help="no progress lines"),
) -> None:
    """Identify uncertain engine parameters (smoke-limit loss, friction, burn-duration exponents, Woschni scale)
    from a measured BSFC map by weighted least squares, the engine calibrated to the machine's data sheet at every
    iterate; print the choice, the values with 95 % intervals, the correlations and the residual map; write the
    identified set to OUT (nothing else is written)."""
    from mobilecosim.errors import InputError, check_range
    from mobilecosim.studies import identify as ident

    target = output_path(out, kind="file")
    check_range("table_step_rpm", table_step, 10.0, 1000.0, unit="r/min")
    keys = tuple(ident.CANDIDATES) if params is None else tuple(k.strip() for k in params.split(",") if k.strip())
    for k in keys:
        if k not in ident.CANDIDATES:
            raise InputError(f"--params: unknown parameter '{k}'; allowed: {', '.join(ident.CANDIDATES)}")
    m, eng = _engine(machine, None, calibrated=False)
    if m.datasheet is None:
        raise InputError(f"--machine {machine}: the machine has no data sheet (identify calibrates to it)")
    data = ident.load_map_data(map_file)
    log = None if (quiet or json_out) else (lambda s: typer.echo(s, err=True))
    if max_minutes is not None:
        check_range("max_minutes", max_minutes, 0.1, 10000.0, unit="min")
    res = ident.identify(
        eng.params,
        m.datasheet,
        data,
        candidates=keys,
        max_seconds=None if max_minutes is None else 60.0 * max_minutes,
        log=log,
    )
    new = ident.identified_params(eng.params, m.datasheet, res, table_step_rpm=table_step, name=name)
    new.to_yaml(target)
    if json_out:
        emit_json({"written": str(target), **res.to_dict()})
        return
    idn = res.identifiability
    print_table(
        [
            {
                "parameter": k,
                "source value": res.source_values[k],
                "sensitivity sigma/scale": idn.sensitivity[k],
                "identified": "yes" if k in res.identified else "held: " + res.held.get(k, ""),
            }
            for k in idn.keys
        ],
        title="candidates (Jacobian at the source values; singular values "
        + ", ".join(f"{s:.3g}" for s in idn.singular_values)
        + ")",
    )
    print_table(
        [
            {
                "parameter": k,
                "value": res.values[k],
                "95% (Jacobian)": "{:.4g} .. {:.4g}".format(*res.jacobian_interval[k]),
                "95% (bootstrap)": "{:.4g} .. {:.4g}".format(*res.bootstrap_interval[k]),
            }
            for k in res.identified
        ],
        title=f"identified from '{res.map_name}': BSFC RMS {res.rms_before_pct:.2f} % -> {res.rms_after_pct:.2f} %, "
        f"max {res.max_before_pct:.1f} % -> {res.max_after_pct:.1f} %; rated BSFC "
        f"{res.rated_bsfc_deviation_pct:+.3f} % off the data sheet",
    )
    print_table(
        [
            {"": a, **{b: f"{res.correlation[i][j]:+.2f}" for j, b in enumerate(res.identified)}}
            for i, a in enumerate(res.identified)
        ],
        title="correlation of the estimates",
    )
    print_table(res.residuals, title="residual map (measured points inside full load)")
    typer.echo(f"identified set written to {target}")


@app.command("predict-map")
@cli_errors
def predict_map(
    map_file: Path = typer.Option(..., "--map", help="measured map of THIS machine's engine (name or CSV path)"),
    from_set: str = typer.Option(
        ..., "--from", help="engine set whose transferable (dimensionless) values are carried (e.g. from identify)"
    ),
    machine: str = machine_option(),
    json_out: bool = typer.Option(False, "--json", help="print the whole result as JSON"),
) -> None:
    """Cross-prediction: carry the transferable dimensionless parameters (smoke-limit loss, Chen-Flynn B, burn
    duration exponents) of another engine's set to this machine's engine, calibrate it to its own
    data sheet and compare with its measured map (RMS, max, per-speed minimum and rise, model beside measured)."""
    from mobilecosim.studies import identify as ident

    vals = ident.transferred_values(from_set)
    res = ident.predict_map(load_machine(machine), map_file, vals)
    if json_out:
        emit_json(res)
        return
    print_table([{"parameter": k, "value": v} for k, v in vals.items()], title=f"carried from '{from_set}'")
    print_table(
        res["per_speed"],
        title=f"predicted '{res['map']}': BSFC RMS {res['rms_pct']:.2f} % (data sheet only "
        f"{res['rms_data_sheet_only_pct']:.2f} %), max {res['max_signed_pct']:+.1f} %; rated BSFC "
        f"{res['rated_bsfc_deviation_pct']:+.3f} % off the data sheet",
    )
