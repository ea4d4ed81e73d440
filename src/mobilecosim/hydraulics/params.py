"""Parameter-set schemas of the hydraulic domain: fluid, pump (with barrel and loss model), circuit (compensators,
valve, volumes; the solver settings are in :mod:`mobilecosim.hydraulics.solver`). Values are SI; every key carries
its unit in its name. Shipped sets live in ``mobilecosim/params/sets/{fluid,pump,circuit}/``; each value there has
its source."""

from __future__ import annotations

from mobilecosim.hydraulics.solver import MOVED_FROM_CIRCUIT
from mobilecosim.params.schema import P, ParameterSet


class FluidParams(ParameterSet):
    """Hydraulic oil at a set temperature: density, viscosity, effective bulk modulus with entrained air."""

    kind = "fluid"
    density_kg_m3: float = P(unit="kg/m^3", doc="oil density at the set temperature", gt=700, lt=1100)
    kinematic_viscosity_m2_s: float = P(
        unit="m^2/s", doc="kinematic viscosity at the set temperature", gt=1e-7, lt=1e-3
    )
    temperature_K: float = P(unit="K", doc="oil temperature the set stands for (documentation)", gt=250, lt=420)
    bulk_modulus_liquid_Pa: float = P(unit="Pa", doc="bulk modulus of air-free oil", gt=1e8, lt=5e9)
    air_fraction_1: float = P(unit="1", doc="entrained air volume fraction at atmospheric pressure", ge=0, lt=0.2)
    polytropic_index_1: float = P(
        unit="1", doc="polytropic index of the air (1 isothermal, 1.4 adiabatic)", ge=1.0, le=1.4
    )
    p_atm_Pa: float = P(unit="Pa", doc="atmospheric pressure (gauge pressures are relative to it)", gt=5e4, lt=1.2e5)
    p_abs_min_Pa: float = P(
        unit="Pa", doc="floor of absolute pressure in the bulk-modulus law (cavitation)", gt=0, lt=1e5
    )


