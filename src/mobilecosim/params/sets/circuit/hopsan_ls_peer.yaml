kind: circuit
name: hopsan_ls_peer
description: >
  The peer case of docs/peer_hopsan.md: ls_default with the values that Hopsan's example 'Load Sensing System'
  states for the same quantities (LS margin, discharge coefficient, pump delivery volume); everything the example has
  no counterpart for stays as in ls_default. Used with the fluid set hopsan_peer_oil and compared with a Hopsan model
  of the same circuit by benchmarks/peer_hopsan.py.
parameters:
  margin_setting_Pa: {value: 5.0e6, source: "Hopsan example 'Load Sensing System' (Hopsan/hopsan, Models/Example Models/Load Sensing System.hmf, commit 0c3995ee4): pump p_dif = 5e6 Pa"}
  pc_setting_Pa: {value: 2.8e7, source: "assumed: default pressure-compensator setting 280 bar"}
  discharge_coefficient_1: {value: 0.67, source: "Hopsan example 'Load Sensing System' (Hopsan/hopsan, Models/Example Models/Load Sensing System.hmf, commit 0c3995ee4): 4/3 LS valves C_q = 0.67"}
  dp_laminar_Pa: {value: 2.0e4, source: "assumed regularisation width 0.2 bar (hydraulics.md: regularise near dp = 0)"}
  fc_area_m2: {value: 2.827e-5, source: "assumed 6 mm spool (hydraulics.md: 4-8 mm)"}
  fc_mass_kg: {value: 0.015, source: "assumed (hydraulics.md: 10-30 g)"}
  fc_spring_N_m: {value: 2.0e4, source: "assumed (hydraulics.md: 1e4-5e4 N/m); preload = margin * area"}
  fc_damping_Ns_m: {value: 5.0, source: "assumed, about 0.15 of critical (more spool damping adds phase lag and destabilises the LS loop)"}
  fc_width_m: {value: 5.0e-4, source: "assumed metering notch width; chosen so that the LS loop is stable (all eigenvalues Re < -30 1/s) over the study grid, see docs/theory/hydraulics.md"}
  fc_underlap_m: {value: 5.0e-6, source: "assumed small underlap: both edges just open at centre (stable bleed)"}
  fc_stroke_m: {value: 5.0e-4, source: "assumed stroke to each stop (hydraulics.md: +-2-3 mm for larger spools)"}
  pc_area_m2: {value: 1.257e-5, source: "assumed 4 mm spool (hydraulics.md: 4-8 mm)"}
  pc_mass_kg: {value: 0.01, source: "assumed (hydraulics.md: 10-30 g)"}
  pc_spring_N_m: {value: 2.0e4, source: "assumed (hydraulics.md: 1e4-5e4 N/m); preload = setting * area - rate * pc_centre_m; with the series arrangement (PC cuts the FC drain off the actuator) the PC loop needs its own damping: with 5 um underlap and 1e4 N/m it was linearly unstable above about 2050 r/min at dead-head (60 Hz, +12 1/s at 2300 r/min) and ran into a relaxation cycle; 0.3 mm underlap with a 2e4 N/m spring gives every eigenvalue Re < -14.9 1/s at dead-head over 1200-2300 r/min (docs/theory/hydraulics.md)"}
  pc_damping_Ns_m: {value: 3.0, source: "assumed light spool damping (more damping adds phase lag and destabilises the PC loop)"}
  pc_width_m: {value: 5.0e-4, source: "assumed metering notch width; low flow gain keeps the PC regulation stable"}
  pc_return_width_m: {value: 5.0e-4, source: "assumed: a metering notch like the feed edge; at rest it is open by width * (centre + underlap) = 4e-7 m2, more than the FC edge at full opening (2.5e-7 m2)"}
  pc_centre_m: {value: 5.0e-4, source: "assumed: the PC meters in the middle of its 1 mm stroke; its preload is set so that it gets there at pc_setting_Pa (it leaves its rest stop 8 bar below the setting, above every p_D of the study grid)"}
  pc_underlap_m: {value: 3.0e-4, source: "assumed open-centre metering: feed and return edges both open near the metering position (bleed about 0.85 l/min at dead-head); with the series arrangement (PC cuts the FC drain off the actuator) the PC loop needs its own damping: with 5 um underlap and 1e4 N/m it was linearly unstable above about 2050 r/min at dead-head (60 Hz, +12 1/s at 2300 r/min) and ran into a relaxation cycle; 0.3 mm underlap with a 2e4 N/m spring gives every eigenvalue Re < -14.9 1/s at dead-head over 1200-2300 r/min (docs/theory/hydraulics.md)"}
  pc_stroke_m: {value: 1.0e-3, source: "assumed stroke"}
  spool_stop_stiffness_N_m: {value: 1.0e6, source: "assumed compliant stop (shoulder + spring seat): 50 um deflection at 50 N; contact (time constants 0.06-0.24 ms in contact) resolved by 2e-4 s steps with switch sub-steps; not by 2.5e-4 s (the step test then errs by 5.4 bar after the flow compensator hits its stop)"}
  spool_stop_damping_Ns_m: {value: 300.0, source: "assumed, about critical damping of the contact (no bounce)"}
  delivery_volume_m3: {value: 1.0e-2, source: "Hopsan example 'Load Sensing System' (Hopsan/hopsan, Models/Example Models/Load Sensing System.hmf, commit 0c3995ee4): Hydraulic_Volume_Multi_Port on the pump outlet, V = 0.01 m3"}
  load_volume_m3: {value: 5.0e-3, source: "assumed cylinder chamber + hoses of a mid-size machine (5 L)"}
  ls_volume_m3: {value: 2.0e-5, source: "assumed (hydraulics.md: LS line 1e-5 to 1e-4 m3)"}
  fc_pc_passage_volume_m3: {value: 1.0e-5, source: "assumed passage and spool chambers between the FC output and the PC (hydraulics.md: valve chambers 1e-5 to 1e-4 m3); with 1e-6 m3 the filling of the passage when the PC returns to rest was faster than the 1e-4 s step resolves"}
  ls_orifice_area_m2: {value: 7.85e-7, source: "assumed 1 mm LS damping orifice"}
  valve_area_max_m2: {value: 1.2e-4, source: "assumed: 180 l/min at 15 bar needs about 0.73e-4 m2 with Cd 0.7"}
  check_crack_dp_Pa: {value: 3.0e4, source: "assumed load-holding check fully open above 0.3 bar"}
  load_restriction_area_m2: {value: 5.0e-5, source: "assumed: about 10 bar at 100 l/min"}
  p_tank_Pa: {value: 0.0, source: "tank at atmospheric pressure"}
  underspeed_threshold_rpm: {value: 1100.0, source: "assumed: 100 r/min below the lowest governed speed of the paper's study grid (1200 r/min), so that steady running at any grid speed never triggers it; Caterpillar's engine-speed sensing and US4180979A act when the speed falls below the desired speed"}
  underspeed_gain_1: {value: 5.0, source: "assumed: the cut reaches 50 % at a 10 % speed deficit below the threshold (US4180979A gives the shaping, not figures)"}
  underspeed_rate_1_s: {value: 5.0, source: "assumed: full displacement to no displacement in 0.2 s, faster than the engine's speed falls under an overload (about 1 s from 1200 r/min to 600 r/min with the default shaft); US4180979A rate-limits the signal, figure not given"}
  underspeed_cut_max_1: {value: 0.8, source: "assumed: the function leaves at least 20 % of full displacement, so that the machine keeps moving (US4180979A: the signal is a fraction of the commanded displacement)"}
  underspeed_margin_rpm: {value: 100.0, source: "assumed: the threshold 100 r/min below the governor's target (the 1100 r/min of the absolute threshold at the 1200 r/min grid speed); Caterpillar's machine ECM compares the actual engine speed with the desired speed read from the throttle (SERV1833, C-series skid steer loaders, underspeed function) and US4180979A acts below the desired speed"}
  underspeed_filter_s: {value: 0.05, source: "assumed: about half an engine cycle at the anti-stall speeds (0.12 s per four-stroke cycle at 1000 r/min), so that the firing ripple (2 firings per revolution of 4 cylinders, 33 Hz at 1000 r/min) reaches the cut attenuated by 1/sqrt(1 + (2 pi 33 Hz 0.05 s)^2) = 0.1; engine-speed signals of machine control software are filtered (Perkins WO2012127221A2: engine speed filter parameters); a DA control valve senses speed through a pilot orifice flow, a hydraulic low-pass (Rexroth DA-Control)"}
