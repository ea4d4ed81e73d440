"""Component declarations of the circuit netlist: one declaration per component type.

A declaration says, for one instance of the component (its name, the nodes its ports connect to, its parameter
slots): its ports, its states (position/rate pairs of moving parts), the outputs it offers to the netlist, the
inlined flow function (Python source lines, compiled into the generated right-hand side) and, as data, the flows
through its ports with their partial derivatives, the displacement flows it makes in nodes (a moving spool or
piston), a variable volume it gives a node, and its own state rows (f and Jacobian entries).

The generator (:mod:`mobilecosim.hydraulics.netlist.generate`) sums the flows of every component into each node's
continuity equation  p' = E(p)/V (sum of flows in)  and assembles the node rows of the Jacobian from the declared
partials, in the order of the netlist (flows of each instance in order, then the displacement flows), so that the
floating-point operations of a netlist are fixed by it.

Conventions: a flow ``Flow(a, b, q, d)`` goes from port ``a`` to port ``b`` (node a loses q, node b gains q);
``d`` maps a port name (its pressure) or a state name to the expression of dq/d(that variable). A port connected
to a boundary (tank, case, an input pressure) has no state: its entries are dropped.

Parameter slots: the components of the shipped ``ls_default`` circuit read the kernel's existing parameter layout
(``P_*`` constants of :mod:`mobilecosim.hydraulics.kernel`, packed by ``Circuit._pack``; spools at the slice the
netlist names); a component with its own declared parameters (:data:`PARAMS` of its type, e.g. the relief valve)
gets a slice of the netlist parameter block at ``P_NET0`` (packed and range-checked from the netlist's values by
:func:`mobilecosim.hydraulics.netlist.pack_netlist_params`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from mobilecosim.units import BAR_PA, L_MIN_M3_S


@dataclass(frozen=True)
class Flow:
    """Flow ``q`` [m^3/s] from port ``a`` to port ``b`` (either None: from/to outside the circuit) and its partial
    derivatives ``d``: {port name or state name: expression of dq/d(variable)}."""

    a: str | None
    b: str | None
    q: str
    d: dict


@dataclass(frozen=True)
class Param:
    """A parameter of a component type: key (engineering unit in the name), unit, allowed range [lo, hi], SI factor
    (SI value = factor x user value), its meaning and source."""

    key: str
    unit: str
    lo: float
    hi: float
    si: float
    doc: str
    source: str


@dataclass
class Emitted:
    """What one instance contributes to the generated right-hand side."""

    code: list[str]  # flow function (source lines, in order)
    flows: list[Flow] = field(default_factory=list)
    disp: list[Flow] = field(default_factory=list)  # displacement flows (summed after every port flow)
    volume: dict = field(default_factory=dict)  # port -> (inverse-volume expr, {state: d(-V)/d state expr})
    # volumes an instance adds to its ports' nodes in a generated circuit module (generate_module: the node law of
    # components.line.node_pressure_rate over the summed volume and wall compliance): port -> (V expr [m^3],
    # wall compliance expr [m^3/Pa], {state: dV/d state expr})
    vols: dict = field(default_factory=dict)
    f_rows: list[tuple[str, str]] = field(default_factory=list)  # (state, f expression)
    j_rows: list[tuple[str, str, str]] = field(default_factory=list)  # (row state, column var, expression)
    outputs: dict = field(default_factory=dict)  # output key -> local name
    setup: list[str] = field(default_factory=list)  # lines that must precede every flow function (shared)


class Ctx:
    """What an instance's declaration sees: its name, its ports resolved to pressure expressions, its state
    locals, its parameter slots and the bulk modulus local of a port's node."""

    def __init__(self, inst: dict, port_p: dict, port_E: dict, state_local: dict, net_slot: dict):
        self.name = inst["name"]
        self.inst = inst
        self.port_p = port_p  # port -> pressure expression (a state local or a boundary local)
        self.port_E = port_E  # port -> bulk-modulus local of its node (None at a boundary)
        self.state_local = state_local  # state -> local name
        self.net_slot = net_slot  # own parameter key -> slot expression in w

    def v(self, local: str) -> str:
        """Instance-local variable name."""
        return f"{self.name}_{local}"


