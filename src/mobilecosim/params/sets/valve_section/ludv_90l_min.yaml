kind: valve_section
name: ludv_90l_min
description: >
  Post-compensated (LUDV, flow sharing) section of a mobile LS valve block, sized for about 90 l/min (a 45 cm3/rev pump at 2000 r/min) at 14 bar
  metering drop. No published valve stands behind these values: each is assumed, with its reason.
parameters:
  overlap_1: {value: 0.2, source: "assumed: the spool stays closed over the first 20 % of its stroke (dead band of mobile valve spools)"}
  area_PA_m2: {value: 3.8e-5, source: "assumed: passes 90 l/min at 14 bar with Cd 0.7 and 865 kg/m3 (Q = Cd A sqrt(2 dp/rho))"}
  area_PB_m2: {value: 3.8e-5, source: "assumed: as P -> A"}
  area_AT_m2: {value: 1.0e-4, source: "assumed: return edge larger than the feed edge (the cap side of a cylinder returns up to 1.2-2.7 times the feed flow; 90 l/min x 2.7 at 12 bar)"}
  area_BT_m2: {value: 1.0e-4, source: "assumed: as A -> T"}
  compensator_1: {value: 2, source: "section type (post-compensated)"}
  compensator_area_m2: {value: 1.0e-4, source: "assumed: fully open the compensator takes a small share of the drop (2.6 times the metering area)"}
  compensator_setting_Pa: {value: 1.0e5, source: "assumed: the small spring of a flow-sharing compensator, 1 bar over the highest load pressure"}
  compensator_band_Pa: {value: 3.0e5, source: "assumed: 3 bar from fully open to closed (spring rate times stroke over the spool area)"}
  compensator_time_constant_s: {value: 5.0e-3, source: "assumed: compensator spools follow within a few ms"}
  check_crack_Pa: {value: 3.0e4, source: "assumed: load-holding check fully open at 0.3 bar (as the ls_default circuit's check)"}
  ls_area_m2: {value: 1.0e-6, source: "assumed: LS drilling of about 1.1 mm diameter"}
  ls_check_Pa: {value: 3.0e4, source: "assumed: LS shuttle fully open at 0.3 bar"}
