kind: driveline
name: default
description: >
  Shaft of the paper's system (section 3: "connected through a shaft accounting for the overall inertia").
  The paper gives no inertia figures; these are typical values for the class, marked as assumed.
parameters:
  engine_inertia_kg_m2:
    value: 0.55
    source: "assumed typical: crank train + SAE J620 11.5 in flywheel of a 3.3 l industrial Diesel (0.4-0.7 kg m^2)"
  coupling_inertia_kg_m2:
    value: 0.02
    source: "assumed typical: flexible flywheel coupling"
  pump_inertia_kg_m2:
    value: 0.014
    source: "assumed typical: drive shaft + rotating group of an 85 cm^3/rev swash-plate pump (manufacturer data sheets list 0.012-0.02 kg m^2)"
  speed_min_rpm:
    value: 600
    source: "assumed: below low idle the engine would stall; the run stops"
  speed_max_rpm:
    value: 3000
    source: "assumed: above high idle + margin the run stops (overspeed)"
