"""Solver settings apart from the physics (issue 22): the solver set holds the step, re-step settings and the
divergence guard; the circuit set only physics; a circuit key that moved is refused in one line saying where it
lives now; the kernel's packed parameters are those of before the move."""

import pytest
import yaml
from cli_helpers import cli

from mobilecosim.errors import ParameterError
from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics.circuit import Circuit
from mobilecosim.hydraulics.params import CircuitParams
from mobilecosim.hydraulics.solver import MOVED_FROM_CIRCUIT, SolverSettings, load_solver
from mobilecosim.machine import Machine
from mobilecosim.params.schema import available_sets, load_set

SOLVER_KEYS = {"dt_default_s", "switch_substeps_1", "restep_tolerance_Pa", "p_guard_max_Pa"}


def test_physical_sets_hold_no_solver_setting_and_the_solver_set_holds_them():
    assert set(SolverSettings.model_fields) == SOLVER_KEYS == set(MOVED_FROM_CIRCUIT)
    assert not SOLVER_KEYS & set(CircuitParams.model_fields)
    for name in available_sets("circuit"):
        load_set(CircuitParams, name)  # every shipped circuit set loads without them
    s = load_solver()
    assert (s.dt_default_s, s.switch_substeps_1, s.restep_tolerance_Pa, s.p_guard_max_Pa) == (2.5e-4, 4, 3e4, 1e9)
    assert all(src.strip() and "not given" not in src for src in s.sources.values())


def test_kernel_parameters_come_from_the_solver_set():
    c = Circuit.from_sets()
    p, _ = c.kernel_args()
    assert c.dt_default_s == c.solver.dt_default_s
    assert (p[K.P_SWITCH_SUBSTEPS], p[K.P_RESTEP_TOL], p[K.P_P_GUARD]) == (4.0, 3e4, 1e9)
    other = c.with_solver(c.solver.replace(switch_substeps_1=2, restep_tolerance_Pa=5e4, p_guard_max_Pa=2e9))
    q, _ = other.kernel_args()
    assert (q[K.P_SWITCH_SUBSTEPS], q[K.P_RESTEP_TOL], q[K.P_P_GUARD]) == (2.0, 5e4, 2e9)
    q[[K.P_SWITCH_SUBSTEPS, K.P_RESTEP_TOL, K.P_P_GUARD]] = p[[K.P_SWITCH_SUBSTEPS, K.P_RESTEP_TOL, K.P_P_GUARD]]
    assert (q == p).all()  # nothing else of the packed vector depends on the solver set
    assert c.with_method("ros2").solver is c.solver


@pytest.mark.parametrize("key", ["dt_default_s", "dt_default_ms", "restep_tolerance_bar"])
def test_a_moved_circuit_key_says_where_it_lives_now(key):
    with pytest.raises(ParameterError) as e:
        CircuitParams.from_values(
            {**load_set(CircuitParams, "ls_default").model_dump(), key: 1.0}, name="old", user_units=True
        )
    msg = str(e.value)
    assert f"key '{key}' is a solver setting now" in msg and "'solver' component" in msg and "\n" not in msg


def test_machine_file_solver_component_and_the_moved_key_on_the_command_line(tmp_path):
    doc = {
        "kind": "machine",
        "name": "mine",
        "engine": {"set": "yanmar_4tnv98", "datasheet": "yanmar_4tnv98"},
        "pump": "casappa_lvp84",
        "circuit": "ls_default",
    }
    m = Machine.from_dict(doc)
    assert m.params("solver").name == "default" and m.circuit().dt_default_s == 2.5e-4
    m = Machine.from_dict({**doc, "solver": {"set": "default", "overrides": {"dt_default_ms": 0.125}}})
    assert m.circuit().dt_default_s == 1.25e-4 and m.resolved()["components"]["solver"]["parameters"]
    f = tmp_path / "old.yaml"
    f.write_text(yaml.safe_dump({**doc, "circuit": {"set": "ls_default", "overrides": {"dt_default_s": 1e-4}}}))
    r = cli("machine", "check", str(f))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert "circuit.dt_default_s' is a solver setting now" in r.stderr
