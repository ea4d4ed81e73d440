kind: pump
name: casappa_lvp84
description: >
  Variable-displacement swash-plate pump of about 84 cm3/rev with LS control, standing for the paper's Casappa pump
  (geometry, losses and swash-plate data are not published: typical values, sources per key).
parameters:
  displacement_max_m3_rev: {value: 8.4e-5, source: "paper_targets.yaml pump.displacement_cm3_per_rev (180 l/min at 2200 r/min needs >= 82 cm3)"}
  alpha_max_rad: {value: 0.31416, source: "assumed typical 18 deg maximum swash angle"}
  speed_min_rpm: {value: 850.0, source: "paper 2.2: barrel-torque map identified over 850-2300 r/min"}
  speed_max_rpm: {value: 2300.0, source: "paper 2.2: barrel-torque map identified over 850-2300 r/min"}
  p_inlet_Pa: {value: 0.0, source: "assumed flooded inlet at tank pressure (gauge 0)"}
  leak_laminar_Cs_1: {value: 1.8e-9, source: "McCandlish & Dorey (1984), The mathematical modelling of hydrostatic pumps and motors, Proc. IMechE 198B(10) 165-174, in Wilson's dimensionless form with D per radian; values used as defaults of the OpenHydraulics Modelica library (Components/MotorsPumps/VariableDisplacementPump.mo: Cs=1.8e-9, Vr=0.54, Cv=60000, Cf=0.007). Not fitted to this pump; applied to 84 cm3/rev by the model's own scaling with D (geometric similarity); speed-neutral flow loss"}
  compress_Vr_1: {value: 0.54, source: "McCandlish & Dorey (1984), The mathematical modelling of hydrostatic pumps and motors, Proc. IMechE 198B(10) 165-174, in Wilson's dimensionless form with D per radian; values used as defaults of the OpenHydraulics Modelica library (Components/MotorsPumps/VariableDisplacementPump.mo: Cs=1.8e-9, Vr=0.54, Cv=60000, Cf=0.007). Not fitted to this pump; applied to 84 cm3/rev by the model's own scaling with D (geometric similarity); the compressibility loss uses the secant bulk modulus between inlet and delivery pressure (speed-dependent flow loss)"}
  torque_viscous_Cv_1: {value: 6.0e+4, source: "McCandlish & Dorey (1984), The mathematical modelling of hydrostatic pumps and motors, Proc. IMechE 198B(10) 165-174, in Wilson's dimensionless form with D per radian; values used as defaults of the OpenHydraulics Modelica library (Components/MotorsPumps/VariableDisplacementPump.mo: Cs=1.8e-9, Vr=0.54, Cv=60000, Cf=0.007). Not fitted to this pump; applied to 84 cm3/rev by the model's own scaling with D (geometric similarity); speed-dependent torque loss"}
  torque_coulomb_Cf_1: {value: 0.007, source: "McCandlish & Dorey (1984), The mathematical modelling of hydrostatic pumps and motors, Proc. IMechE 198B(10) 165-174, in Wilson's dimensionless form with D per radian; values used as defaults of the OpenHydraulics Modelica library (Components/MotorsPumps/VariableDisplacementPump.mo: Cs=1.8e-9, Vr=0.54, Cv=60000, Cf=0.007). Not fitted to this pump; applied to 84 cm3/rev by the model's own scaling with D (geometric similarity); speed-neutral torque loss"}
  torque_hydrodynamic_Ch_1: {value: 0.0, source: "not part of McCandlish & Dorey's coefficient set (Schloesser's hydrodynamic term, speed-dependent); 0, kept for fits to measured data (pump fit-losses) and for the sensitivity study"}
  torque_constant_Nm: {value: 0.0, source: "not part of McCandlish & Dorey's coefficient set (constant seal and bearing drag, speed-neutral); 0, kept for fits to measured data (pump fit-losses) and for the sensitivity study"}
  swash_inertia_kg_m2: {value: 3.0e-3, source: "assumed, hydraulics.md order 2-5e-3 kg m2"}
  swash_damping_Nms_rad: {value: 5.0, source: "assumed (paper identified c from a step test, value not published); with the FC notch width gives a stable LS loop over the study grid"}
  swash_stop_stiffness_Nm_rad: {value: 1.0e5, source: "assumed contact stiffness: 1e-3 rad deflection at 100 N m"}
  swash_stop_damping_Nms_rad: {value: 20.0, source: "assumed, about 0.6 of critical damping of the contact"}
  actuator_area_m2: {value: 2.54e-4, source: "assumed 18 mm control piston"}
  actuator_arm_m: {value: 0.06, source: "assumed actuator arm"}
  actuator_dead_volume_m3: {value: 5.0e-5, source: "assumed actuator chamber, drillings and control-line volume (50 cm3)"}
  pistons_1: {value: 9, source: "typical axial piston pump"}
  piston_diameter_m: {value: 0.019, source: "assumed; with 9 pistons and the pitch radius gives 84 cm3/rev at 18 deg"}
  pitch_radius_m: {value: 0.05066, source: "derived: V = N*A_p*2R*tan(alpha_max) = 84 cm3/rev"}
  piston_dead_volume_m3: {value: 5.0e-6, source: "assumed, about half the swept volume of one piston"}
  piston_mass_kg: {value: 0.03, source: "assumed piston + slipper mass (hollow piston)"}
  valve_plate_index_rad: {value: 0.10, source: "assumed valve-plate indexing (5.7 deg) toward early delivery: stroking pressure moment, so the actuator pressure stays between tank and delivery over the map"}
  valve_plate_dead_angle_rad: {value: 0.1745, source: "assumed 10 deg transition per dead centre"}
  relief_groove_area_m2: {value: 4.0e-6, source: "assumed 4 mm2 silencing groove"}
  port_area_m2: {value: 1.5e-4, source: "assumed kidney port area"}
  bias_spring_torque_Nm: {value: 13.0, source: "assumed bias spring, about 8.5 bar actuator pressure equivalent"}
  bias_spring_rate_Nm_rad: {value: 5.0, source: "assumed"}
  pact_fit_degrees_1: {value: [2, 2, 2], source: "form chosen in hydraulics/barrel.py (tensor quadratic)"}
  pact_fit_p_ref_Pa: {value: 1.0e7, source: "scaling of the fit"}
  pact_fit_n_ref_rpm: {value: 2000.0, source: "scaling of the fit"}
  pact_fit_coeffs_Pa: {value: [9.095013032e+05, 2.254736849e+05, -2.260246911e+05, 4.733088063e+05, -2.053375699e+06, 9.860703294e+05, -5.817771922e+05, 1.675238285e+06, -1.157924025e+06, 2.613357201e+06, -2.425368027e+05, 1.371834719e+05, -6.077388596e+05, 2.860852919e+06, -2.742633323e+06, 1.574593490e+06, -4.667913185e+06, 2.931195047e+06, 5.224507982e+04, -2.048038507e+05, 3.543739349e+04, -5.813801306e+04, -2.921304823e+05, 3.904253677e+05, -1.947100824e+05, 8.532010565e+05, -6.689414394e+05], source: "least-squares fit (hydraulics.barrel.fit_from_piston_model) of the piston-level barrel model of this set over p_D 20-300 bar, alpha/alpha_max 0.1-1, 850-2300 r/min; rms residual 0.212 bar, max 0.675 bar; regenerate with mobilecosim pump fit-pact --write"}
