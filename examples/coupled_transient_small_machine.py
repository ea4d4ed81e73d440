"""A coupled transient on the second shipped machine (Perkins AD3.152 with a 45 cm3/rev LS pump).

At 1800 r/min the flow demand steps from 20 to 60 l/min at 120 bar after 0.4 s; the governor holds the speed. Prints
the speed dip, the fuel burned and the energy balance, and writes the time series (NetCDF) and a figure.

    python examples/coupled_transient_small_machine.py [OUT_DIR]
"""

import sys
from pathlib import Path

import numpy as np

import mobilecosim as mc
from mobilecosim.cosim.recorder import write_netcdf
from mobilecosim.plots.cosim import run_figure

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("example_output")
machine = mc.load_machine("perkins_ad3152_ls45")
system = mc.CoupledSystem.from_machine(machine)
scenario = mc.Scenario.from_dict(
    {
        "name": "flow_step",
        "duration_s": 1.2,
        "target_speed_rpm": 1800,
        "flow_demand_l_min": [[0, 20], [0.4, 20], [0.4, 60]],
        "load_pressure_bar": 120,
    }
)
ds = system.simulate(scenario)
after = ds.time_s.values > 0.4
print(f"machine {ds.attrs['machine']} ({ds.attrs['machine_hash']}), completed: {bool(ds.attrs['completed'])}")
print(
    f"speed: {ds.speed_rpm.values[:100].mean():.0f} r/min before the step, lowest "
    f"{ds.speed_rpm.values[after].min():.0f} r/min after it"
)
print(
    f"flow to the load at the end {ds.flow_l_min.values[-50:].mean():.1f} l/min, margin "
    f"{ds.margin_bar.values[-50:].mean():.2f} bar"
)
print(
    f"fuel {1e3 * ds.engine_acc_fuel_injected_kg.values[-1]:.2f} g, energy balance error "
    f"{ds.attrs['energy_balance_error_pct']:.3f} % of the fuel energy"
)
assert np.isfinite(ds.speed_rpm.values).all()
out.mkdir(parents=True, exist_ok=True)
write_netcdf(ds, out / "flow_step.nc")
run_figure(ds, out / "flow_step.png", title="Perkins AD3.152 + 45 cm3/rev LS pump: flow step 20 -> 60 l/min")
print(f"written: {out / 'flow_step.nc'}, {out / 'flow_step.png'}")
