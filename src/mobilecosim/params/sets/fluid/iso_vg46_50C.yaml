kind: fluid
name: iso_vg46_50C
description: Mineral hydraulic oil ISO VG46 at 50 degC with 0.5 % entrained air (typical values).
parameters:
  density_kg_m3: {value: 865.0, source: "typical ISO VG46 mineral oil, 860-870 kg/m3 (assumed typical value)"}
  kinematic_viscosity_m2_s: {value: 2.7e-5, source: "ISO VG46 at 50 degC about 27 cSt (ISO 3448: VG46 is 41.4-50.6 cSt at 40 degC; typical viscosity-temperature slope of mineral oil, assumed)"}
  temperature_K: {value: 323.15, source: "set temperature 50 degC (assumed: the default working temperature of the circuit model)"}
  bulk_modulus_liquid_Pa: {value: 1.5e9, source: "typical mineral oil 1.3-1.6 GPa (assumed typical value)"}
  air_fraction_1: {value: 0.005, source: "assumed typical; gives 0.48 GPa at 5 bar, 1.28 GPa at 20 bar with the mixture law of docs/theory/hydraulics.md"}
  polytropic_index_1: {value: 1.0, source: "isothermal air, as in the hydraulics.md example (assumed)"}
  p_atm_Pa: {value: 101325.0, source: "standard atmosphere"}
  p_abs_min_Pa: {value: 2000.0, source: "assumed floor near oil vapour/gas release pressure (a few kPa)"}