# ---- the load-sensing pump with its swash plate and actuator (Eq. 1-4 of the paper; docs/theory/pump.md) ----
def ls_pump(c: Ctx) -> Emitted:
    """Variable pump: flow out of port ``out`` (Q(p_out, alpha), pump.pump_flow_law), swash plate states
    ``alpha``/``omega`` driven by the p_act surface and the actuator chamber at port ``act`` (variable volume
    V = V_act0 + A d (alpha_max - alpha), displacement flow A d alpha'), end stops with the anti-stall upper stop
    (kernel.displacement_stop). Parameters: the kernel's pump slots (L_*, P_ALPHA_MAX ... P_C_STOP_SW)."""
    n = c.v
    p_out, p_act = c.port_p["out"], c.port_p["act"]
    al, om = c.state_local["alpha"], c.state_local["omega"]
    code = [
        f"{n('ta')} = math.tan({al})",
        f"{n('xd')} = {n('ta')} * w[W_R + R_TAN_AMAX]",
        f"{n('dxd')} = (1.0 + {n('ta')} * {n('ta')}) * w[W_R + R_TAN_AMAX]",
        f"{n('emphi')} = exp_neg_strain_potential({p_out}, El, air, npol, patm, pmin)",
        "# compression strain 1 - e, e = exp(Phi(p_in)) exp(-Phi(p_D)) (exp(Phi(p_in)) evaluated once, fill_recip)",
        f"{n('Q')}, {n('dQ_dp')}, {n('dQ_dx')}, {n('Qth')} = pump_flow_law(",
        "    w[W_P + L_D],",
        "    w[W_P + L_CS],",
        "    w[W_P + L_VR],",
        "    w[W_R + R_MU],",
        f"    {p_out} - w[W_P + L_PIN],",
        f"    {n('xd')},",
        "    omega,",
        f"    w[W_R + R_EXP_PHI_IN] * {n('emphi')},",
        f"    {c.port_E['out']},",
        ")",
        f"{n('T')}, {n('Tth')} = _pump_torque(",
        "    w[W_P + L_D],",
        "    w[W_P + L_CV],",
        "    w[W_P + L_CF],",
        "    w[W_P + L_CH],",
        "    w[W_P + L_TC],",
        "    w[W_P + L_MU],",
        "    w[W_P + L_RHO],",
        "    w[W_P + L_D53],",
        "    w[W_P + L_PIN],",
        f"    {n('xd')},",
        f"    {p_out},",
        "    omega,",
        ")",
        f"{n('AD')} = w[W_P + P_AD_ACT]",
        f"{n('V_act')} = w[W_P + P_V_ACT0] + {n('AD')} * (w[W_P + P_ALPHA_MAX] - {al})",
        f"{n('iV_act')} = 1.0 / {n('V_act')}",
        "# swash plate (Eq. 2, 3): J a'' + c a' = p_act_fit*A*d - p_act*A*d + T_stop; p_act surface (barrel.pact_poly)",
        f"{n('pt_dp')} = int(w[W_P + P_TAB0])",
        f"{n('pt_da')} = int(w[W_P + P_TAB0 + 1])",
        f"{n('pt_dn')} = int(w[W_P + P_TAB0 + 2])",
        f"{n('pt_P')} = {p_out} * w[W_R + R_TAB_P]",
        f"{n('pt_A')} = {al} * w[W_R + R_TAB_A]",
        f"{n('pt_N')} = omega * w[W_R + R_TAB_N]",
        f"if {n('pt_dp')} == 2 and {n('pt_da')} == 2 and {n('pt_dn')} == 2:  # the shipped tensor quadratic",
        f"    {n('pb')}, {n('dpb_dp')}, {n('dpb_da')} = _pact_poly(w, {n('pt_P')}, {n('pt_A')}, {n('pt_N')}, 2, 2, 2)",
        "else:",
        f"    {n('pb')}, {n('dpb_dp')}, {n('dpb_da')} = _pact_poly(",
        f"        w, {n('pt_P')}, {n('pt_A')}, {n('pt_N')}, {n('pt_dp')}, {n('pt_da')}, {n('pt_dn')}",
        "    )",
        f"{n('dpb_dp')} *= w[W_R + R_TAB_P]",
        f"{n('dpb_da')} *= w[W_R + R_TAB_A]",
        "# swash stops: the upper one is the anti-stall displacement limit (alpha_max when both functions are off)",
        f"{n('a_hi')}, {n('da_hi_dp')} = displacement_stop(w, {p_out})",
        f"{n('Fs')}, {n('dFs_dz')}, {n('dFs_dv')} = stop_contact(",
        f"    {al}, {om}, 0.0, {n('a_hi')}, w[W_P + P_K_STOP_SW], w[W_P + P_C_STOP_SW]",
        ")",
        f"{n('dFs_dp')} = w[W_P + P_K_STOP_SW] * {n('da_hi_dp')} if {al} > {n('a_hi')} else 0.0",
        f"{n('invJ')} = w[W_R + R_J_SW]",
    ]
    return Emitted(
        code=code,
        flows=[Flow(None, "out", n("Q"), {"out": n("dQ_dp"), "alpha": f"{n('dQ_dx')} * {n('dxd')}"})],
        disp=[Flow(None, "act", f"{n('AD')} * {om}", {"omega": n("AD")})],
        volume={"act": (n("iV_act"), {"alpha": n("AD")})},
        vols={"act": (n("V_act"), "0.0", {"alpha": f"-{n('AD')}"})},
        f_rows=[
            ("alpha", om),
            ("omega", f"({n('AD')} * ({n('pb')} - {p_act}) + {n('Fs')} - w[W_P + P_C_SW] * {om}) * {n('invJ')}"),
        ],
        j_rows=[
            ("alpha", "omega", "1.0"),
            ("omega", "out", f"({n('AD')} * {n('dpb_dp')} + {n('dFs_dp')}) * {n('invJ')}"),
            ("omega", "act", f"-{n('AD')} * {n('invJ')}"),
            ("omega", "alpha", f"({n('AD')} * {n('dpb_da')} + {n('dFs_dz')}) * {n('invJ')}"),
            ("omega", "omega", f"({n('dFs_dv')} - w[W_P + P_C_SW]) * {n('invJ')}"),
        ],
        outputs={
            "Q": n("Q"),
            "T": n("T"),
            "T_th": n("Tth"),
            "Q_th": n("Qth"),
            "xd": n("xd"),
        },
    )


