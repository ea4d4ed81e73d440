"""One engine operating point and its p-V diagram.

Runs the paper's engine at 1800 r/min with 35 mg of fuel per cylinder and cycle at its MBT timing, prints torque,
power, BSFC and the energy balance, checks the indicated work against the integral of p dV over the recorded cycle
of cylinder 1, and writes the p-V diagram (log-log) as a PNG.

    python examples/engine_point_pv.py [OUT_DIR]
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import mobilecosim as mc  # noqa: E402
from mobilecosim.engine import kernel as K  # noqa: E402  (trace column indices)

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("example_output")
engine = mc.load_machine("paper_yanmar_casappa").engine()
r = engine.run_point(speed_rpm=1800.0, fuel_mg_per_cycle=35.0, trace=True)
print(
    f"torque {r.torque_Nm:.1f} N m, power {r.power_kW:.2f} kW, BSFC {r.bsfc_g_kWh:.1f} g/kWh, "
    f"peak pressure {r.pmax_bar:.1f} bar, lambda {r.lambda_:.2f}"
)
print(f"energy balance error {100 * r.energy_balance_error:.3f} % of the fuel energy")

p, v = r.trace[:, K.TR_P], r.trace[:, K.TR_V]
# closed cycle of one cylinder: W = sum of p dV; the trace holds the step-mean pressure of the kernel's Heun step
# and the volume at the step end, so each step contributes p_mean (V_k - V_k-1) (wrapping round the cycle)
w_pdv = float(np.sum(p * (v - np.roll(v, 1))))
w_ind = r.indicated_work_J / engine.n_cylinders
print(
    f"indicated work per cylinder: {w_ind:.1f} J from the energy accumulators, {w_pdv:.1f} J as the integral "
    f"of p dV ({100 * (w_pdv - w_ind) / w_ind:+.2f} %)"
)

fig, ax = plt.subplots(figsize=(6, 4.5))
ax.loglog(v * 1e6, p / 1e5)
ax.set_xlabel("cylinder volume [cm3]")
ax.set_ylabel("cylinder pressure [bar]")
ax.set_title(f"p-V at {r.speed_rpm:g} r/min, {r.fuel_mg_per_cycle:g} mg, SOI {r.soi_deg_btdc:.1f} deg BTDC")
ax.grid(alpha=0.3, which="both")
out.mkdir(parents=True, exist_ok=True)
fig.savefig(out / "engine_pv.png", dpi=110, bbox_inches="tight")
print(f"written: {out / 'engine_pv.png'}")
