"""The 4-stroke Diesel engine component: validated parameters, packing for the kernel, operating points.

The class holds an :class:`~mobilecosim.engine.params.EngineParams` set and packs it into the float64 arrays of
:mod:`mobilecosim.engine.kernel`. :meth:`Engine.run_point` runs one operating point to cyclic convergence by calling
the compiled kernel once per engine cycle (no Python per crank degree).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mobilecosim.engine import gas
from mobilecosim.engine import kernel as K
from mobilecosim.engine.kinematics import FOUR_PI, cylinder_volume
from mobilecosim.engine.params import EngineParams
from mobilecosim.errors import InputError, SimulationError, check_range
from mobilecosim.layouts import names_in_order
from mobilecosim.params.schema import load_set
from mobilecosim.units import BAR_PA, DEG_RAD, G_KWH_PER_KG_J, KW_W, MG_KG, RPM_RAD_S

DEFAULT_SET = "yanmar_4tnv98"
DEFAULT_CA_STEP_DEG = 1.0  # paper sec. 2.1: inner step of about 1 deg CA
DEFAULT_OUTER_STEP_S = 2.0e-3  # paper sec. 3: engine solver step 2 ms
MS_S = 1.0e-3  # seconds per millisecond
DEG_PER_S_PER_RPM = 6.0  # 1 r/min = 360 deg / 60 s

CONV_REL_TOL = 1.0e-4  # cyclic convergence: relative cycle-to-cycle change of work and air mass
MIN_CYCLES = 4  # at least this many cycles before convergence is tested
MAX_CYCLES = 80  # a point that has not converged by then raises SimulationError
WORK_SCALE_FUEL_SHARE = 0.1  # convergence scale of the indicated work: at least this share of the fuel energy
WORK_SCALE_MIN_J = 1.0  # ... and at least 1 J (motored points have small net work)

# names of the per-cylinder bookkeeping entries of the state, keyed by the kernel's index constants (one source:
# a new C_* entry without a name fails here at import)
CYL_STATE_NAMES = names_in_order(
    {
        K.C_P_REF: "p_ref_Pa",
        K.C_T_REF: "T_ref_K",
        K.C_V_REF: "V_ref_m3",
        K.C_FUEL: "fuel_kg",
        K.C_AGE: "age_rad",
        K.C_TAU: "tau_rad",
        K.C_BETA: "beta_1",
        K.C_K1: "K1_1",
        K.C_K3: "K3_1",
        K.C_K4: "K4_1",
        K.C_XB: "xb_1",
        K.C_XNORM: "xnorm_1",
        K.C_COMB: "burning_1",
        K.C_PHASE: "phase_1",
        K.C_PMAX_CYC: "pmax_cycle_Pa",
        K.C_PMAX_LAST: "pmax_last_Pa",
        K.C_DUR: "duration_rad",
        K.C_QB: "q_burn_J_kg",
    },
    K.NC,
    "the engine cylinder state",
)
# names of the volume entries (each volume: NV_VOL entries)
VOL_STATE_NAMES = names_in_order(
    {K.V_M: "m_kg", K.V_E: "E_J", K.V_F: "m_burned_kg", K.V_T: "T_K"}, K.NV_VOL, "an engine volume state"
)


@dataclass
class PointResult:
    """One converged operating point. Energies and masses are per engine cycle (all cylinders) [J], [kg]."""

    speed_rpm: float
    torque_Nm: float
    power_kW: float
    bsfc_g_kWh: float
    soi_deg_btdc: float
    fuel_mg_per_cycle: float
    imep_bar: float
    pmax_bar: float
    lambda_: float
    volumetric_efficiency: float
    exhaust_temperature_K: float
    soi_dynamic_deg_btdc: float
    burn_duration_deg: float
    fmep_bar: float
    pmep_bar: float
    indicated_efficiency: float
    combustion_efficiency: float
    fuel_energy_J: float
    indicated_work_J: float
    brake_work_J: float
    friction_work_J: float
    wall_heat_J: float
    manifold_heat_J: float
    exhaust_enthalpy_net_J: float
    energy_balance_error: float
    mass_balance_error: float
    cycles: int
    ca_step_deg: float
    exhaust_mole_fractions: dict = field(default_factory=dict)
    state: np.ndarray = field(repr=False, default=None)
    trace: np.ndarray | None = field(default=None, repr=False)

    _FULL_LOAD_KEYS = (
        "speed_rpm",
        "torque_Nm",
        "power_kW",
        "bsfc_g_kWh",
        "soi_deg_btdc",
        "fuel_mg_per_cycle",
        "imep_bar",
        "pmax_bar",
        "lambda",
        "volumetric_efficiency",
        "exhaust_temperature_K",
        "soi_dynamic_deg_btdc",
        "burn_duration_deg",
    )
    _BALANCE_KEYS = (
        "fuel_energy_J",
        "indicated_work_J",
        "brake_work_J",
        "friction_work_J",
        "wall_heat_J",
        "manifold_heat_J",
        "exhaust_enthalpy_net_J",
        "energy_balance_error",
        "mass_balance_error",
    )

    def to_dict(self, balance: bool = True) -> dict[str, Any]:
        """Plain dict of the reported fields (key ``lambda`` for the air excess ratio)."""
        keys = self._FULL_LOAD_KEYS + (
            ("fmep_bar", "pmep_bar", "indicated_efficiency", "combustion_efficiency", "cycles", "ca_step_deg")
            + self._BALANCE_KEYS
            if balance
            else ()
        )
        out = {}
        for k in keys:
            v = self.lambda_ if k == "lambda" else getattr(self, k)
            out[k] = float(v) if not isinstance(v, int) else v
        if balance:
            out["exhaust_mole_fractions"] = {k: float(v) for k, v in self.exhaust_mole_fractions.items()}
        return out


class Engine:
    """Crank-angle model of a naturally aspirated 4-stroke DI Diesel engine (paper sec. 2.1)."""

    def __init__(self, params: EngineParams):
        self.params = params
        self._p, self._tables = self._pack()

    # ---- construction ------------------------------------------------------------------------------------
    @classmethod
    def from_set(cls, name_or_path: str = DEFAULT_SET) -> "Engine":
        """Engine from a shipped parameter set name or a YAML path (validated; ParameterError if bad)."""
        return cls(load_set(EngineParams, name_or_path))

    # ---- derived quantities ------------------------------------------------------------------------------
    @property
    def n_cylinders(self) -> int:
        """Number of cylinders."""
        return int(self.params.n_cylinders_1)

    @property
    def displacement_m3(self) -> float:
        """Total swept volume [m^3]."""
        q = self.params
        return 0.25 * math.pi * q.bore_m**2 * q.stroke_m * q.n_cylinders_1

    @property
    def speed_range_rpm(self) -> tuple[float, float]:
        """Allowed speed range [r/min] (callers validate against it)."""
        return float(self.params.speed_min_rpm), float(self.params.speed_max_rpm)

    @property
    def soi_range_deg_btdc(self) -> tuple[float, float]:
        """Allowed start-of-injection range [deg CA before firing TDC]."""
        return float(self.params.soi_min_deg_btdc), float(self.params.soi_max_deg_btdc)

    @property
    def swirl_velocity_ratio(self) -> float:
        """Woschni's c_u/c_m [-]: swirl tangential velocity pi B n_D over mean piston speed 2 S n, with the
        paddle-wheel speed n_D = swirl ratio x n."""
        q = self.params
        return math.pi * q.bore_m * q.swirl_ratio_1 / (2.0 * q.stroke_m)

    def dynamic_soi_deg_btdc(self, soi_deg_btdc: float, speed_rpm: float) -> float:
        """Start of injection in the cylinder [deg BTDC] for the static (pump) timing ``soi_deg_btdc`` [deg BTDC]
        at ``speed_rpm`` [r/min]: earlier by the injection delay, which is fixed in time (6 n deg per second)."""
        return soi_deg_btdc - self.params.injection_delay_ms * MS_S * speed_rpm * DEG_PER_S_PER_RPM

    @property
    def afr_stoich(self) -> float:
        """Stoichiometric air/fuel mass ratio of the fuel surrogate [-]."""
        return gas.stoichiometric_afr(self.params.fuel_hc_ratio_1)

    @property
    def ambient_density_kg_m3(self) -> float:
        """Density of the ambient air [kg/m^3]."""
        R = self._p[K.P_TH + gas.TH_R_AIR]
        return self.params.p_ambient_Pa / (R * self.params.T_ambient_K)

    def stoichiometric_fuel_limit_mg(self) -> float:
        """Upper bound of the fuel per cylinder and cycle [mg]: stoichiometric with the cylinder swept full of
        ambient air (volumetric efficiency 1). Richer requests are refused before running; the kernel also clips
        at the oxygen actually trapped and the wrapper reports it."""
        vd_cyl = self.displacement_m3 / self.n_cylinders
        return self.ambient_density_kg_m3 * vd_cyl / self.afr_stoich / MG_KG

    def full_load_fuel_mg(self, speed_rpm: float) -> float:
        """Calibrated full-load fuel per cylinder and cycle [mg] at ``speed_rpm`` [r/min] (linear in the table)."""
        return K.full_load_fuel_kg(self._tables, speed_rpm * RPM_RAD_S) / MG_KG

    def mbt_soi_deg(self, speed_rpm: float) -> float:
        """Calibrated MBT start of injection [deg BTDC] at ``speed_rpm`` [r/min] (linear in the table)."""
        return K.soi_rad(self._tables, speed_rpm * RPM_RAD_S) / DEG_RAD

    # ---- kernel interface --------------------------------------------------------------------------------
    def _pack(self) -> tuple[np.ndarray, np.ndarray]:
        q = self.params
        p = np.zeros(K.P_TH + gas.TH_SIZE)
        p[K.P_NCYL] = q.n_cylinders_1
        p[K.P_BORE] = q.bore_m
        p[K.P_STROKE] = q.stroke_m
        p[K.P_CONROD] = q.conrod_m
        p[K.P_RC] = q.compression_ratio_1
        p[K.P_VD_CYL] = 0.25 * math.pi * q.bore_m**2 * q.stroke_m
        p[K.P_P_AMB] = q.p_ambient_Pa
        p[K.P_T_AMB] = q.T_ambient_K
        p[K.P_V_IM] = q.intake_manifold_volume_m3
        p[K.P_V_EM] = q.exhaust_manifold_volume_m3
        p[K.P_A_AF] = q.air_filter_area_m2
        p[K.P_A_EX] = q.exhaust_restriction_area_m2
        p[K.P_DP_LAM] = q.flow_laminar_dp_Pa
        p[K.P_D_IV] = q.intake_valve_diameter_m
        p[K.P_D_EV] = q.exhaust_valve_diameter_m
        p[K.P_L_IV] = q.intake_valve_max_lift_m
        p[K.P_L_EV] = q.exhaust_valve_max_lift_m
        # local angles: 0 = firing TDC, 360 deg = gas-exchange TDC
        p[K.P_IVO] = (360.0 - q.ivo_deg_btdc) * DEG_RAD
        p[K.P_IV_DUR] = (q.ivo_deg_btdc + 180.0 + q.ivc_deg_abdc) * DEG_RAD
        p[K.P_IVC] = ((540.0 + q.ivc_deg_abdc) % 720.0) * DEG_RAD
        p[K.P_EVO] = (180.0 - q.evo_deg_bbdc) * DEG_RAD
        p[K.P_EV_DUR] = (q.evo_deg_bbdc + 180.0 + q.evc_deg_atdc) * DEG_RAD
        p[K.P_CD0] = q.valve_cd_low_lift_1
        p[K.P_CD25] = q.valve_cd_ld025_1
        # Woschni 1967 swirl term: C1 = C1_0 + c_s c_u/c_m, c_u = pi B n_D (paddle-wheel swirl speed n_D = R_s n),
        # c_m = 2 S n, so c_u/c_m = pi B R_s / (2 S) (constant for the engine: packed, no cost in the kernel)
        cu_cm = self.swirl_velocity_ratio
        p[K.P_WC1_GX] = q.woschni_c1_gas_exchange_1 + q.woschni_swirl_coef_gas_exchange_1 * cu_cm
        p[K.P_WC1_CP] = q.woschni_c1_compression_1 + q.woschni_swirl_coef_closed_1 * cu_cm
        p[K.P_WC2] = q.woschni_c2_m_s_K
        p[K.P_WSCALE] = q.woschni_scale_1
        p[K.P_NPOLY] = q.motored_polytropic_exponent_1
        p[K.P_PISTON_AF] = q.piston_area_factor_1
        p[K.P_UA_EM] = q.exhaust_manifold_ua_W_K
        p[K.P_TW_HEAD] = q.T_wall_head_K
        p[K.P_TW_PISTON] = q.T_wall_piston_K
        p[K.P_TW_LINER] = q.T_wall_liner_K
        p[K.P_LHV] = q.fuel_lhv_J_kg
        p[K.P_YO2_AIR] = gas.air_mass_fractions()[1]
        p[K.P_NU_O2] = gas.fuel_product_vector(q.fuel_hc_ratio_1)[1]
        p[K.P_CN] = q.cetane_number_1
        p[K.P_WA] = q.watson_a_1
        p[K.P_WB] = q.watson_b_1
        p[K.P_WC] = q.watson_c_1
        p[K.P_K1C] = q.watson_k1_coef_1
        p[K.P_K1E] = q.watson_k1_exp_1
        p[K.P_K2] = q.watson_k2_1
        p[K.P_K3C] = q.watson_k3_coef_1
        p[K.P_K3E] = q.watson_k3_exp_1
        p[K.P_K4C] = q.watson_k4_coef_1
        p[K.P_K4E] = q.watson_k4_exp_1
        p[K.P_WDUR] = q.watson_duration_deg * DEG_RAD
        p[K.P_WDUR_PHI_EXP] = q.watson_duration_phi_exp_1
        p[K.P_WDUR_SPD_EXP] = q.watson_duration_speed_exp_1
        p[K.P_WDUR_REF_OMEGA] = q.watson_duration_ref_speed_rpm * RPM_RAD_S
        p[K.P_INJ_DELAY] = q.injection_delay_ms * MS_S
        p[K.P_SMOKE_LOSS] = q.smoke_loss_scale_1
        p[K.P_CFA] = q.cf_a_Pa
        p[K.P_CFB] = q.cf_b_1
        p[K.P_CFC] = q.cf_c_Pa_s_m
        p[K.P_CFD] = q.cf_d_Pa_s2_m2
        p[K.P_AFR_ST] = gas.stoichiometric_afr(q.fuel_hc_ratio_1)
        p[K.P_TH : K.P_TH + gas.TH_SIZE] = gas.pack_thermo(q.fuel_hc_ratio_1)
        n = len(q.table_speed_rpm)
        tables = np.zeros(K.TB_DATA + 3 * n)
        tables[K.TB_N] = n
        tables[K.TB_DATA : K.TB_DATA + n] = np.asarray(q.table_speed_rpm) * RPM_RAD_S
        tables[K.TB_DATA + n : K.TB_DATA + 2 * n] = np.asarray(q.full_load_fuel_mg_per_cycle) * MG_KG
        tables[K.TB_DATA + 2 * n : K.TB_DATA + 3 * n] = np.asarray(q.mbt_soi_deg_btdc) * DEG_RAD
        return p, tables

    def kernel_args(self) -> tuple[np.ndarray, np.ndarray]:
        """(p, tables) float64 arrays for :func:`mobilecosim.engine.kernel.engine_advance` (copies)."""
        return self._p.copy(), self._tables.copy()

    @property
    def state_names(self) -> list[str]:
        """Name of every entry of the state array (length ``kernel.state_size``; the per-cylinder names are
        :data:`CYL_STATE_NAMES`, in the order of the kernel's ``C_*`` constants)."""
        n = self.n_cylinders
        names = ["theta_rad"]
        vols = ["intake_manifold", "exhaust_manifold"] + [f"cyl{k}" for k in range(n)]
        for v in vols:
            names += [f"{v}.{c}" for c in VOL_STATE_NAMES]
        cyl = CYL_STATE_NAMES
        for k in range(n):
            names += [f"cyl{k}.{c}" for c in cyl]
        if len(names) != K.state_size(n):
            raise RuntimeError(f"engine state names: {len(names)} for {K.state_size(n)} entries")
        return names

    def describe_state(self, state: np.ndarray) -> dict[str, Any]:
        """Named physical view of a state array: crank angle [deg], and per volume (intake_manifold,
        exhaust_manifold, cyl0..) mass [kg], temperature [K], pressure [Pa], volume [m^3], burned-fuel mass
        fraction [-] and species mole fractions."""
        q = self.params
        n = self.n_cylinders
        st = np.asarray(state, dtype=np.float64)
        out: dict[str, Any] = {"theta_deg": math.degrees(st[K.S_THETA])}
        vols = ["intake_manifold", "exhaust_manifold"] + [f"cyl{k}" for k in range(n)]
        geo = (q.bore_m, q.stroke_m, q.conrod_m, q.compression_ratio_1)
        for v, name in enumerate(vols):
            b = K.vol_base(v)
            m, F, T = st[b + K.V_M], st[b + K.V_F], st[b + K.V_T]
            if v == 0:
                V = q.intake_manifold_volume_m3
            elif v == 1:
                V = q.exhaust_manifold_volume_m3
            else:
                V = cylinder_volume((st[K.S_THETA] - (v - 2) * FOUR_PI / n) % FOUR_PI, *geo)
            y = F / m if m > 0 else 0.0
            out[name] = {
                "m_kg": m,
                "T_K": T,
                "p_Pa": m * gas.gas_constant(self._p, K.P_TH, y) * T / V,
                "V_m3": V,
                "y_burned": y,
                "mole_fractions": self.mole_fractions(y),
            }
        return out

    def mole_fractions(self, y_burned: float) -> dict[str, float]:
        """Species mole fractions of air + complete-combustion products at burned-fuel mass fraction y [-]."""
        Y = gas.mass_fractions(y_burned, self.params.fuel_hc_ratio_1)
        n = Y / gas.MOLAR_MASS_KG_KMOL
        return {s: float(x) for s, x in zip(gas.SPECIES, n / n.sum())}

    def _u_s(self, T: float, y: float = 0.0) -> float:
        h, _ = gas.h_cp(self._p, K.P_TH, y, T)
        return h - gas.gas_constant(self._p, K.P_TH, y) * T

    def initial_state(
        self,
        speed_rpm: float | None = None,
        fuel_mg_per_cycle: float = 0.0,
        soi_deg_btdc: float | None = None,
        cycles: int = 0,
    ) -> np.ndarray:
        """A new state array: manifolds at ambient, cylinders filled with ambient air (compressed polytropically
        when their valves are closed), crank angle 0. With ``cycles > 0`` the engine is then run that many cycles
        at ``speed_rpm`` [r/min] with ``fuel_mg_per_cycle`` [mg] (motored if 0) to start near a periodic state."""
        q = self.params
        n = self.n_cylinders
        st = np.zeros(K.state_size(n))
        p_a, T_a = q.p_ambient_Pa, q.T_ambient_K
        R = gas.gas_constant(self._p, K.P_TH, 0.0)
        u_a = self._u_s(T_a)
        for v, vol in ((0, q.intake_manifold_volume_m3), (1, q.exhaust_manifold_volume_m3)):
            b = K.vol_base(v)
            m = p_a * vol / (R * T_a)
            st[b + K.V_M], st[b + K.V_E], st[b + K.V_F], st[b + K.V_T] = m, m * u_a, 0.0, T_a
        ivc, evo = self._p[K.P_IVC], self._p[K.P_EVO]
        geo = (q.bore_m, q.stroke_m, q.conrod_m, q.compression_ratio_1)
        v_ivc = cylinder_volume(ivc, *geo)
        npoly = q.motored_polytropic_exponent_1
        for k in range(n):
            psi = (-k * FOUR_PI / n) % FOUR_PI
            V = cylinder_volume(psi, *geo)
            closed = (psi - ivc) % FOUR_PI < (evo - ivc) % FOUR_PI
            ratio = v_ivc / V if closed else 1.0
            pc, Tc = p_a * ratio**npoly, T_a * ratio ** (npoly - 1.0)
            m = pc * V / (R * Tc)
            b = K.vol_base(2 + k)
            st[b + K.V_M], st[b + K.V_E], st[b + K.V_F], st[b + K.V_T] = m, m * self._u_s(Tc), 0.0, Tc
            c = K.cyl_base(n, k)
            st[c + K.C_P_REF], st[c + K.C_T_REF], st[c + K.C_V_REF] = p_a, T_a, v_ivc
            st[c + K.C_XNORM] = 1.0
            st[c + K.C_DUR] = self._p[K.P_WDUR]
            st[c + K.C_PMAX_LAST] = st[c + K.C_PMAX_CYC] = p_a * q.compression_ratio_1**npoly
        if cycles > 0:
            if speed_rpm is None:
                raise InputError("initial_state: speed_rpm is required when cycles > 0")
            self._check_inputs(speed_rpm, fuel_mg_per_cycle, soi_deg_btdc, DEFAULT_CA_STEP_DEG)
            soi = self.mbt_soi_deg(speed_rpm) if soi_deg_btdc is None else soi_deg_btdc
            omega = speed_rpm * RPM_RAD_S
            acc = np.zeros(K.N_ACC)
            for _ in range(int(cycles)):
                K.engine_advance(
                    st,
                    self._p,
                    self._tables,
                    omega,
                    fuel_mg_per_cycle * MG_KG,
                    soi * DEG_RAD,
                    FOUR_PI / omega,
                    DEFAULT_CA_STEP_DEG * DEG_RAD,
                    acc,
                )
            self._check_status(acc, speed_rpm, fuel_mg_per_cycle, soi)
        return st

    # ---- operating points --------------------------------------------------------------------------------
    def _check_inputs(self, speed_rpm, fuel_mg, soi_deg, ca_step_deg):
        lo, hi = self.speed_range_rpm
        check_range("speed_rpm", speed_rpm, lo, hi, unit="r/min")
        fmax = self.stoichiometric_fuel_limit_mg()
        v = check_range("fuel_mg_per_cycle", fuel_mg, 0.0, None, unit="mg")
        if v > fmax:
            raise InputError(
                f"fuel_mg_per_cycle={v:g} mg is richer than stoichiometric: at most {fmax:.4g} mg per "
                f"cylinder and cycle even with the cylinder swept full of ambient air "
                f"(AFR_st = {self.afr_stoich:.3g})",
                key="fuel_mg_per_cycle",
                value=v,
            )
        if soi_deg is not None:
            slo, shi = self.soi_range_deg_btdc
            check_range("soi_deg_btdc", soi_deg, slo, shi, unit="deg BTDC")
        check_range("ca_step_deg", ca_step_deg, 0.05, 5.0, unit="deg CA")

    def _check_status(self, acc, speed_rpm, fuel_mg, soi=float("nan")):
        st = int(acc[K.A_STATUS])
        if st & K.STATUS_BAD_STATE:
            raise SimulationError(
                f"engine kernel: unphysical state (temperature outside [{K.T_MIN_K:g}, "
                f"{K.T_MAX_K:g}] K or non-positive mass) at speed {speed_rpm:g} r/min, "
                f"fuel {fuel_mg:g} mg"
            )
        if st & K.STATUS_INCOMPLETE:
            raise InputError(
                f"less than {K.X_B_MIN_AT_EVO:.0%} of the fuel burned before exhaust valve opening at "
                f"{speed_rpm:g} r/min, fuel {fuel_mg:g} mg, SOI {soi:g} deg BTDC: the ignition delay at "
                f"this start of injection is too long (choose a SOI nearer TDC)"
            )
        if st & K.STATUS_FUEL_CLIPPED:
            raise InputError(
                f"fuel_mg_per_cycle={fuel_mg:g} mg is richer than stoichiometric for the air trapped "
                f"at {speed_rpm:g} r/min"
            )

    def run_point(
        self,
        speed_rpm: float,
        fuel_mg_per_cycle: float,
        soi_deg_btdc: float | None = None,
        ca_step_deg: float = DEFAULT_CA_STEP_DEG,
        *,
        state: np.ndarray | None = None,
        trace: bool = False,
        rel_tol: float = CONV_REL_TOL,
        max_cycles: int = MAX_CYCLES,
    ) -> PointResult:
        """Run one operating point at constant speed to cyclic convergence.

        speed_rpm [r/min], fuel_mg_per_cycle [mg per cylinder and cycle], soi_deg_btdc [deg CA before firing TDC;
        None = calibrated MBT table], ca_step_deg [deg CA inner step]. ``state``: optional start state (warm start,
        not modified). ``trace``: keep the crank-resolved trace of cylinder 0 of the last cycle (kernel TR_* columns).
        Energies in the result are per engine cycle (all cylinders).
        """
        self._check_inputs(speed_rpm, fuel_mg_per_cycle, soi_deg_btdc, ca_step_deg)
        soi = self.mbt_soi_deg(speed_rpm) if soi_deg_btdc is None else float(soi_deg_btdc)
        omega = speed_rpm * RPM_RAD_S
        st = self.initial_state() if state is None else np.array(state, dtype=np.float64, copy=True)
        if st.shape != (K.state_size(self.n_cylinders),):
            raise InputError(f"state has shape {st.shape}, expected ({K.state_size(self.n_cylinders)},)")
        period = FOUR_PI / omega
        dth = ca_step_deg * DEG_RAD
        n_steps = int(math.ceil(FOUR_PI / dth - K.STEP_COUNT_RTOL))
        tr = np.zeros((n_steps if trace else 0, K.N_TR))
        fuel_kg = fuel_mg_per_cycle * MG_KG
        prev = None
        acc = np.zeros(K.N_ACC)
        cycles = 0
        converged = False
        while cycles < max_cycles:
            acc[:] = 0.0
            K._advance(st, self._p, self._tables, omega, fuel_kg, soi * DEG_RAD, period, dth, acc, tr)
            cycles += 1
            self._check_status(acc, speed_rpm, fuel_mg_per_cycle, soi)
            cur = np.array([acc[K.A_IND_WORK], acc[K.A_AIR_IN], acc[K.A_TEM_DT]])
            if prev is not None and cycles >= MIN_CYCLES:
                scale = np.array(
                    [
                        max(abs(cur[0]), acc[K.A_FUEL_ENERGY] * WORK_SCALE_FUEL_SHARE, WORK_SCALE_MIN_J),
                        abs(cur[1]),
                        abs(cur[2]),
                    ]
                )
                if np.all(np.abs(cur - prev) <= rel_tol * scale):
                    converged = True
                    break
            prev = cur
        if not converged:
            raise SimulationError(
                f"engine point {speed_rpm:g} r/min, {fuel_mg_per_cycle:g} mg, SOI {soi:g} deg: "
                f"no cyclic convergence within {max_cycles} cycles (rel. tol {rel_tol:g})"
            )
        return self._result(acc, st, tr if trace else None, speed_rpm, fuel_mg_per_cycle, soi, ca_step_deg, cycles)

    def _result(self, acc, st, tr, speed_rpm, fuel_mg, soi, ca_step_deg, cycles) -> PointResult:
        vd = self.displacement_m3
        w_i, w_f, w_b = acc[K.A_IND_WORK], acc[K.A_FRIC_WORK], acc[K.A_BRAKE_WORK]
        q_f, q_w, h_x = acc[K.A_FUEL_ENERGY], acc[K.A_WALL_HEAT], acc[K.A_EXH_ENTH]
        t_cycle = acc[K.A_TIME]
        torque = w_b / FOUR_PI
        power = w_b / t_cycle
        m_inj = acc[K.A_FUEL_INJ]
        air = acc[K.A_AIR_IN]
        bsfc = m_inj / w_b * G_KWH_PER_KG_J if w_b > 0 and m_inj > 0 else 0.0
        lam = air / (m_inj * self.afr_stoich) if m_inj > 0 else 0.0
        q_m = acc[K.A_MAN_HEAT]
        # chemical energy of the fuel burned (LHV x mass); the heat released q_f is eta_c of it (smoke-limit loss)
        q_chem = self.params.fuel_lhv_J_kg * acc[K.A_FUEL_BURNED]
        e_err = (q_f - w_i - q_w - q_m - h_x) / q_f if q_f > 0 else 0.0
        m_in = air + acc[K.A_FUEL_BURNED]
        m_err = (m_in - acc[K.A_EXH_OUT]) / m_in if m_in > 0 else 0.0
        res = PointResult(
            speed_rpm=float(speed_rpm),
            torque_Nm=torque,
            power_kW=power / KW_W,
            bsfc_g_kWh=bsfc,
            soi_deg_btdc=float(soi),
            fuel_mg_per_cycle=float(fuel_mg),
            imep_bar=w_i / vd / BAR_PA,
            pmax_bar=acc[K.A_PMAX] / BAR_PA,
            lambda_=lam,
            volumetric_efficiency=air / (self.ambient_density_kg_m3 * vd),
            exhaust_temperature_K=acc[K.A_TEM_DT] / t_cycle,
            soi_dynamic_deg_btdc=self.dynamic_soi_deg_btdc(float(soi), float(speed_rpm)),
            burn_duration_deg=st[K.cyl_base(self.n_cylinders, 0) + K.C_DUR] / DEG_RAD if m_inj > 0 else 0.0,
            fmep_bar=w_f / vd / BAR_PA,
            pmep_bar=-acc[K.A_PUMP_WORK] / vd / BAR_PA,
            indicated_efficiency=w_i / q_chem if q_chem > 0 else 0.0,
            combustion_efficiency=q_f / q_chem if q_chem > 0 else 1.0,
            fuel_energy_J=q_f,
            indicated_work_J=w_i,
            brake_work_J=w_b,
            friction_work_J=w_f,
            wall_heat_J=q_w,
            manifold_heat_J=q_m,
            exhaust_enthalpy_net_J=h_x,
            energy_balance_error=e_err,
            mass_balance_error=m_err,
            cycles=cycles,
            ca_step_deg=float(ca_step_deg),
            state=st,
            trace=tr,
            exhaust_mole_fractions=self.mole_fractions(st[K.vol_base(1) + K.V_F] / st[K.vol_base(1) + K.V_M]),
        )
        for k, v in res.to_dict().items():
            if isinstance(v, float) and not math.isfinite(v):
                raise SimulationError(f"engine point {speed_rpm:g} r/min: result '{k}' is not finite")
        return res

    def full_load(self, speeds_rpm=None, ca_step_deg: float = DEFAULT_CA_STEP_DEG) -> list[PointResult]:
        """Full-load points with the calibrated fuel curve and MBT SOI table; default at the table speeds (the data
        sheet's full-load range; 1000..2400 r/min step 100 for the paper's engine)."""
        if speeds_rpm is None:
            speeds_rpm = self.params.table_speed_rpm
        out = []
        st = None
        for n in speeds_rpm:
            r = self.run_point(float(n), self.full_load_fuel_mg(float(n)), None, ca_step_deg, state=st)
            st = r.state
            out.append(r)
        return out
