"""An engine parameter set from a data sheet alone: size-dependent values scaled from bore, stroke, cylinder count
and rated speed, everything else from a set of class defaults (``params/sets/engine_defaults/*.yaml``).

Size rules (each value carries its rule and source into the set; docs/theory/engine.md, "Engines from a data sheet"):

* connecting rod: l = (l/a) * stroke / 2 with l/a = 3.5 (correlations.md: 3.3-3.6 for this class);
* valves (2-valve head): intake reference diameter 0.44 bore, exhaust 0.38 bore, maximum lift L/D = 0.25
  (Heywood 1988 sec. 6.3: typical valve sizes of DI Diesels, L/D up to about 0.25);
* manifolds: intake (with air-filter box) 0.6 x displacement, exhaust 0.45 x displacement (assumed typical;
  the paper's engine set uses the same ratios);
* intake restriction: the effective area that gives INTAKE_DEPRESSION_PA at the rated air flow
  (volumetric efficiency TYPICAL_VOLUMETRIC_EFFICIENCY), A = Q / sqrt(2 dp / rho);
* exhaust restriction: the area that gives EXHAUST_BACK_PRESSURE_PA at the rated exhaust flow at
  TYPICAL_EXHAUST_TEMPERATURE_K;
* exhaust-manifold heat loss: h A with h = EXHAUST_MANIFOLD_H_W_M2K on an outer area
  EXHAUST_MANIFOLD_AREA_FACTOR * V_d^(2/3);
* validated speed range: the data sheet's full-load range widened by SPEED_MARGIN_RPM on both sides;
* reference speed of the Woschni-Anisits combustion duration: the rated speed (the calibration point);
* calibrated tables (fuel, MBT SOI, target torque at the table speeds): start estimates (the full-load curve of the
  data sheet, fuel at the rated BSFC, SOI at the data-sheet timing) that ``engine calibrate`` replaces.
"""

from __future__ import annotations

import math
from pathlib import Path

from mobilecosim.engine.datasheet import DEFAULT_TABLE_STEP_RPM, DataSheet
from mobilecosim.engine.gas import AIR_MOLE_FRACTIONS, MOLAR_MASS_KG_KMOL, R_UNIVERSAL_J_KMOL_K
from mobilecosim.engine.params import EngineParams
from mobilecosim.errors import ParameterError
from mobilecosim.params.schema import sets_dir
from mobilecosim.resolve import resolve_name_or_path
from mobilecosim.textio import load_yaml

DEFAULTS_KIND = "engine_defaults"
DEFAULT_DEFAULTS = "na_di_diesel"

CONROD_TO_CRANK_RADIUS = 3.5  # l/a, correlations.md: 3.3-3.6 for this class
INTAKE_VALVE_TO_BORE = 0.44  # Heywood 1988 sec. 6.3 (2-valve DI head)
EXHAUST_VALVE_TO_BORE = 0.38  # Heywood 1988 sec. 6.3
VALVE_LIFT_TO_DIAMETER = 0.25  # Heywood 1988 sec. 6.3: L/D up to about 0.25
INTAKE_MANIFOLD_TO_DISPLACEMENT = 0.6  # assumed typical, incl. air-filter box
EXHAUST_MANIFOLD_TO_DISPLACEMENT = 0.45  # assumed typical
TYPICAL_VOLUMETRIC_EFFICIENCY = 0.9  # correlations.md: 0.85-0.92 at full load
INTAKE_DEPRESSION_PA = 2.0e3  # assumed typical intake depression at rated flow (clean filter)
EXHAUST_BACK_PRESSURE_PA = 8.0e3  # assumed typical exhaust back pressure at rated flow (muffler)
TYPICAL_EXHAUST_TEMPERATURE_K = 850.0  # correlations.md: 750-900 K at rated
TYPICAL_AIR_FUEL_RATIO = 21.0  # lambda about 1.45 x 14.5 at full load (correlations.md: lambda 1.3-1.6)
EXHAUST_MANIFOLD_H_W_M2K = 100.0  # assumed: gas-side convection of an uninsulated cast manifold
EXHAUST_MANIFOLD_AREA_FACTOR = 4.5  # outer area / V_d^(2/3): about 0.1 m2 for a 3.3 l engine (assumed)
SPEED_MARGIN_RPM = 200.0  # validated range beyond the full-load curve (idle / high-idle side)
FOUR_STROKE_CYCLE_REVS = 2.0
R_AIR_J_KG_K = R_UNIVERSAL_J_KMOL_K / float(AIR_MOLE_FRACTIONS @ MOLAR_MASS_KG_KMOL)  # dry air