class PumpParams(ParameterSet):
    """Variable-displacement swash-plate pump: displacement, loss model, swash-plate dynamics, actuator,
    piston-level barrel geometry (for the p_act surface) and the fitted p_act surface coefficients."""

    kind = "pump"
    displacement_max_m3_rev: float = P(unit="m^3/rev", doc="geometric displacement at full stroke", gt=1e-6, lt=1e-3)
    alpha_max_rad: float = P(unit="rad", doc="swash angle at full stroke", gt=0.05, lt=0.45)
    speed_min_rpm: float = P(unit="r/min", doc="lowest speed of the barrel-torque map", gt=0, lt=5000)
    speed_max_rpm: float = P(unit="r/min", doc="highest speed of the barrel-torque map", gt=0, lt=6000)
    p_inlet_Pa: float = P(unit="Pa", doc="pump inlet pressure (gauge)", ge=-0.8e5, le=5e5)
    # loss model (Wilson / McCandlish-Dorey / Schloesser structure, D per radian)
    leak_laminar_Cs_1: float = P(unit="1", doc="laminar leakage coefficient: Q_L = Cs*D*dp/mu", ge=0, lt=1e-6)
    compress_Vr_1: float = P(unit="1", doc="dead-volume ratio of the compressibility loss term", ge=0, lt=5)
    torque_viscous_Cv_1: float = P(unit="1", doc="viscous torque loss coefficient: T = Cv*mu*D*omega", ge=0, lt=1e7)
    torque_coulomb_Cf_1: float = P(unit="1", doc="pressure-proportional torque loss: T = Cf*D*dp", ge=0, lt=0.5)
    torque_hydrodynamic_Ch_1: float = P(
        unit="1", doc="hydrodynamic torque loss: T = Ch*rho*D^(5/3)*omega^2", ge=0, lt=1e3
    )
    torque_constant_Nm: float = P(unit="N m", doc="constant torque loss (seals, bearings)", ge=0, lt=50)
    # swash plate and actuator
    swash_inertia_kg_m2: float = P(unit="kg m^2", doc="equivalent swash-plate inertia J_eq (Eq. 2)", gt=1e-5, lt=1)
    swash_damping_Nms_rad: float = P(unit="N m s/rad", doc="swash viscous friction c (Eq. 2)", ge=0, lt=1e3)
    swash_stop_stiffness_Nm_rad: float = P(unit="N m/rad", doc="end-stop contact stiffness", gt=1e3, lt=1e10)
    swash_stop_damping_Nms_rad: float = P(unit="N m s/rad", doc="end-stop contact damping", ge=0, lt=1e6)
    actuator_area_m2: float = P(unit="m^2", doc="control actuator piston area A_act (Eq. 3)", gt=1e-6, lt=1e-2)
    actuator_arm_m: float = P(unit="m", doc="control actuator arm d_act (Eq. 3)", gt=1e-3, lt=0.5)
    actuator_dead_volume_m3: float = P(unit="m^3", doc="actuator chamber volume at full stroke", gt=1e-7, lt=1e-2)
    # piston-level barrel model (source of the p_act surface data)
    pistons_1: int = P(unit="1", doc="number of pistons", ge=3, le=15)
    piston_diameter_m: float = P(unit="m", doc="piston diameter", gt=1e-3, lt=0.1)
    pitch_radius_m: float = P(unit="m", doc="piston pitch radius on the barrel", gt=1e-3, lt=0.2)
    piston_dead_volume_m3: float = P(unit="m^3", doc="piston chamber dead volume", gt=1e-8, lt=1e-3)
    piston_mass_kg: float = P(unit="kg", doc="piston + slipper mass", gt=1e-3, lt=2)
    valve_plate_index_rad: float = P(unit="rad", doc="valve plate indexing toward early delivery", ge=-0.5, le=0.5)
    valve_plate_dead_angle_rad: float = P(unit="rad", doc="angle from dead centre to full port opening", gt=0, lt=0.8)
    relief_groove_area_m2: float = P(unit="m^2", doc="relief groove (silencing notch) area", gt=0, lt=1e-3)
    port_area_m2: float = P(unit="m^2", doc="kidney port area at full opening", gt=1e-7, lt=1e-2)
    bias_spring_torque_Nm: float = P(unit="N m", doc="bias spring torque (stroking) at full stroke", ge=0, lt=1e4)
    bias_spring_rate_Nm_rad: float = P(
        unit="N m/rad", doc="bias spring rate (torque rises as alpha falls)", ge=0, lt=1e5
    )
    # fitted black-box surface p_act(p_D, alpha, n) (Eq. 3); form in hydraulics.barrel
    pact_fit_degrees_1: list[int] = P(unit="1", doc="polynomial degrees in (p_D, alpha, n) of the p_act fit")
    pact_fit_p_ref_Pa: float = P(unit="Pa", doc="pressure scale of the p_act fit", gt=0)
    pact_fit_n_ref_rpm: float = P(unit="r/min", doc="speed scale of the p_act fit", gt=0)
    pact_fit_coeffs_Pa: list[float] = P(unit="Pa", doc="coefficients of the p_act fit (order in barrel.py)")