ls_pump.ports = ("out", "act")
ls_pump.states = (("alpha", "alpha_rad"), ("omega", "alpha_dot_rad_s"))
ls_pump.mech_pairs = (("alpha", "omega"),)


# ---- flow-control (load) valve with load-holding check -------------------------------------------------------
def metering_valve_check(c: Ctx) -> Emitted:
    """Metering orifice a -> b of area = input ``area`` times the load-holding check's opening, which ramps from 0
    to 1 over p_a - p_b in [0, P_DP_CHK] (docs/theory/hydraulics.md)."""
    n = c.v
    pa, pb = c.port_p["a"], c.port_p["b"]
    area = c.inst["area"]
    code = [
        f"{n('dp')} = {pa} - {pb}",
        f"{n('chk')} = 0.0",
        f"{n('dchk')} = 0.0",
        f"if {n('dp')} > 0.0:",
        f"    if {n('dp')} < w[W_P + P_DP_CHK]:",
        f"        {n('chk')} = {n('dp')} * w[W_R + R_DP_CHK]",
        f"        {n('dchk')} = w[W_R + R_DP_CHK]",
        "    else:",
        f"        {n('chk')} = 1.0",
        f"{n('A')} = {area} * {n('chk')}",
        f"{n('Q')} = {n('dQ')} = {n('qa')} = 0.0",
        f"if {n('A')} > 0.0:",
        f"    {n('Q')}, {n('dQ')}, {n('qa')} = orifice(K, {n('A')}, {n('dp')}, tr)",
        f"{n('dQ')} = {n('dQ')} + {n('qa')} * {area} * {n('dchk')}",
    ]
    return Emitted(code=code, flows=[Flow("a", "b", n("Q"), {"a": n("dQ"), "b": f"-{n('dQ')}"})], outputs={"Q": n("Q")})


