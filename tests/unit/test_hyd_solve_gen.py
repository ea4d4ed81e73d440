"""The unrolled structured solve in the circuit kernel is the generator's output for the current Jacobian pattern
(so that a changed pattern cannot leave a stale hand-pasted body behind)."""

import inspect

from mobilecosim.hydraulics import kernel as K
from mobilecosim.hydraulics import solve_gen


def test_unrolled_solve_matches_generator():
    src = inspect.getsource(K.solve_structured_flat.py_func)
    assert solve_gen.render().strip() in src
