"""The generated structured solve (hydraulics/solve_unrolled.py) is the generator's output for the Jacobian pattern
the circuit blocks declare now, so that a changed block cannot leave a stale solve behind."""

from pathlib import Path

from mobilecosim.hydraulics import solve_gen, solve_unrolled, topology


def test_shipped_solve_module_is_the_generators_output():
    shipped = Path(solve_unrolled.__file__).read_text()
    assert shipped == solve_gen.render_module(), (
        "solve_unrolled.py is stale: run python -m mobilecosim.hydraulics.solve_gen --write"
    )


def test_generated_for_the_declared_pattern():
    assert solve_unrolled.PATTERN == topology.JAC_PATTERN
    assert solve_unrolled.PRESSURES == topology.PRESSURE_STATES and solve_unrolled.PAIRS == topology.MECH_PAIRS