metering_valve_check.ports = ("a", "b")
metering_valve_check.states = ()
metering_valve_check.mech_pairs = ()


# ---- fixed or input-driven orifice ----------------------------------------------------------------------------
def orifice_ab(c: Ctx) -> Emitted:
    """Orifice a -> b (regularised orifice law, fluid.orifice) of area ``area`` (an expression: a parameter or an
    input slot); with ``when`` (a switch of the netlist) the flow is zero while the switch is off."""
    n = c.v
    pa, pb = c.port_p["a"], c.port_p["b"]
    area = c.inst["area"]
    when = c.inst.get("when")
    if when:
        code = [
            f"{n('Q')} = 0.0",
            f"{n('dQ')} = 0.0",
            f"if {when}:",
            f"    {n('Q')}, {n('dQ')}, _ = orifice(K, {area}, {pa} - {pb}, tr)",
        ]
    else:
        code = [f"{n('Q')}, {n('dQ')}, _ = orifice(K, {area}, {pa} - {pb}, tr)"]
    return Emitted(code=code, flows=[Flow("a", "b", n("Q"), {"a": n("dQ"), "b": f"-{n('dQ')}"})], outputs={"Q": n("Q")})


orifice_ab.ports = ("a", "b")
orifice_ab.states = ()
orifice_ab.mech_pairs = ()


# ---- compensator spool (spool.spool_block) -------------------------------------------------------------------
def compensator_spool(c: Ctx) -> Emitted:
    """Spool valve of :func:`mobilecosim.hydraulics.spool.spool_block` (parameters at the slice ``slot``):
    metering P -> A and A -> T, end chambers ``hi``/``lo`` (displacement flows A v out of hi, into lo), states
    ``x``/``v``."""
    n = c.v
    P = c.port_p
    x, v = c.state_local["x"], c.state_local["v"]
    o = f"W_P + {c.inst['slot']}"
    code = [
        f"({n('a')}, {n('da_dx')}, {n('da_dv')}, {n('da_dp')}, {n('Qpa')}, {n('gpa')}, {n('dQpa_dx')}, {n('Qat')}, "
        f"{n('gat')}, {n('dQat_dx')}) = spool_block(",
        f"    w, {o}, {x}, {v}, {P['hi']}, {P['lo']}, 0.0, {P['P']}, {P['A']}, {P['T']}, K, tr",
        ")",
        f"{n('Ar')} = w[{o} + S_AREA]",
    ]
    return Emitted(
        code=code,
        flows=[
            Flow("P", "A", n("Qpa"), {"P": n("gpa"), "A": f"-{n('gpa')}", "x": n("dQpa_dx")}),
            Flow("A", "T", n("Qat"), {"A": n("gat"), "T": f"-{n('gat')}", "x": n("dQat_dx")}),
        ],
        disp=[Flow("hi", "lo", f"{n('Ar')} * {v}", {"v": n("Ar")})],
        f_rows=[("x", v), ("v", n("a"))],
        j_rows=[
            ("x", "v", "1.0"),
            ("v", "hi", n("da_dp")),
            ("v", "lo", f"-{n('da_dp')}"),
            ("v", "x", n("da_dx")),
            ("v", "v", n("da_dv")),
        ],
        outputs={"Q_PA": n("Qpa"), "Q_AT": n("Qat")},
    )


