name: dig_dump
description: >
  90 degree truck loading by a 5-8 t excavator (the class of the default 84 cm3/rev pump and 46 kW engine), truck
  on the excavation floor: dig (arm in + bucket curl), boom up with swing loaded, dump (bucket open + arm out),
  swing back with boom down. About 16 s per cycle at 2200 r/min.
sources:
  - "Caterpillar Performance Handbook ed. 47: load, swing loaded, dump, swing empty; with the truck on the floor 10 to 17 second cycles are practical (reference/cycles.md)"
  - "element times for shovels (course notes): load 7-9 s, swing loaded 4-6 s, dump 2-4 s, return 4-5 s; scaled down here to a compact machine: 5.5 / 4 / 2 / 3.3 s (reference/cycles.md)"
  - "JCMAS H020:2014 trench digging with loading (Zarotti, Paoluzzi et al., ISTVS 2009): the cycle class"
assumptions:
  - "cylinder volumes (arm 8.25 l, boom 6 l, bucket 2.7 l, swing 3.3-3.9 l of motor displacement) assumed from typical 5-8 t machines (arm cylinder about 90 mm x 850 mm = 5.4 l plus hoses); no public trace of p(t), Q(t) exists (reference/cycles.md)"
  - "load pressures assumed: digging 150 bar, boom up 130 bar, swing 100 bar, dump 50-60 bar, boom down 30 bar; below the 280 bar cut-off and sized so that the hydraulic power (at most about 36 kW at the pump outlet) fits the 46 kW engine at rated speed"
  - "section flows at full lever assumed: arm, boom 100-120 l/min, bucket, swing 80 l/min (the 185 l/min pump at 2200 r/min shared by two moving sections)"
  - "operator: 0.3 s between motions, levers to full travel and back in 0.25 s (assumed)"
repetitions: 1
operator: {reaction_time_s: 0.3, lever_ramp_1_s: 4.0}
actuators:
  boom: {max_flow_l_min: 100, description: "boom cylinders"}
  arm: {max_flow_l_min: 120, description: "arm cylinder"}
  bucket: {max_flow_l_min: 80, description: "bucket cylinder"}
  swing: {max_flow_l_min: 80, description: "swing motor"}
segments:
  - name: dig
    actuators:
      arm: {flow_l_min: 90, p_bar: 150, volume_l: 8.25}
      bucket: {flow_l_min: 30, p_bar: 120}
  - name: swing_loaded
    actuators:
      boom: {lever_1: 0.9, p_bar: 130, volume_l: 6.0}
      swing: {flow_l_min: 50, p_bar: 100, volume_l: 3.33}
  - name: dump
    actuators:
      bucket: {lever_1: 1.0, p_bar: 60, volume_l: 2.67}
      arm: {flow_l_min: 40, p_bar: 50}
  - name: swing_back
    actuators:
      swing: {flow_l_min: 70, p_bar: 90, volume_l: 3.85}
      boom: {flow_l_min: 50, p_bar: 30, volume_l: 2.75}
