"""A small steady-state fuel study on a custom grid, from the API, without writing files.

On the second shipped machine (Perkins AD3.152, 45 cm3/rev pump): 3 load-sensing pressures x 3 flows, engine
speeds 1100-2000 r/min, on the fast path (engine map + algebraic pump steady state). Prints the fuel-optimal speed
of each working point and the headline saving against constant 1500 and 2000 r/min.

    python examples/small_study_custom_grid.py
"""

import numpy as np

import mobilecosim as mc

cfg = mc.StudyConfig(
    p_ls_min_bar=50,
    p_ls_max_bar=200,
    n_p_ls=3,
    flow_min_l_min=20,
    flow_max_l_min=80,
    n_flow=3,
    speed_min_rpm=1100,
    speed_max_rpm=2000,
    speed_step_rpm=100,
)
ds, summary = mc.run_steady_map(cfg, None, machine="perkins_ad3152_ls45", method="fast")
print("optimal engine speed [r/min] (rows p_LS, columns Q; nan = no speed serves the point):")
print("p_LS \\ Q  " + "  ".join(f"{q:6.0f}" for q in ds.flow_l_min.values))
for p, row in zip(ds.p_ls_bar.values, ds.optimal_speed_rpm.values):
    print(f"{p:8.0f}  " + "  ".join(f"{n:6.0f}" for n in row))
head = summary["headline"]
print(
    f"points served {head['n_points_feasible']} of {head['n_points']}; mean saving "
    f"{head['improvement_vs_1500_mean_pct']:.1f} % vs 1500 r/min, {head['improvement_vs_2000_mean_pct']:.1f} % vs "
    f"2000 r/min"
)
assert np.isfinite(ds.optimal_speed_rpm.values).any()