compensator_spool.ports = ("P", "A", "T", "hi", "lo")
compensator_spool.states = (("x", "x_{inst}_m"), ("v", "v_{inst}_m_s"))
compensator_spool.mech_pairs = (("x", "v"),)


# ---- pressure-relief valve (static: its poppet's dynamics not modelled) ---------------------------------------
RELIEF_PARAMS = (
    Param(
        "p_crack_bar",
        "bar",
        20.0,
        700.0,
        BAR_PA,
        "cracking pressure (opening starts at p_a - p_b above it)",
        "set by the user for the circuit it protects (assumed 350 bar in the shipped netlist)",
    ),
    Param(
        "override_bar",
        "bar",
        1.0,
        100.0,
        BAR_PA,
        "override: pressure rise above cracking at which the valve passes q_rated_l_min",
        "assumed 20 bar in the shipped netlist (the order of a direct-acting relief valve's rise at rated flow)",
    ),
    Param(
        "q_rated_l_min",
        "l/min",
        1.0,
        2000.0,
        L_MIN_M3_S,
        "rated flow at cracking + override",
        "at least the pump's largest flow (assumed 250 l/min for the 84 cm3/rev pump at 2500 r/min = 210 l/min)",
    ),
)


def relief_valve(c: Ctx) -> Emitted:
    """Pressure-relief valve a -> b: closed while p_a - p_b <= p_crack; above, an orifice whose area grows
    linearly with the pressure over cracking, A = A_r (dp - p_crack) / dp_override, A_r such that the rated flow
    passes at dp = p_crack + dp_override (an override gradient of a direct-acting valve, statically). The law is
    the one of the component library (:func:`mobilecosim.hydraulics.components.relief.relief_static_flow`, area
    :func:`~mobilecosim.hydraulics.components.relief.relief_rated_area_m2`): the dynamic relief valve's steady
    characteristic without its lift limit and leakage. Closed it gives exactly zero flow and zero derivatives, so
    a circuit in which it never opens keeps its results bit for bit (docs/theory/hydraulics.md, "Pressure-relief
    valve")."""
    n = c.v
    s = c.net_slot
    pa, pb = c.port_p["a"], c.port_p["b"]
    code = [
        f"{n('dp')} = {pa} - {pb}",
        f"{n('Q')} = 0.0",
        f"{n('dQ')} = 0.0",
        f"{n('P')} = 0.0",
        # closed below cracking: flow, derivative and loss power exactly zero (the law's own branch, taken once
        # here so that a closed valve costs one comparison per evaluation)
        f"if {n('dp')} > {s['p_crack_bar']}:",
        f"    {n('Q')}, {n('dQ')} = relief_static_flow(K, {s['area_gain']}, {s['p_crack_bar']}, {n('dp')}, tr)",
        f"    {n('P')} = {n('dp')} * {n('Q')}  # loss power [W]: the pressure energy of its flow, dissipated",
    ]
    return Emitted(
        code=code,
        flows=[Flow("a", "b", n("Q"), {"a": n("dQ"), "b": f"-{n('dQ')}"})],
        outputs={"Q": n("Q"), "P": n("P")},
    )


relief_valve.ports = ("a", "b")
relief_valve.states = ()
relief_valve.mech_pairs = ()
relief_valve.params = RELIEF_PARAMS
relief_valve.switches = lambda c: [f"{c.port_p['a']} - {c.port_p['b']} > {c.net_slot['p_crack_bar']}"]  # opens
relief_valve.derived = ("area_gain",)  # dA/d dp [m^2/Pa] = A_r / dp_override, packed from the parameters


