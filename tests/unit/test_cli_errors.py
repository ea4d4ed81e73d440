"""User-facing CLI defects of issue 19, in process (typer's CliRunner, no subprocess): an output path of the wrong
kind, units swallowed in --help, list options named in the user's own key."""

from __future__ import annotations

import pytest
import typer
from typer.testing import CliRunner

from mobilecosim.cli import app

# every command that writes somewhere, with the other arguments it needs to get as far as its output check;
# (argv up to the output option, option, kind of output)
OUTPUT_COMMANDS = [
    (["simulate", "SCENARIO"], "--out", "folder"),
    (["realtime", "SCENARIO", "--no-pace"], "--out", "file"),
    (["engine", "full-load"], "--plot", "folder"),
    (["engine", "calibrate"], "--out", "file"),
    (["engine", "report"], "--out", "folder"),
    (["engine", "part-load"], "--plot", "folder"),
    (["engine", "map"], "--out", "folder"),
    (["engine", "compare-map", "--map", "advisor_fc_ci37"], "--out", "folder"),
    (["engine", "identify", "--map", "advisor_fc_ci37"], "--out", "file"),
    (["governor", "tune"], "--out", "file"),
    (["governor", "check"], "--plot", "folder"),
    (["study", "steady-map"], "--out", "folder"),
    (["study", "sensitivity"], "--out", "folder"),
    (["study", "cycle", "--cycle", "dig_load_truck"], "--out", "folder"),
    (["pump", "maps"], "--out", "folder"),
    (["pump", "fit-pact"], "--out", "file"),
    (["pump", "fit-losses", "--csv", "CSV"], "--out", "file"),
    (["hydraulics", "step-test"], "--plot", "file"),
    (["fmu", "export", "engine"], "--out", "file"),
]


def _commands(group, prefix=()):
    """(path, click command) of every leaf command of the CLI."""
    for name, cmd in group.commands.items():
        if hasattr(cmd, "commands"):  # a group (typer vendors its own click)
            yield from _commands(cmd, prefix + (name,))
        else:
            yield prefix + (name,), cmd


def _cli():
    return typer.main.get_command(app)


def test_every_command_with_an_output_option_is_checked_here():
    """The list above is every command with --out or --plot (a new command must join it)."""
    top = ("simulate", "realtime")  # commands without a group
    have = {((argv[0],) if argv[0] in top else tuple(argv[:2]), opt) for argv, opt, _ in OUTPUT_COMMANDS}
    want = set()
    for path, cmd in _commands(_cli()):
        for p in cmd.params:
            for opt in ("--out", "--plot"):
                if opt in getattr(p, "opts", ()):
                    want.add((path, opt))
    assert want == have


def _argv(argv: list[str], tmp_path) -> list[str]:
    sc = tmp_path / "scenario.yaml"
    sc.write_text("name: s\nduration_s: 0.1\n")
    csv = tmp_path / "iso.csv"
    csv.write_text("p_bar,speed_rpm,displacement_frac,flow_l_min,torque_Nm\n")
    return [str(sc) if a == "SCENARIO" else str(csv) if a == "CSV" else a for a in argv]


@pytest.mark.parametrize("argv,opt,kind", OUTPUT_COMMANDS, ids=[" ".join(c[0][:2]) for c in OUTPUT_COMMANDS])
def test_an_output_of_the_wrong_kind_is_one_line_and_exit_2(tmp_path, argv, opt, kind):
    """A folder output that is an existing file, a file output that is an existing folder: one line naming the
    option, exit code 2, no traceback (before: FileExistsError / IsADirectoryError after the whole run)."""
    wrong = tmp_path / "taken"
    if kind == "folder":
        wrong.write_text("not a folder\n")
    else:
        wrong.mkdir()
    r = CliRunner().invoke(app, [*_argv(argv, tmp_path), opt, str(wrong)])
    assert r.exit_code == 2, r.output
    assert r.exception is None or isinstance(r.exception, SystemExit), r.exception
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert lines == [lines[-1]] and lines[0].startswith(f"error: {opt}={wrong}"), r.output


@pytest.mark.parametrize(
    "argv,opt,kind",
    [c for c in OUTPUT_COMMANDS if c[2] == "folder"][:3],
    ids=lambda v: " ".join(v) if isinstance(v, list) else str(v),
)
def test_an_output_below_a_file_is_one_line_and_exit_2(tmp_path, argv, opt, kind):
    f = tmp_path / "a_file"
    f.write_text("x\n")
    r = CliRunner().invoke(app, [*_argv(argv, tmp_path), opt, str(f / "sub")])
    assert r.exit_code == 2, r.output
    assert r.output.strip().startswith(f"error: {opt}={f / 'sub'}: {f} is a file"), r.output


def test_units_in_brackets_survive_in_every_help_text():
    """Rich markup swallowed '[r/min]' ('engine speed [r/min]' printed as 'engine speed'). Every bracketed text of
    every option's help appears in the command's --help."""
    checked = 0
    for path, cmd in _commands(_cli()):
        r = CliRunner().invoke(app, [*path, "--help"], terminal_width=400, env={"COLUMNS": "400"})
        assert r.exit_code == 0, (path, r.output)
        text = " ".join(r.output.split())
        for p in cmd.params:
            h = getattr(p, "help", None) or ""
            for part in h.split("[")[1:]:
                unit = "[" + part.split("]")[0] + "]"
                assert unit in text, (path, p.name, unit)
                checked += 1
    assert checked > 10  # the CLI has many units in brackets; none was skipped


def test_engine_point_help_shows_its_unit():
    r = CliRunner().invoke(app, ["engine", "point", "--help"], terminal_width=400, env={"COLUMNS": "400"})
    assert "engine speed [r/min]" in " ".join(r.output.split())


@pytest.mark.parametrize("speeds,bad", [("500,1700", "500"), ("1200,3000", "3000")])
def test_part_load_speeds_are_named_by_the_option(speeds, bad):
    """A speed of --speeds out of the engine's range is named by --speeds (before: 'speed_rpm=500 r/min ...')."""
    r = CliRunner().invoke(app, ["engine", "part-load", "--speeds", speeds])
    assert r.exit_code == 2, r.output
    line = r.output.strip()
    assert line.startswith(f"error: --speeds={speeds}: {bad} r/min is out of range: allowed ["), line
    assert "speed_rpm" not in line


def test_the_output_check_runs_before_any_work(tmp_path, monkeypatch):
    """The check comes first: a wrong --out fails without loading the machine (in well under a run's time)."""

    def boom(*a, **k):
        raise AssertionError("the machine was loaded before the output check")

    # the commands load the machine through their module's name or through _common.load_system
    for mod in ("engine", "study", "cosim", "_common"):
        monkeypatch.setattr(f"mobilecosim.cli.{mod}.load_machine", boom, raising=False)
    f = tmp_path / "f"
    f.write_text("x")
    for argv in (["engine", "map", "--out", str(f)], ["study", "steady-map", "--out", str(f)]):
        r = CliRunner().invoke(app, argv)
        assert r.exit_code == 2 and "is an existing file" in r.output, r.output