def load_defaults(name_or_path: str | Path = DEFAULT_DEFAULTS) -> tuple[dict, dict, str]:
    """(values, sources, origin) of an engine-defaults file (shipped name or path)."""
    folder = sets_dir() / DEFAULTS_KIND
    p = resolve_name_or_path(name_or_path, folder) or folder / f"{name_or_path}.yaml"  # unknown: "not found" below
    try:
        doc = load_yaml(p.read_text())
    except FileNotFoundError:
        raise ParameterError(f"engine defaults file not found: {p}") from None
    if not isinstance(doc, dict) or doc.get("kind") != DEFAULTS_KIND or not isinstance(doc.get("parameters"), dict):
        raise ParameterError(f"engine defaults file {p}: expected kind '{DEFAULTS_KIND}' and a 'parameters' mapping")
    values, sources = {}, {}
    for k, e in doc["parameters"].items():
        if k not in EngineParams.model_fields:
            raise ParameterError(f"engine defaults file {p}: unknown engine key '{k}'")
        if not isinstance(e, dict) or "value" not in e or not str(e.get("source", "")).strip():
            raise ParameterError(f"engine defaults file {p}: key '{k}' must be {{value: ..., source: ...}}")
        values[k], sources[k] = e["value"], str(e["source"])
    return values, sources, str(p)


def size_rules(ds: DataSheet, p_ambient_Pa: float, T_ambient_K: float) -> dict[str, tuple[float, str]]:
    """Size-dependent engine values from the data sheet: {key: (value SI, source)} (module docstring)."""
    bore, stroke = ds.bore_mm * 1e-3, ds.stroke_mm * 1e-3
    vd = ds.displacement_m3
    name = ds.name
    rho_amb = p_ambient_Pa / (R_AIR_J_KG_K * T_ambient_K)
    swept_rate = vd * ds.rated_speed_rpm / 60.0 / FOUR_STROKE_CYCLE_REVS  # m^3/s at rated speed
    q_air = TYPICAL_VOLUMETRIC_EFFICIENCY * swept_rate
    a_af = q_air / math.sqrt(2.0 * INTAKE_DEPRESSION_PA / rho_amb)
    m_exh = rho_amb * q_air * (1.0 + 1.0 / TYPICAL_AIR_FUEL_RATIO)
    rho_exh = (p_ambient_Pa + EXHAUST_BACK_PRESSURE_PA) / (R_AIR_J_KG_K * TYPICAL_EXHAUST_TEMPERATURE_K)
    a_ex = m_exh / rho_exh / math.sqrt(2.0 * EXHAUST_BACK_PRESSURE_PA / rho_exh)
    d_iv, d_ev = INTAKE_VALVE_TO_BORE * bore, EXHAUST_VALVE_TO_BORE * bore
    heywood = "Heywood 1988 sec. 6.3 (2-valve DI head)"
    return {
        "n_cylinders_1": (int(ds.n_cylinders_1), f"data sheet {name}"),
        "bore_m": (bore, f"data sheet {name}: {ds.bore_mm:g} mm"),
        "stroke_m": (stroke, f"data sheet {name}: {ds.stroke_mm:g} mm"),
        "compression_ratio_1": (float(ds.compression_ratio_1), f"data sheet {name}"),
        "conrod_m": (
            CONROD_TO_CRANK_RADIUS * stroke / 2.0,
            f"size rule: l/a = {CONROD_TO_CRANK_RADIUS} x crank radius (correlations.md: 3.3-3.6)",
        ),
        "intake_valve_diameter_m": (d_iv, f"size rule: {INTAKE_VALVE_TO_BORE} x bore, {heywood}"),
        "exhaust_valve_diameter_m": (d_ev, f"size rule: {EXHAUST_VALVE_TO_BORE} x bore, {heywood}"),
        "intake_valve_max_lift_m": (
            VALVE_LIFT_TO_DIAMETER * d_iv,
            f"size rule: L/D = {VALVE_LIFT_TO_DIAMETER}, {heywood}",
        ),
        "exhaust_valve_max_lift_m": (
            VALVE_LIFT_TO_DIAMETER * d_ev,
            f"size rule: L/D = {VALVE_LIFT_TO_DIAMETER}, {heywood}",
        ),
        "intake_manifold_volume_m3": (
            INTAKE_MANIFOLD_TO_DISPLACEMENT * vd,
            f"size rule: {INTAKE_MANIFOLD_TO_DISPLACEMENT} x displacement incl. air-filter box (assumed typical)",
        ),
        "exhaust_manifold_volume_m3": (
            EXHAUST_MANIFOLD_TO_DISPLACEMENT * vd,
            f"size rule: {EXHAUST_MANIFOLD_TO_DISPLACEMENT} x displacement (assumed typical)",
        ),
        "air_filter_area_m2": (
            a_af,
            f"size rule: {INTAKE_DEPRESSION_PA / 1e3:g} kPa intake depression at the rated "
            f"air flow (vol. eff. {TYPICAL_VOLUMETRIC_EFFICIENCY}), assumed typical",
        ),
        "exhaust_restriction_area_m2": (
            a_ex,
            f"size rule: {EXHAUST_BACK_PRESSURE_PA / 1e3:g} kPa back pressure at "
            f"the rated exhaust flow ({TYPICAL_EXHAUST_TEMPERATURE_K:g} K), "
            f"assumed typical",
        ),
        "exhaust_manifold_ua_W_K": (
            EXHAUST_MANIFOLD_H_W_M2K * EXHAUST_MANIFOLD_AREA_FACTOR * vd ** (2.0 / 3.0),
            f"size rule: h = {EXHAUST_MANIFOLD_H_W_M2K:g} W/(m2 K) on "
            f"{EXHAUST_MANIFOLD_AREA_FACTOR} x V_d^(2/3) of outer area (assumed typical)",
        ),
        "watson_duration_ref_speed_rpm": (
            float(ds.rated_speed_rpm),
            f"reference speed of the combustion duration = the calibration point, rated speed (data sheet {name})",
        ),
        "speed_min_rpm": (
            ds.full_load_speed_min_rpm - SPEED_MARGIN_RPM,
            f"data sheet {name} full-load range minus {SPEED_MARGIN_RPM:g} r/min (assumed margin)",
        ),
        "speed_max_rpm": (
            ds.full_load_speed_max_rpm + SPEED_MARGIN_RPM,
            f"data sheet {name} full-load range plus {SPEED_MARGIN_RPM:g} r/min (assumed margin)",
        ),
    }