# ---- components of a generated circuit module (generate_module): parameters from a shipped set -----------------
# These declarations read their parameter slice at the offset expression c.net_slot["_o"] (packed by the
# component library's own ParameterSet.pack, layout constants of its module) and an input at
# c.net_slot["in:<input>"]; they emit calls of the component library's flow functions (one law, inlined) and give
# their volumes to the nodes in the form `vols` (the node law of components.line.node_pressure_rate).


def _names(c: Ctx, keys: str) -> list[str]:
    return [c.v(k) for k in keys.split()]


def cylinder(c: Ctx) -> Emitted:
    """Double-acting cylinder with a mass load (:func:`mobilecosim.hydraulics.components.cylinder.cylinder_flow`):
    ports A (cap) and B (rod), states x/v, input force_N (external force along extension). Its chamber volumes
    V_A(x), V_B(x) go to the port nodes. Outputs: friction, stop-contact, leakage and external-force powers [W]
    (P_*), kinetic and potential energy [J] (E_*)."""
    n = c.v
    o = c.net_slot["_o"]
    pA, pB = c.port_p["A"], c.port_p["B"]
    x, v = c.state_local["x"], c.state_local["v"]
    F = c.net_slot["in:force_N"]
    r = _names(c, "qA qB gAA gAB gBA gBB qAv qBv VA VB dVA dVB acc aA aB ax av aF")
    code = [
        f"({', '.join(r)}) = cylinder_flow(w, {o}, {pA}, {pB}, {x}, {v}, {F})",
        f"{n('Ff')}, _ = cylinder_friction(w, {o}, {v})",
        f"{n('Fs')}, _, _ = stop_contact({x}, {v}, 0.0, w[{o} + CY_STROKE], w[{o} + CY_K_STOP], w[{o} + CY_C_STOP])",
        f"{n('dpAB')} = {pA} - {pB}",
    ]
    return Emitted(
        code=code,
        flows=[
            Flow(None, "A", n("qA"), {"A": n("gAA"), "B": n("gAB"), "v": n("qAv")}),
            Flow(None, "B", n("qB"), {"A": n("gBA"), "B": n("gBB"), "v": n("qBv")}),
        ],
        vols={"A": (n("VA"), "0.0", {"x": n("dVA")}), "B": (n("VB"), "0.0", {"x": n("dVB")})},
        f_rows=[("x", v), ("v", n("acc"))],
        j_rows=[
            ("x", "v", "1.0"),
            ("v", "A", n("aA")),
            ("v", "B", n("aB")),
            ("v", "x", n("ax")),
            ("v", "v", n("av")),
        ],
        outputs={
            "x_m": x,
            "v_m_s": v,
            "P_friction": f"{n('Ff')} * {v}",
            "P_stop": f"-{n('Fs')} * {v}",
            "P_leak": f"w[{o} + CY_G_INT] * {n('dpAB')} * {n('dpAB')} "
            f"+ w[{o} + CY_G_EXT] * ({pA} * {pA} + {pB} * {pB})",
            "P_external": f"{F} * {v}",
            "E_kinetic": f"0.5 * {v} * {v} / w[{o} + CY_INV_MASS]",
            "E_potential": f"-w[{o} + CY_WEIGHT] * {x}",
        },
    )


cylinder.ports = ("A", "B")
cylinder.states = (("x", "{inst}_x_m"), ("v", "{inst}_v_m_s"))
cylinder.mech_pairs = (("x", "v"),)
cylinder.set_kind = "cylinder"
cylinder.inputs = ("force_N",)

# flows into the ports of a valve section (section_port_flows): index of each port's flow, its partials'
# first index (P, A, B, T, LS, xi in that order), and the partials that are structurally non-zero
_VS_PORTS = ("P", "A", "B", "T", "LS")
_VS_VARS = ("P", "A", "B", "T", "LS", "xi")
_VS_NONZERO = {
    "P": ("P", "A", "B", "xi"),
    "A": ("P", "A", "T", "LS", "xi"),
    "B": ("P", "B", "T", "LS", "xi"),
    "T": ("A", "B", "T"),
    "LS": ("A", "B", "LS"),
}


