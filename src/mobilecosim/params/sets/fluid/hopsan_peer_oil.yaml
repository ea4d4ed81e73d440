kind: fluid
name: hopsan_peer_oil
description: Oil of Hopsan's example 'Load Sensing System' (constant bulk modulus, no air), for the peer case of docs/peer_hopsan.md; viscosity and the rest as iso_vg46_50C.
parameters:
  density_kg_m3: {value: 890.0, source: "Hopsan example 'Load Sensing System' (Hopsan/hopsan, Models/Example Models/Load Sensing System.hmf, commit 0c3995ee4): valves rho = 890 kg/m3"}
  kinematic_viscosity_m2_s: {value: 2.7e-5, source: "ISO VG46 at 50 degC about 27 cSt (ISO 3448: VG46 is 41.4-50.6 cSt at 40 degC; typical viscosity-temperature slope of mineral oil, assumed)"}
  temperature_K: {value: 323.15, source: "set temperature 50 degC (assumed: the default working temperature of the circuit model)"}
  bulk_modulus_liquid_Pa: {value: 1.0e9, source: "Hopsan example 'Load Sensing System' (Hopsan/hopsan, Models/Example Models/Load Sensing System.hmf, commit 0c3995ee4): volumes Beta_e = 1e9 Pa"}
  air_fraction_1: {value: 0.0, source: "Hopsan's volumes have a constant bulk modulus (no entrained air)"}
  polytropic_index_1: {value: 1.0, source: "isothermal air, as in the hydraulics.md example (assumed)"}
  p_atm_Pa: {value: 101325.0, source: "standard atmosphere"}
  p_abs_min_Pa: {value: 2000.0, source: "assumed floor near oil vapour/gas release pressure (a few kPa)"}