def start_tables(
    ds: DataSheet, soi_range: tuple[float, float], step_rpm: float = DEFAULT_TABLE_STEP_RPM
) -> dict[str, tuple[list[float], str]]:
    """Start values of the calibrated tables: target torque on the data sheet's full-load curve, fuel at the rated
    BSFC, SOI at the data-sheet timing (the calibration replaces all but the speeds)."""
    speeds = ds.table_speeds_rpm(step_rpm)
    curve = ds.full_load_curve()
    t_r = ds.rated_torque_Nm
    f_r = ds.rated_fuel_mg_per_cycle()
    soi = min(max(ds.soi_rated_deg_btdc, soi_range[0]), soi_range[1])
    start = "start estimate before calibration (replaced by `mobilecosim engine calibrate`)"
    return {
        "table_speed_rpm": (
            speeds,
            f"data sheet {ds.name} full-load range every {step_rpm:g} r/min and at every data point",
        ),
        "target_torque_Nm": ([float(curve.torque_Nm(n)) for n in speeds], curve.describe()),
        "full_load_fuel_mg_per_cycle": ([f_r * float(curve.torque_Nm(n)) / t_r for n in speeds], start),
        "mbt_soi_deg_btdc": ([soi] * len(speeds), start),
    }


def engine_params_from_datasheet(
    ds: DataSheet,
    *,
    defaults: str | Path = DEFAULT_DEFAULTS,
    name: str | None = None,
    table_step_rpm: float = DEFAULT_TABLE_STEP_RPM,
) -> EngineParams:
    """A complete, validated (uncalibrated) engine set from a data sheet, the size rules and the class defaults."""
    from mobilecosim.engine.datasheet import plausibility

    errors, _ = plausibility(ds)
    if errors:  # values the model is not built for: say so in the sheet's keys, before any table is built
        raise ParameterError(errors[0])
    values, sources, origin = load_defaults(defaults)
    for k, (v, s) in size_rules(ds, values["p_ambient_Pa"], values["T_ambient_K"]).items():
        values[k], sources[k] = v, s
    for k, (v, s) in start_tables(ds, (values["soi_min_deg_btdc"], values["soi_max_deg_btdc"]), table_step_rpm).items():
        values[k], sources[k] = v, s
    missing = [k for k, f in EngineParams.model_fields.items() if k not in values and f.is_required()]
    if missing:
        raise ParameterError(f"engine defaults {origin}: no value for {', '.join(missing)} (add them with a source)")
    return EngineParams.from_values(
        values,
        sources=sources,
        name=name or ds.name,
        origin=f"data sheet {ds.name} + {origin}",
        description=f"engine from data sheet '{ds.name}' (size rules of engine.scaling)",
    )
