"""State layout of the load-sensing circuit and what each of its blocks declares it depends on.

The circuit kernel (:mod:`mobilecosim.hydraulics.kernel`) evaluates the blocks listed here; each block declares
which state rows it contributes to and which states those contributions depend on. The Jacobian sparsity
pattern of the circuit is assembled from these declarations (:func:`jacobian_pattern`), and the structured
linear solve is generated for that pattern (:mod:`mobilecosim.hydraulics.solve_gen` writes
:mod:`mobilecosim.hydraulics.solve_unrolled`). A unit test checks that the kernel writes Jacobian entries only
inside the declared pattern and that every declared entry is non-zero in some state, so the declarations cannot
drift from the kernel.

Adding a block (a third spool, e.g. a power limiter, or a valve section) means: its state pair appended to the
state vector, one declaration here, its call in the kernel's right-hand side, and regenerating the solve.

States (gauge pressures [Pa], angles [rad], positions [m]):
    X_PD delivery line, X_PL load volume, X_PLS LS line + FC spring chamber, X_PACT swash actuator chamber,
    X_ALPHA swash angle, X_OMEGA its rate [rad/s], X_XFC/X_VFC flow-compensator spool position and velocity,
    X_XPC/X_VPC pressure-compensator spool, X_PM the passage between the FC output and the PC (series
    compensators, DFR type: the PC at rest connects the actuator to the FC output; when it shifts it cuts the FC
    off and feeds the actuator from the delivery line). X_PM is appended last so that the indices of the other
    states stay those of earlier versions.
"""

from __future__ import annotations

from dataclasses import dataclass

X_PD, X_PL, X_PLS, X_PACT, X_ALPHA, X_OMEGA, X_XFC, X_VFC, X_XPC, X_VPC, X_PM = range(11)
N_X = 11
STATE_NAMES = (
    "p_D_Pa",
    "p_L_Pa",
    "p_LS_Pa",
    "p_act_Pa",
    "alpha_rad",
    "alpha_dot_rad_s",
    "x_fc_m",
    "v_fc_m_s",
    "x_pc_m",
    "v_pc_m_s",
    "p_m_Pa",
)
PRESSURE_STATES = (X_PD, X_PL, X_PLS, X_PACT, X_PM)  # volumes (nodes) with the bulk-modulus law
MECH_PAIRS = ((X_ALPHA, X_OMEGA), (X_XFC, X_VFC), (X_XPC, X_VPC))  # (position, rate) of each moving part
NO_NODE = -1  # a port at a boundary pressure (tank, case, the load's back pressure): no state, no row

# head of the flat work array of the kernel (state, right-hand side, Jacobian row-major); the rest of the layout
# is in kernel.py
W_X = 0
W_F = W_X + N_X
W_J = W_F + N_X


@dataclass(frozen=True)
class Block:
    """What one block of the circuit declares: the states it owns and, for each contribution it makes to the
    right-hand side, the rows it adds to and the states that contribution depends on."""

    name: str
    states: tuple[int, ...]
    terms: tuple[tuple[tuple[int, ...], tuple[int, ...]], ...]

    def rows(self) -> set[int]:
        """State rows this block contributes to."""
        return {r for rows, _ in self.terms for r in rows}


def _nodes(*ports: int) -> tuple[int, ...]:
    return tuple(p for p in ports if p != NO_NODE)


def restriction(name: str, a: int, b: int, *controls: int) -> Block:
    """A flow between nodes a and b (either may be NO_NODE) depending on both pressures and on ``controls``
    (an opening, a check-valve ramp)."""
    return Block(name, (), ((_nodes(a, b), _nodes(a, b) + tuple(controls)),))


def spool(name: str, x: int, v: int, *, P: int, A: int, T: int, hi: int, lo: int) -> Block:
    """The compensator spool block of :mod:`mobilecosim.hydraulics.spool`: metering flows P->A and A->T that
    depend on the three port pressures and the spool position, end-chamber displacement flows A*v out of the
    ``hi`` chamber and into the ``lo`` chamber, and its own rows x' = v, v' = F(p_hi - p_lo, x, v)/m."""
    terms = (
        (_nodes(P, A), _nodes(P, A) + (x,)),  # metering edge P -> A
        (_nodes(A, T), _nodes(A, T) + (x,)),  # metering edge A -> T
        (_nodes(hi, lo), (v,)),  # end chambers: spool displacement flows
        ((x,), (v,)),
        ((v,), _nodes(hi, lo) + (x, v)),
    )
    return Block(name, (x, v), terms)


BLOCKS = (
    Block("pump", (), (((X_PD,), (X_PD, X_ALPHA)),)),  # Q(p_D, alpha), Eq. 1, 4
    restriction("flow_control_valve", X_PD, X_PL),  # with load-holding check
    restriction("ls_orifice", X_PL, X_PLS),
    restriction("load_restriction", X_PL, NO_NODE),  # to the back pressure (input)
    Block(
        "swash_plate",
        (X_ALPHA, X_OMEGA),
        (
            ((X_PACT,), (X_ALPHA, X_OMEGA)),  # chamber volume(alpha), A d alpha'
            ((X_ALPHA,), (X_OMEGA,)),
            ((X_OMEGA,), (X_PD, X_PACT, X_ALPHA, X_OMEGA)),
        ),
    ),  # Eq. 2, 3 (p_act surface)
    spool("flow_compensator", X_XFC, X_VFC, P=X_PD, A=X_PM, T=NO_NODE, hi=X_PD, lo=X_PLS),
    spool("pressure_compensator", X_XPC, X_VPC, P=X_PD, A=X_PACT, T=X_PM, hi=X_PD, lo=NO_NODE),
)


def jacobian_pattern(blocks=BLOCKS, n_x: int = N_X, nodes=PRESSURE_STATES) -> tuple[tuple[int, ...], ...]:
    """Structurally non-zero columns of each row of the circuit Jacobian, from the block declarations: every
    node row depends on its own pressure (bulk modulus), and each block's contribution adds its dependencies
    to the rows it feeds."""
    cols: list[set[int]] = [set() for _ in range(n_x)]
    for i in nodes:
        cols[i].add(i)
    for b in blocks:
        for rows, deps in b.terms:
            for r in rows:
                cols[r].update(deps)
    return tuple(tuple(sorted(c)) for c in cols)


JAC_PATTERN = jacobian_pattern()
