"""Parameter schema of the crank-angle Diesel engine (values SI unless the key names another unit)."""

from __future__ import annotations

from pydantic import field_validator, model_validator

from mobilecosim.params.schema import P, ParameterSet


class EngineParams(ParameterSet):
    """Validated parameters of the 4-stroke naturally aspirated DI Diesel engine model."""

    kind = "engine"

    # geometry
    n_cylinders_1: int = P(unit="1", doc="number of cylinders (equally spaced firing)", ge=1, le=12)
    bore_m: float = P(unit="m", doc="cylinder bore", gt=0.03, le=0.3)
    stroke_m: float = P(unit="m", doc="piston stroke", gt=0.03, le=0.4)
    conrod_m: float = P(unit="m", doc="connecting-rod length (centre to centre)", gt=0.05, le=1.0)
    compression_ratio_1: float = P(unit="1", doc="geometric compression ratio", gt=8.0, le=25.0)

    # ambient and manifolds
    p_ambient_Pa: float = P(unit="Pa", doc="ambient pressure", ge=5.0e4, le=1.2e5)
    T_ambient_K: float = P(unit="K", doc="ambient temperature", ge=230.0, le=330.0)
    intake_manifold_volume_m3: float = P(unit="m^3", doc="intake manifold + air-filter box volume", gt=1e-5, le=0.05)
    exhaust_manifold_volume_m3: float = P(unit="m^3", doc="exhaust manifold + pipe volume", gt=1e-5, le=0.05)
    air_filter_area_m2: float = P(
        unit="m^2", doc="effective flow area Cd*A of the air filter / intake restriction", gt=1e-6, le=0.05
    )
    exhaust_restriction_area_m2: float = P(
        unit="m^2", doc="effective flow area Cd*A of the exhaust system / muffler", gt=1e-6, le=0.05
    )
    flow_laminar_dp_Pa: float = P(
        unit="Pa", doc="pressure difference below which orifice flow is linear in dp", gt=1.0, le=2.0e4
    )

    # valves (angles in crank degrees)
    intake_valve_diameter_m: float = P(
        unit="m",
        doc="intake valve reference (inner seat) diameter, all intake valves of a cylinder lumped",
        gt=0.005,
        le=0.15,
    )
    exhaust_valve_diameter_m: float = P(unit="m", doc="exhaust valve reference diameter, lumped", gt=0.005, le=0.15)
    intake_valve_max_lift_m: float = P(unit="m", doc="maximum intake valve lift", gt=1e-3, le=0.03)
    exhaust_valve_max_lift_m: float = P(unit="m", doc="maximum exhaust valve lift", gt=1e-3, le=0.03)
    ivo_deg_btdc: float = P(unit="deg CA", doc="intake valve opening before gas-exchange TDC", ge=-20.0, le=60.0)
    ivc_deg_abdc: float = P(unit="deg CA", doc="intake valve closing after BDC", ge=0.0, le=90.0)
    evo_deg_bbdc: float = P(unit="deg CA", doc="exhaust valve opening before BDC", ge=0.0, le=90.0)
    evc_deg_atdc: float = P(unit="deg CA", doc="exhaust valve closing after gas-exchange TDC", ge=-20.0, le=60.0)
    valve_cd_low_lift_1: float = P(
        unit="1", doc="valve discharge coefficient at L/D -> 0 (curtain area)", gt=0.2, le=1.0
    )
    valve_cd_ld025_1: float = P(
        unit="1", doc="valve discharge coefficient at L/D = 0.25 (curtain area)", gt=0.2, le=1.0
    )

    # wall heat transfer
    woschni_c1_gas_exchange_1: float = P(unit="1", doc="Woschni C1 during gas exchange", gt=0.0, le=20.0)
    woschni_c1_compression_1: float = P(
        unit="1", doc="Woschni C1 during compression, combustion, expansion", gt=0.0, le=20.0
    )
    woschni_c2_m_s_K: float = P(unit="m/(s K)", doc="Woschni C2 during combustion and expansion", ge=0.0, le=0.02)
    woschni_swirl_coef_gas_exchange_1: float = P(
        unit="1", doc="Woschni swirl term during gas exchange: C1 = C1_gx + coef c_u/c_m", ge=0.0, le=2.0
    )
    woschni_swirl_coef_closed_1: float = P(
        unit="1",
        doc="Woschni swirl term during compression, combustion, expansion: C1 = C1_cp + coef c_u/c_m",
        ge=0.0,
        le=2.0,
    )
    swirl_ratio_1: float = P(
        unit="1",
        doc="swirl ratio R_s = paddle-wheel speed / engine speed (steady-flow rig); c_u/c_m = pi B R_s / (2 S)",
        ge=0.0,
        le=6.0,
    )
    woschni_scale_1: float = P(unit="1", doc="multiplier on the Woschni coefficient", ge=0.0, le=5.0)
    motored_polytropic_exponent_1: float = P(
        unit="1", doc="polytropic exponent of the motored pressure in Woschni", ge=1.2, le=1.4
    )
    piston_area_factor_1: float = P(
        unit="1", doc="piston crown + bowl area / bore area (heat-transfer area)", ge=1.0, le=3.0
    )
    exhaust_manifold_ua_W_K: float = P(
        unit="W/K", doc="heat-loss conductance exhaust manifold gas -> ambient", ge=0.0, le=500.0
    )
    T_wall_head_K: float = P(unit="K", doc="cylinder head wall temperature", ge=300.0, le=900.0)
    T_wall_piston_K: float = P(unit="K", doc="piston crown temperature", ge=300.0, le=900.0)
    T_wall_liner_K: float = P(unit="K", doc="liner wall temperature", ge=300.0, le=900.0)

    # fuel and combustion
    fuel_lhv_J_kg: float = P(unit="J/kg", doc="lower heating value of the fuel", ge=3.5e7, le=5.0e7)
    fuel_hc_ratio_1: float = P(unit="1", doc="molar H/C ratio of the CH_y fuel surrogate", ge=1.0, le=2.5)
    cetane_number_1: float = P(unit="1", doc="fuel cetane number (Hardenberg-Hase)", ge=30.0, le=70.0)
    watson_a_1: float = P(unit="1", doc="Watson beta = 1 - a phi^b / tau^c: a", ge=0.0, le=2.0)
    watson_b_1: float = P(unit="1", doc="Watson beta: b", ge=0.0, le=2.0)
    watson_c_1: float = P(unit="1", doc="Watson beta: c", ge=0.0, le=2.0)
    watson_k1_coef_1: float = P(unit="1", doc="Watson K1 = 2 + coef (tau_ms N_rpm)^exp: coef", ge=0.0, le=1e-5)
    watson_k1_exp_1: float = P(unit="1", doc="Watson K1: exponent", ge=0.0, le=4.0)
    watson_k2_1: float = P(unit="1", doc="Watson K2", ge=1.0, le=1e5)
    watson_k3_coef_1: float = P(unit="1", doc="Watson K3 = coef / phi^exp: coef", gt=0.1, le=100.0)
    watson_k3_exp_1: float = P(unit="1", doc="Watson K3: exponent", ge=0.0, le=2.0)
    watson_k4_coef_1: float = P(unit="1", doc="Watson K4 = coef K3^exp: coef", gt=0.05, le=5.0)
    watson_k4_exp_1: float = P(unit="1", doc="Watson K4: exponent", ge=0.0, le=2.0)
    watson_duration_deg: float = P(
        unit="deg CA",
        doc="Watson combustion duration dtheta_comb at phi = 1 and the reference speed (scaled as phi^a (n/n_ref)^b)",
        ge=20.0,
        le=300.0,
    )
    watson_duration_phi_exp_1: float = P(
        unit="1", doc="exponent a of the equivalence ratio in the combustion duration (Woschni-Anisits)", ge=0.0, le=2.0
    )
    watson_duration_speed_exp_1: float = P(
        unit="1", doc="exponent b of the speed ratio in the combustion duration (Woschni-Anisits)", ge=0.0, le=2.0
    )
    watson_duration_ref_speed_rpm: float = P(
        unit="r/min", doc="reference speed n_ref of the combustion duration", ge=300.0, le=6000.0
    )
    injection_delay_ms: float = P(
        unit="ms",
        doc="injection delay of the pump-line-nozzle system: the fuel enters "
        "the cylinder this long after the static (pump) timing",
        ge=0.0,
        le=3.0,
    )
    smoke_loss_scale_1: float = P(
        unit="1",
        doc="scale s on Blair's CI combustion-efficiency loss near the smoke "
        "limit: heat released = (1 - s (1 - eta_lambda)) LHV; 0 = complete combustion",
        ge=0.0,
        le=1.0,
    )

    # friction (Chen-Flynn, SI)
    cf_a_Pa: float = P(unit="Pa", doc="Chen-Flynn constant term A", ge=0.0, le=5e5)
    cf_b_1: float = P(unit="1", doc="Chen-Flynn peak-pressure coefficient B", ge=0.0, le=0.05)
    cf_c_Pa_s_m: float = P(unit="Pa s/m", doc="Chen-Flynn piston-speed coefficient C", ge=0.0, le=1e5)
    cf_d_Pa_s2_m2: float = P(unit="Pa s^2/m^2", doc="Chen-Flynn piston-speed^2 coefficient D", ge=0.0, le=1e4)

    # operating limits (validated by callers)
    speed_min_rpm: float = P(unit="r/min", doc="lowest speed the model is validated for", ge=300.0, le=2000.0)
    speed_max_rpm: float = P(unit="r/min", doc="highest speed the model is validated for", ge=1500.0, le=6000.0)
    soi_min_deg_btdc: float = P(
        unit="deg CA", doc="latest allowed start of injection (negative = after TDC)", ge=-30.0, le=0.0
    )
    soi_max_deg_btdc: float = P(unit="deg CA", doc="earliest allowed start of injection", ge=5.0, le=60.0)

    # calibrated full-load tables (engineering units, unit in the key)
    table_speed_rpm: list[float] = P(unit="r/min", doc="speed nodes of the full-load and SOI tables (ascending)")
    full_load_fuel_mg_per_cycle: list[float] = P(
        unit="mg/(cyl cycle)", doc="full-load injected fuel per cylinder and cycle at the table speeds"
    )
    mbt_soi_deg_btdc: list[float] = P(unit="deg CA", doc="MBT start of injection at the table speeds")
    target_torque_Nm: list[float] = P(
        unit="N m", doc="full-load brake torque target at the table speeds (smooth curve through the data-sheet points)"
    )

    @field_validator("table_speed_rpm")
    @classmethod
    def _ascending(cls, v: list[float]) -> list[float]:
        if len(v) < 2 or any(b <= a for a, b in zip(v, v[1:])):
            raise ValueError("must hold at least 2 strictly ascending speeds")
        return v

    @field_validator("full_load_fuel_mg_per_cycle")
    @classmethod
    def _fuel_range(cls, v: list[float]) -> list[float]:
        if any(not (0.0 < x <= 300.0) for x in v):
            raise ValueError("every fuel mass must lie in (0, 300] mg per cylinder and cycle")
        return v

    @field_validator("target_torque_Nm")
    @classmethod
    def _torque_range(cls, v: list[float]) -> list[float]:
        if any(not (0.0 < x <= 5000.0) for x in v):
            raise ValueError("every target torque must lie in (0, 5000] N m")
        return v

    @model_validator(mode="after")
    def _consistent(self):
        n = len(self.table_speed_rpm)
        for key in ("full_load_fuel_mg_per_cycle", "mbt_soi_deg_btdc", "target_torque_Nm"):
            if len(getattr(self, key)) != n:
                raise ValueError(f"'{key}' must have as many entries as 'table_speed_rpm' ({n})")
        for s in self.mbt_soi_deg_btdc:
            if not (self.soi_min_deg_btdc <= s <= self.soi_max_deg_btdc):
                raise ValueError(
                    f"'mbt_soi_deg_btdc' entry {s} outside [soi_min_deg_btdc, soi_max_deg_btdc] = "
                    f"[{self.soi_min_deg_btdc}, {self.soi_max_deg_btdc}]"
                )
        if self.speed_max_rpm <= self.speed_min_rpm:
            raise ValueError("'speed_max_rpm' must exceed 'speed_min_rpm'")
        a = 0.5 * self.stroke_m
        if self.conrod_m <= 1.5 * a:
            raise ValueError(f"'conrod_m' = {self.conrod_m} must exceed 1.5 x crank radius ({1.5 * a:g} m)")
        return self