def valve_section(c: Ctx) -> Emitted:
    """Directional control valve section with its pressure compensator
    (:func:`mobilecosim.hydraulics.components.section.section_port_flows`): ports P, A, B, T, LS, state xi (the
    compensator opening; a section set with compensator_1 = 0 is refused by the generator), input spool_1 (signed
    spool position in [-1, 1])."""
    n = c.v
    o = c.net_slot["_o"]
    P = c.port_p
    xi = c.state_local["xi"]
    s = c.net_slot["in:spool_1"]
    r = [n(f"q{p}") for p in _VS_PORTS]
    r += [n(f"g{p}_{q}") for p in _VS_PORTS for q in _VS_VARS]
    r += [n("xd")] + [n(f"x_{q}") for q in _VS_VARS]
    code = [
        f"({', '.join(r)}) = section_port_flows(",
        f"    w, {o}, {P['P']}, {P['A']}, {P['B']}, {P['T']}, {P['LS']}, {xi}, {s}, K, tr",
        ")",
    ]
    flows = [Flow(None, p, n(f"q{p}"), {q: n(f"g{p}_{q}") for q in _VS_NONZERO[p]}) for p in _VS_PORTS]
    return Emitted(
        code=code,
        flows=flows,
        f_rows=[("xi", n("xd"))],
        j_rows=[("xi", q, n(f"x_{q}")) for q in ("P", "A", "B", "LS", "xi")],
        outputs={"spool_1": s},
    )


valve_section.ports = _VS_PORTS
valve_section.states = (("xi", "{inst}_compensator_1"),)
valve_section.mech_pairs = ()
valve_section.set_kind = "valve_section"
valve_section.inputs = ("spool_1",)


def hydraulic_motor(c: Ctx) -> Emitted:
    """Hydraulic motor with a geared inertia load (:func:`mobilecosim.hydraulics.components.motor.motor_flow`):
    ports A, B, states theta/Omega (load angle, load speed), input torque_Nm (external torque on the load).
    Outputs: motor loss and load-friction powers, external-torque power [W], kinetic energy of the load [J]."""
    n = c.v
    o = c.net_slot["_o"]
    pA, pB = c.port_p["A"], c.port_p["B"]
    th, Om = c.state_local["theta"], c.state_local["Omega"]
    T = c.net_slot["in:torque_Nm"]
    r = _names(c, "qA qB g qW acc aP aW aT Tm om Tl")
    code = [f"({', '.join(r)}) = motor_flow(w, {o}, {pA}, {pB}, {th}, {Om}, {T})"]
    return Emitted(
        code=code,
        flows=[
            Flow(None, "A", n("qA"), {"A": n("g"), "B": f"-{n('g')}", "Omega": n("qW")}),
            Flow(None, "B", n("qB"), {"A": f"-{n('g')}", "B": n("g"), "Omega": f"-{n('qW')}"}),
        ],
        f_rows=[("theta", Om), ("Omega", n("acc"))],
        j_rows=[
            ("theta", "Omega", "1.0"),
            ("Omega", "A", n("aP")),
            ("Omega", "B", f"-{n('aP')}"),
            ("Omega", "Omega", n("aW")),
        ],
        outputs={
            "theta_rad": th,
            "Omega_rad_s": Om,
            "P_motor_loss": f"({pA} - {pB}) * {n('qB')} - {n('Tm')} * {n('om')}",
            "P_load_friction": f"w[{o} + MO_B_LOAD] * {Om} * {Om}",
            "P_external": f"{T} * {Om}",
            "E_kinetic": f"0.5 * {Om} * {Om} / w[{o} + MO_INV_J]",
        },
    )