class CircuitParams(ParameterSet):
    """Load-sensing circuit: flow and pressure compensators, flow-control valve, volumes (physics only: the solver
    settings are :class:`mobilecosim.hydraulics.solver.SolverSettings`)."""

    kind = "circuit"
    moved_keys = MOVED_FROM_CIRCUIT
    margin_setting_Pa: float = P(unit="Pa", doc="flow-compensator setting (delivery minus LS pressure)", gt=1e5, lt=6e6)
    pc_setting_Pa: float = P(unit="Pa", doc="pressure-compensator setting (delivery pressure cap)", gt=2e6, lt=5e7)
    discharge_coefficient_1: float = P(unit="1", doc="orifice discharge coefficient", gt=0.3, le=1.0)
    dp_laminar_Pa: float = P(
        unit="Pa", doc="orifice regularisation: laminar below about this pressure drop", gt=0, lt=1e6
    )
    # flow compensator spool
    fc_area_m2: float = P(unit="m^2", doc="FC spool end area", gt=1e-7, lt=1e-3)
    fc_mass_kg: float = P(unit="kg", doc="FC spool mass", gt=1e-4, lt=1)
    fc_spring_N_m: float = P(unit="N/m", doc="FC spring rate", gt=0, lt=1e7)
    fc_damping_Ns_m: float = P(unit="N s/m", doc="FC spool viscous damping", ge=0, lt=1e4)
    fc_width_m: float = P(unit="m", doc="FC metering width (area gradient)", gt=1e-5, lt=0.1)
    fc_underlap_m: float = P(unit="m", doc="FC underlap (both edges open by this at centre)", ge=0, lt=1e-3)
    fc_stroke_m: float = P(unit="m", doc="FC spool stroke to each stop from centre", gt=1e-5, lt=1e-2)
    # pressure compensator spool
    pc_area_m2: float = P(unit="m^2", doc="PC spool end area", gt=1e-7, lt=1e-3)
    pc_mass_kg: float = P(unit="kg", doc="PC spool mass", gt=1e-4, lt=1)
    pc_spring_N_m: float = P(unit="N/m", doc="PC spring rate", gt=0, lt=1e7)
    pc_damping_Ns_m: float = P(unit="N s/m", doc="PC spool viscous damping", ge=0, lt=1e4)
    pc_width_m: float = P(unit="m", doc="PC metering width of the feed edge (delivery -> actuator)", gt=1e-5, lt=0.1)
    pc_return_width_m: float = P(
        unit="m", doc="PC area gradient of the return edge (actuator -> FC output, open at rest)", gt=1e-5, lt=0.1
    )
    pc_centre_m: float = P(
        unit="m", doc="PC travel from its rest stop to the metering position (reached at the setting)", gt=0, lt=1e-2
    )
    pc_underlap_m: float = P(
        unit="m", doc="PC underlap of feed and return edges at the metering position", ge=-1e-3, lt=1e-3
    )
    pc_stroke_m: float = P(unit="m", doc="PC spool stroke from rest to its far stop", gt=1e-5, lt=1e-2)
    spool_stop_stiffness_N_m: float = P(unit="N/m", doc="spool end-stop contact stiffness", gt=1e3, lt=1e11)
    spool_stop_damping_Ns_m: float = P(unit="N s/m", doc="spool end-stop contact damping", ge=0, lt=1e5)
    # lines, valve, load
    delivery_volume_m3: float = P(unit="m^3", doc="pump delivery line volume", gt=1e-6, lt=0.1)
    load_volume_m3: float = P(unit="m^3", doc="load-side volume between valve and load restriction", gt=1e-6, lt=0.1)
    ls_volume_m3: float = P(unit="m^3", doc="LS signal line + FC spring chamber volume", gt=1e-7, lt=1e-2)
    fc_pc_passage_volume_m3: float = P(
        unit="m^3", doc="passage between the FC output and the PC (series compensators)", gt=1e-8, lt=1e-3
    )
    ls_orifice_area_m2: float = P(unit="m^2", doc="LS line damping orifice area", gt=1e-9, lt=1e-4)
    valve_area_max_m2: float = P(unit="m^2", doc="flow-control valve area at full opening", gt=1e-7, lt=1e-2)
    check_crack_dp_Pa: float = P(unit="Pa", doc="load-holding check: fully open above this pressure drop", gt=0, lt=1e6)
    load_restriction_area_m2: float = P(
        unit="m^2", doc="default load outlet restriction area (transients)", gt=1e-8, lt=1e-2
    )
    p_tank_Pa: float = P(unit="Pa", doc="tank pressure (gauge)", ge=0, le=5e5)
    # anti-stall: engine-speed-sensing under-speed function of the pump control (docs/theory/pump.md)
    underspeed_threshold_rpm: float = P(
        unit="r/min", doc="shaft speed below which the under-speed function cuts the displacement", gt=100.0, lt=5000.0
    )
    underspeed_gain_1: float = P(
        unit="1", doc="displacement cut per relative speed deficit below the threshold", gt=0.0, le=100.0
    )
    underspeed_rate_1_s: float = P(
        unit="1/s", doc="rate limit of the displacement cut (both directions)", gt=0.0, le=1000.0
    )
    underspeed_cut_max_1: float = P(
        unit="1", doc="largest displacement cut (fraction of full displacement)", gt=0.0, lt=1.0
    )
    underspeed_margin_rpm: float = P(
        unit="r/min",
        doc="under-speed threshold below the governor's target speed "
        "(used when the circuit sees a target; else underspeed_threshold_rpm)",
        gt=0.0,
        lt=2000.0,
    )
    underspeed_filter_s: float = P(
        unit="s",
        doc="time constant of the first-order filter of the shaft speed the under-speed function senses",
        gt=1e-4,
        lt=10.0,
    )
