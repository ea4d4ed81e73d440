"""An engine-speed strategy on the shipped truck-loading cycle, and a sweep of the auto-idle delay on a short
cycle with an idle period: fuel against cycle time (docs/cycles.md).

    python examples/cycle_strategies.py [OUT_DIR]
"""

import sys
from pathlib import Path

import mobilecosim as mc
from mobilecosim.cycles.checks import auto_idle_cycle

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("example_output")
system = mc.CoupledSystem.from_machine(mc.load_machine())
s = mc.run_cycle("dig_dump", "eco:speed_rpm=1800", system=system).summary
print(
    f"dig_dump, {s['strategy']}: {s['fuel_g_per_cycle']:.1f} g per cycle, {s['cycle_time_s']:.2f} s, "
    f"lowest speed {s['min_speed_rpm']:.0f} r/min, energy account {s['energy_balance_error_pct']:.3f} %"
)
# through the study (in this process): a sweep of the auto-idle delay; table, NetCDF and report in OUT (the
# figures too without figures=False)
ds, summary = mc.run_cycle_study(
    auto_idle_cycle(idle_s=6.0),
    ["constant:2200"],
    out / "auto_idle_sweep",
    machine=system.machine,
    sweep="auto_idle:delay_s=2,5",
    in_process=True,
    figures=False,
)
for row in summary["table"]:
    print(
        f"{row['strategy']}: fuel {row['fuel_vs_reference_pct']:+.1f} %, cycle time "
        f"{row['cycle_time_vs_reference_pct']:+.1f} % against {summary['reference_strategy']}"
    )
print(f"written: {summary['outputs']['report']}")
