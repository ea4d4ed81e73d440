"""`mobilecosim pump ...` and `mobilecosim hydraulics ...` commands. Each command parses, calls the public API of
mobilecosim.hydraulics on the pump and circuit of ``--machine`` and prints (JSON with --json). The fitting commands
write a new pump set where ``--out`` says, never into the package."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mobilecosim.cli._common import cli_errors, emit_json, load_machine, machine_option, output_path, print_table
from mobilecosim.units import BAR_PA

pump_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None)
MAP_SPEED_POINTS = 30  # speeds of the efficiency maps over the pump set's speed range
hyd_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None)


@pump_app.command("steady")
@cli_errors
def steady(
    p_ls: float = typer.Option(..., "--p-ls", help="load-sensing (load) pressure [bar]"),
    flow: float = typer.Option(..., "--flow", help="flow demand at the nominal margin [l/min]"),
    speed: float = typer.Option(..., "--speed", help="pump shaft speed [r/min]"),
    method: str = typer.Option("run", help="'run' (circuit run to steady state) or 'algebraic'"),
    machine: str = machine_option(),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
) -> None:
    """Steady operating point of the pump and LS circuit with a pressure-boundary load."""
    pt = load_machine(machine).circuit().steady_state(p_ls, flow, speed, method=method)
    d = pt.to_dict()
    if as_json:
        emit_json(d)
    else:
        print_table([{"quantity": k, "value": v} for k, v in d.items()], title="pump steady point")


@pump_app.command("check")
@cli_errors
def check(
    method: str = typer.Option("algebraic", help="steady points by 'algebraic' solve or 'run'"),
    machine: str = machine_option(),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Acceptance checks: steady points over the study grid (margin, flow, Eq. 5) and the PC cap at 3 speeds."""
    from mobilecosim.hydraulics.circuit import pc_cap_check, study_grid_check

    c = load_machine(machine).circuit()
    # the paper's grid, limited to the flows this pump can deliver at its highest speed and the grid's top pressure
    p_grid, q_grid = (5.0, 25.0, 50.0, 100.0, 150.0, 200.0, 250.0), (15.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0)
    q_max = c.max_flow_l_min(c.pump.speed_max_rpm, max(p_grid))
    speeds = [n for n in (1200.0, 1800.0, 2300.0) if c.pump.speed_min_rpm <= n <= c.pump.speed_max_rpm]
    d = {
        "study_grid": study_grid_check(
            c, p_ls_bar=p_grid, flow_l_min=tuple(q for q in q_grid if q <= q_max), method=method
        ),
        "pc_cap": [pc_cap_check(c, n) for n in speeds],
    }
    if as_json:
        emit_json(d)
    else:
        print_table([d["study_grid"]], title="study grid")
        print_table(d["pc_cap"], title="pressure compensator")


