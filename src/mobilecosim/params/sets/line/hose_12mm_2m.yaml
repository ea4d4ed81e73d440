kind: line
name: hose_12mm_2m
description: >
  A 2 m wire-braided hose of 12.7 mm (1/2 in, DN 12) inner diameter between a valve block and an actuator.
parameters:
  inner_diameter_m: {value: 0.0127, source: "1/2 in (DN 12) hose, a common work-port size"}
  length_m: {value: 2.0, source: "assumed: valve block to a boom cylinder"}
  wall_modulus_Pa: {value: 2.0e9, source: "assumed: wire-braided hose expands about as much as the oil compresses (oil about 1.5e9 Pa), so it halves the effective bulk modulus; Merritt, Hydraulic Control Systems (1967), names hoses as the largest reduction of the effective bulk modulus"}
