"""``mobilecosim realtime``: a scenario or a working cycle paced to the wall clock, the machine a J1939 node on a CAN
bus (docs/realtime.md)."""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from mobilecosim.cli._common import (
    EXIT_PHYSICAL_EVENT,
    emit_json,
    fail,
    in_user_words,
    machine_option,
    output_path,
    print_table,
)
from mobilecosim.errors import MobilecosimError


def realtime_cmd(
    source: str = typer.Argument(..., help="scenario YAML, cycle YAML or shipped cycle name (e.g. dig_dump)"),
    machine: str = machine_option(),
    duration: float = typer.Option(None, "--duration", help="simulated time [s] (a cycle is repeated to fill it)"),
    rt_factor: float = typer.Option(1.0, "--rt-factor", help="simulated seconds per wall-clock second"),
    frame_ms: float = typer.Option(10.0, "--frame-ms", help="frame period of simulated time [ms]"),
    bus: str = typer.Option("none", "--bus", help="none, virtual[:CH], socketcan:CH, hub:PORT, tcp:HOST:PORT, IF:CH"),
    strategy: str = typer.Option(None, "--strategy", help="the cycle's own speed strategy (default constant:2200)"),
    solver: str = typer.Option("adaptive", "--solver", help="hydraulic solver setting: adaptive or bounded"),
    overrun: str = typer.Option("catch_up", "--overrun", help="after an overrun: catch_up or skip"),
    tsc1_timeout_ms: float = typer.Option(50.0, "--tsc1-timeout-ms", help="TSC1 timeout [ms]"),
    wait_controller: float = typer.Option(
        None, "--wait-controller", help="hold the start until a first TSC1 comes, at most this long [s]"
    ),
    spool_commands: bool = typer.Option(False, "--spool-commands", help="scenario valve from MC_CMD SpoolCmd1"),
    no_pace: bool = typer.Option(False, "--no-pace", help="do not pace: run the frames as fast as the model goes"),
    out: Path = typer.Option(None, "--out", help="write the record (NetCDF, frame timings included) here"),
    as_json: bool = typer.Option(False, "--json", help="print the summary as JSON"),
    live: bool = typer.Option(True, "--live/--no-live", help="a live line on stderr while it runs"),
) -> None:
    """Run SOURCE paced to the wall clock in frames (inputs read at the frame start, outputs published at its end)
    with the frame timing recorded; on --bus the machine sends EEC1, EEC2, LFE1 and its hydraulics messages and
    obeys TSC1. Exit code 3 when the engine stalled or over-sped."""
    kw = dict(
        source=source,
        machine=machine,
        duration=duration,
        rt_factor=rt_factor,
        frame_ms=frame_ms,
        bus=bus,
        strategy=strategy,
        solver=solver,
        overrun=overrun,
        tsc1_timeout_ms=tsc1_timeout_ms,
        wait_controller=wait_controller,
        spool_commands=spool_commands,
        no_pace=no_pace,
        out=out,
        as_json=as_json,
        live=live,
    )
    try:
        completed = _realtime(**kw)
    except MobilecosimError as exc:  # one line naming the option the user typed (--rt-factor=0.0 ...), exit 2
        fail(str(in_user_words(exc, realtime_cmd, kw)))
    if completed is False:
        raise typer.Exit(EXIT_PHYSICAL_EVENT)


def _live_line(s: dict) -> None:
    sys.stderr.write(
        f"\rt={s['time_s']:8.2f} s  speed {s['speed_rpm']:7.1f} r/min  p_D {s['p_delivery_bar']:6.1f} bar  "
        f"overruns {s['overruns']:5d}  {'TSC1' if s['override'] else 'own '}"
    )
    sys.stderr.flush()


def _realtime(**kw) -> bool:
    from mobilecosim.errors import InputError

    out = output_path(kw["out"], "--out", kind="file") if kw["out"] is not None else None
    if not kw["tsc1_timeout_ms"] > 0:
        raise InputError(f"--tsc1-timeout-ms={kw['tsc1_timeout_ms']!r} ms must be > 0")
    from mobilecosim.realtime.run import run_realtime

    live = _live_line if kw["live"] and not kw["as_json"] else None
    try:
        res = run_realtime(
            kw["source"],
            kw["machine"],
            strategy=kw["strategy"],
            duration_s=kw["duration"],
            frame_ms=kw["frame_ms"],
            rt_factor=kw["rt_factor"],
            paced=not kw["no_pace"],
            overrun=kw["overrun"],
            bus=kw["bus"],
            solver=kw["solver"],
            tsc1_timeout_s=kw["tsc1_timeout_ms"] * 1e-3,
            spool_commands=kw["spool_commands"],
            wait_controller_s=kw["wait_controller"],
            live=live,
        )
    finally:
        if live is not None:
            sys.stderr.write("\n")
    if out is not None:
        from mobilecosim.cosim.recorder import write_netcdf

        write_netcdf(res.data, out)
    s = res.summary
    if kw["as_json"]:
        emit_json(s)
    else:
        keys = ("kind", "machine", "solver", "completed", "run_time_s", "fuel_g_per_cycle", "cycle_time_s")
        rows = [{"figure": k, "value": s[k]} for k in keys if k in s]
        rows += [{"figure": f"timing {k}", "value": v} for k, v in s.get("timing", {}).items()]
        rows += [{"figure": f"bus {k}", "value": v} for k, v in s.get("j1939", {}).items() if v]
        print_table(rows, title=f"realtime {kw['source']}")
        if out is not None:
            typer.echo(f"written: {out}")
    if not res.completed and s.get("event"):
        typer.echo(f"run did not complete: {s['event'].get('message', s['event'])}", err=True)
    return res.completed