@pump_app.command("max-flow")
@cli_errors
def max_flow(
    speed: float = typer.Option(..., "--speed", help="pump shaft speed [r/min]"),
    p_ls: float = typer.Option(5.0, "--p-ls", help="load pressure [bar]"),
    machine: str = machine_option(),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Largest flow the pump delivers at full displacement at a speed (delivery = p_LS + margin)."""
    from mobilecosim.errors import check_range

    c = load_machine(machine).circuit()
    check_range("speed_rpm", speed, c.pump.speed_min_rpm, c.pump.speed_max_rpm, unit="r/min")
    check_range("p_ls_bar", p_ls, 0.0, 350.0, unit="bar")
    d = {"speed_rpm": speed, "p_ls_bar": p_ls, "max_flow_l_min": c.max_flow_l_min(speed, p_ls)}
    emit_json(d) if as_json else print_table([d])


@pump_app.command("maps")
@cli_errors
def maps(
    out: Path = typer.Option(Path("figures"), help="output folder for the PNG figures"),
    study: Optional[Path] = typer.Option(
        None, "--study", help="steady_map.nc of a study: draw its working points at the optimal speed on the maps"
    ),
    machine: str = machine_option(),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Efficiency maps (paper Figs. 11, 12) and the p_act surface with its data (Fig. 10) as PNG."""
    import numpy as np

    from mobilecosim.hydraulics.barrel import fit_from_piston_model
    from mobilecosim.hydraulics.pump import efficiency_maps, pack_loss
    from mobilecosim.plots.hydraulics import circuit_attrs, efficiency_maps_figure, pact_surface_figure
    from mobilecosim.studies.overlays import open_result, study_optimum_points

    out = output_path(out)
    pts = study_optimum_points(open_result(study, "steady-study file (--study)")) if study is not None else None
    mach = load_machine(machine)
    c = mach.circuit()
    m = efficiency_maps(
        pack_loss(c.pump, c.fluid), speed_rpm=np.linspace(c.pump.speed_min_rpm, c.pump.speed_max_rpm, MAP_SPEED_POINTS)
    )
    f1 = efficiency_maps_figure(
        m,
        out / "pump_eta_g_maps.png",
        points=pts,
        displacement_max_m3_rev=c.pump.displacement_max_m3_rev,
        attrs={"machine": mach.name, **circuit_attrs(c)},
        run_label=f"working points of {study.name}" if study is not None else "",
    )
    fit, data = fit_from_piston_model(c.pump, c.fluid, tuple(c.pump.pact_fit_degrees_1))
    f2 = pact_surface_figure(
        fit, data, out / "pump_pact_surface.png", c.pump.alpha_max_rad, attrs={"machine": mach.name, **circuit_attrs(c)}
    )
    summary = {
        "figures": [str(f1), str(f2)],
        "eta_g_max": {str(k): float(np.max(v["eta_g"])) for k, v in m.items()},
        "pact_fit_rms_bar": fit.rms_residual_Pa / BAR_PA,
        "pact_fit_max_bar": fit.max_residual_Pa / BAR_PA,
    }
    emit_json(summary) if as_json else print_table([{"k": k, "v": str(v)} for k, v in summary.items()])


@pump_app.command("fit-pact")
@cli_errors
def fit_pact(
    csv: Optional[Path] = typer.Option(
        None, help="measured p_act CSV (p_D_bar, alpha_frac, speed_rpm, p_act_bar); default: the piston-level model"
    ),
    out: Optional[Path] = typer.Option(None, help="write a pump parameter set with the fitted surface"),
    machine: str = machine_option(),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Fit the black-box barrel-torque surface p_act(p_D, alpha, n) (Eq. 3) to the piston-level model of the
    machine's pump set (or a CSV) and report its residuals; --out writes the pump set with the fitted surface."""
    from mobilecosim.hydraulics.barrel import fit_from_piston_model, fit_pact_surface, read_pact_csv

    out = output_path(out, kind="file") if out is not None else None
    c = load_machine(machine).circuit()
    deg = tuple(c.pump.pact_fit_degrees_1)
    if csv is None:
        fit, _ = fit_from_piston_model(c.pump, c.fluid, deg)
        src = "piston-level model (hydraulics.barrel)"
    else:
        fit = fit_pact_surface(
            *read_pact_csv(csv), degrees=deg, p_ref_Pa=c.pump.pact_fit_p_ref_Pa, n_ref_rpm=c.pump.pact_fit_n_ref_rpm
        )
        src = f"CSV {csv}"
    d = {
        "data": src,
        "degrees": list(fit.degrees),
        "n_points": fit.n_points,
        "rms_residual_bar": fit.rms_residual_Pa / BAR_PA,
        "max_residual_bar": fit.max_residual_Pa / BAR_PA,
        "coeffs_Pa": [float(v) for v in fit.coeffs_Pa],
    }
    if out is not None:
        new = c.pump.replace(
            pact_fit_coeffs_Pa=[float(v) for v in fit.coeffs_Pa],
            source=f"least-squares fit (mobilecosim pump fit-pact) to the {src} of this set: rms "
            f"{d['rms_residual_bar']:.3f} bar, max {d['max_residual_bar']:.3f} bar",
        )
        new.to_yaml(out)
        d["written"] = str(out)
    emit_json(d) if as_json else print_table([{k: (v if not isinstance(v, list) else len(v)) for k, v in d.items()}])


@pump_app.command("fit-losses")
@cli_errors
def fit_losses(
    csv: Path = typer.Option(..., help="ISO 4409 CSV: p_bar, speed_rpm, displacement_frac, flow_l_min, torque_Nm"),
    out: Optional[Path] = typer.Option(None, help="write a pump parameter set with the fitted loss coefficients"),
    machine: str = machine_option(),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Fit the pump loss coefficients to measured ISO 4409 data and report the residuals; --out writes the
    machine's pump set with the fitted coefficients."""
    from dataclasses import asdict

    from mobilecosim.hydraulics.pump import fit_loss_model, read_iso4409_csv

    out = output_path(out, kind="file") if out is not None else None
    c = load_machine(machine).circuit()
    fit = fit_loss_model(read_iso4409_csv(csv), c.pump, c.fluid)
    d = asdict(fit)
    if out is not None:
        src = (
            f"ISO 4409 fit (mobilecosim pump fit-losses) to {csv}: flow rms {fit.flow_rms_residual_l_min:.3g} "
            f"l/min, torque rms {fit.torque_rms_residual_Nm:.3g} N m"
        )
        new = c.pump.replace(
            source=src,
            leak_laminar_Cs_1=fit.Cs,
            compress_Vr_1=fit.Vr,
            torque_viscous_Cv_1=fit.Cv,
            torque_coulomb_Cf_1=fit.Cf,
            torque_hydrodynamic_Ch_1=fit.Ch,
            torque_constant_Nm=fit.Tc_Nm,
        )
        new.to_yaml(out)
        d["written"] = str(out)
    emit_json(d) if as_json else print_table([{"coefficient": k, "value": v} for k, v in d.items()])


@hyd_app.command("step-test")
@cli_errors
def step_test_cmd(
    solver: str = typer.Option("default", help="default | extrapolated | rosenbrock_euler | ros2 | euler | reference"),
    dt: Optional[float] = typer.Option(None, "--dt", help="fixed step [s] (default: the circuit's; 8e-8 for euler)"),
    t_end: float = typer.Option(0.5, "--t-end", help="scenario end [s] (events at 0.05, 0.2, 0.35)"),
    plot: Optional[Path] = typer.Option(None, help="write the time histories to this PNG"),
    machine: str = machine_option(),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Load and valve step test (+80 bar, valve halved, -120 bar) against the Radau reference."""
    from mobilecosim.errors import check_range
    from mobilecosim.hydraulics.steptest import step_test

    plot = output_path(plot, "--plot", kind="file") if plot is not None else None
    check_range("t_end", t_end, 0.01, 5.0, unit="s")
    r = step_test(solver=solver, dt_s=dt, t_end_s=t_end, circuit=load_machine(machine).circuit())
    if plot is not None:
        from mobilecosim.plots.hydraulics import step_test_figure

        step_test_figure(r, plot)
    d = {k: v for k, v in r.items() if not k.startswith("_")}
    if as_json:
        emit_json(d)
    else:
        print_table([{k: v for k, v in d.items() if not isinstance(v, dict)}], title="step test")