hydraulic_motor.ports = ("A", "B")
hydraulic_motor.states = (("theta", "{inst}_theta_rad"), ("Omega", "{inst}_Omega_rad_s"))
hydraulic_motor.mech_pairs = (("theta", "Omega"),)
hydraulic_motor.set_kind = "hydraulic_motor"
hydraulic_motor.inputs = ("torque_Nm",)


def line_volume(c: Ctx) -> Emitted:
    """Oil volume and wall compliance of a line or hose (:class:`mobilecosim.hydraulics.components.line.LineParams`)
    added to the node of its port ``a`` (no flow: a line short enough that its laminar drop is neglected)."""
    o = c.net_slot["_o"]
    return Emitted(code=[], vols={"a": (f"w[{o} + LN_VOLUME]", f"w[{o} + LN_C_WALL]", {})})


line_volume.ports = ("a",)
line_volume.states = ()
line_volume.mech_pairs = ()
line_volume.set_kind = "line"
line_volume.inputs = ()


FIXED_ORIFICE_PARAMS = (
    Param(
        "area_mm2",
        "mm^2",
        1e-3,
        1e4,
        1e-6,
        "flow area of the fixed orifice (the circuit's orifice law, discharge coefficient of the circuit set)",
        "set by the netlist for the restriction it stands for",
    ),
)


def fixed_orifice(c: Ctx) -> Emitted:
    """Fixed orifice a -> b of area area_mm2 (the circuit's regularised orifice law, fluid.orifice), e.g. the
    bleed of an LS line to tank."""
    n = c.v
    pa, pb = c.port_p["a"], c.port_p["b"]
    code = [f"{n('Q')}, {n('dQ')}, _ = orifice(K, {c.net_slot['area_mm2']}, {pa} - {pb}, tr)"]
    return Emitted(code=code, flows=[Flow("a", "b", n("Q"), {"a": n("dQ"), "b": f"-{n('dQ')}"})], outputs={"Q": n("Q")})


fixed_orifice.ports = ("a", "b")
fixed_orifice.states = ()
fixed_orifice.mech_pairs = ()
fixed_orifice.params = FIXED_ORIFICE_PARAMS


def port_relief(c: Ctx) -> Emitted:
    """Pressure-relief valve in -> out with its first-order opening y and the anti-cavitation make-up check out ->
    in (:func:`mobilecosim.hydraulics.components.relief.relief_flow_1`; a port (secondary) relief from a shipped
    ``relief_valve`` set with order_1 = 1): ports ``in``/``out``, state y. Output: its loss power (p_in - p_out) q
    [W] is the generic P_abs of the module."""
    n = c.v
    o = c.net_slot["_o"]
    pi, po = c.port_p["in"], c.port_p["out"]
    y = c.state_local["y"]
    r = _names(c, "q q_pi q_po q_y yd yd_y yd_pi yd_po")
    code = [f"({', '.join(r)}) = relief_flow_1(w, {o}, {pi}, {po}, {y}, K, tr)"]
    return Emitted(
        code=code,
        flows=[Flow("in", "out", n("q"), {"in": n("q_pi"), "out": n("q_po"), "y": n("q_y")})],
        f_rows=[("y", n("yd"))],
        j_rows=[("y", "y", n("yd_y")), ("y", "in", n("yd_pi")), ("y", "out", n("yd_po"))],
        outputs={"y_1": y},
    )


port_relief.ports = ("in", "out")
port_relief.states = (("y", "{inst}_opening_1"),)
port_relief.mech_pairs = ()
port_relief.set_kind = "relief_valve"
port_relief.inputs = ()


TYPES = {
    "ls_pump": ls_pump,
    "metering_valve_check": metering_valve_check,
    "orifice": orifice_ab,
    "compensator_spool": compensator_spool,
    "relief_valve": relief_valve,
    "cylinder": cylinder,
    "valve_section": valve_section,
    "hydraulic_motor": hydraulic_motor,
    "line_volume": line_volume,
    "fixed_orifice": fixed_orifice,
    "port_relief": port_relief,
}
"""Component types a netlist may name."""
