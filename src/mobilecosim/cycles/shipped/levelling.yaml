name: levelling
description: >
  Soil levelling / grading passes of a 5-8 t excavator (JCMAS H020 soil levelling condition): the bucket edge is
  pulled along the ground by arm in with boom up (coordinated, light load), then the arm reaches out again with
  the boom down. The pull ends when the arm has made its stroke (volume-given); the reach is time-given (3.5 s,
  the operator's clock) and records the volume it did not get. Two passes, about 9 s each at 2200 r/min.
sources:
  - "JCMAS H020:2014 (Japan Construction Machinery Association): soil levelling is one of the four working conditions of the energy-consumption test (Zarotti, Paoluzzi et al., ISTVS 2009; reference/cycles.md)"
assumptions:
  - "the mode's time shares and its p(t), Q(t) are not published (reference/cycles.md): pressures assumed light (arm 90 bar pulling, boom 110 bar holding the front; reach 50 / 25 bar), flows assumed from the sections of the dig_dump cycle"
  - "arm stroke 6.5 l pulling (arm cylinder about 5.4 l plus the regeneration it lacks here, assumed); reach 3.5 s with the lever let go over the last 0.5 s"
repetitions: 2
operator: {reaction_time_s: 0.3, lever_ramp_1_s: 3.0}
actuators:
  boom: {max_flow_l_min: 100}
  arm: {max_flow_l_min: 120}
segments:
  - name: pull
    actuators:
      arm: {flow_l_min: 80, p_bar: 90, volume_l: 6.5}
      boom: {flow_l_min: 40, p_bar: 110}
  - name: reach
    duration_s: 3.5
    actuators:
      arm: {flow_l_min: [[0, 90], [3.0, 90], [3.5, 0]], p_bar: 50}
      boom: {flow_l_min: 30, p_bar: 25}
