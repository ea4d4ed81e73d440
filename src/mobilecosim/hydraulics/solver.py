"""Solver settings of the circuit, apart from its physical parameter sets (issue 22): the fixed step, the re-step
settings of the extrapolated method, the divergence guard, the fixed-step methods and the run-to-steady criterion.

A solver set (kind ``solver``, shipped in ``params/sets/solver/``; a machine file names one as its ``solver``
component, default ``default``) holds only numerical settings; the circuit set (kind ``circuit``,
:class:`mobilecosim.hydraulics.params.CircuitParams`) only physics. A circuit set that still gives one of the keys
that moved here is refused with one line naming the key and where it lives now (:data:`MOVED_FROM_CIRCUIT`).

The integrators and their re-step logic themselves are in :func:`mobilecosim.hydraulics.kernel.circuit_advance`:
they inline the generated right-hand side and stay one compilation unit with it (a call across modules costs
per step; docs/theory/hydraulics.md, "Netlist"); the constants they size the re-steps with are defined here.
"""

from __future__ import annotations

from mobilecosim.params.schema import P, ParameterSet, load_set

DEFAULT_SOLVER = "default"
"""The shipped solver set a machine file without a ``solver`` component uses."""

DEFAULT_METHOD = "extrapolated"
"""The default fixed-step method: Richardson-extrapolated linearly implicit Euler (2nd order, L-stable;
docs/theory/hydraulics.md; all methods: mobilecosim.hydraulics.circuit.METHODS)."""

EULER_PAPER_DT_S = 8.0e-8
"""Step [s] of the explicit Euler method as the paper ran it (paper section 3: about 80 ns)."""

# re-step sizing from a positive eigenvalue (docs/theory/hydraulics.md, "LS line filling from tank"): on y' = lam y
# the extrapolated LIE's R(z) = 2/(1-z/2)^2 - 1/(1-z), z = h lam, peaks at z = 0.57 and falls back to 1 at
# z = 3 - sqrt(5) = 0.764 (beyond, the step moves against the rate). A redone step takes at least enough sub-steps
# that h_s times the largest positive pressure diagonal of J(x_n) (the positive eigenvalue of a node filling at low
# pressure, where the aerated oil stiffens) stays at RESTEP_Z_MAX, below that peak, and a sub-step whose own start
# Jacobian exceeds it splits the rest of the step finer; at most RESTEP_SUBSTEPS_MAX sub-steps (bounds the work of
# one step; 64 sub-steps of 5e-4 s still resolve lam = 64 000 1/s)
RESTEP_Z_MAX = 0.5
RESTEP_SUBSTEPS_MAX = 64

# run-to-steady (Circuit.steady_state by running the kernel in chunks)
STEADY_RUN_CHUNK_S = 0.02  # chunk length [s]
STEADY_RUN_MAX_S = 5.0  # give up after this simulated time [s]
STEADY_RUN_TOL_PA = 50.0  # pressures change less than this over a chunk [Pa]
STEADY_RUN_TOL_ALPHA = 1e-6  # swash angle changes less than this over a chunk [rad]


class SolverSettings(ParameterSet):
    """Numerical settings of the circuit's fixed-step solver (SI; every key carries its unit)."""

    kind = "solver"
    dt_default_s: float = P(unit="s", doc="default fixed step of the circuit", gt=1e-9, lt=1e-2)
    switch_substeps_1: float = P(
        unit="-",
        doc="sub-steps of a step of the extrapolated method across a switch of a "
        "non-smooth element (stop contact, metering edge, check ramp); 1 = "
        "none",
        ge=1,
        le=16,
        default=1.0,
    )
    restep_tolerance_Pa: float = P(
        unit="Pa",
        doc="a step of the extrapolated method whose Richardson error estimate "
        "of a pressure exceeds this is also redone in sub-steps",
        gt=0,
        le=1e9,
        default=1e9,
    )
    p_guard_max_Pa: float = P(unit="Pa", doc="a pressure above this is reported as divergence", gt=5e7, lt=1e10)


MOVED_FROM_CIRCUIT = {
    k: "a solver setting now: give it in a solver set (kind solver, params/sets/solver/) or the machine file's "
    "'solver' component"
    for k in SolverSettings.model_fields
}
"""Keys that circuit sets held before they moved into :class:`SolverSettings` -> where they live now."""


def load_solver(name_or_path: str = DEFAULT_SOLVER) -> SolverSettings:
    """A solver set by shipped name (``params/sets/solver/``) or YAML path."""
    return load_set(SolverSettings, name_or_path)
