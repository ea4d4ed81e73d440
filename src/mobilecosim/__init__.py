"""mobilecosim: control-oriented co-simulation of a Diesel engine driving a load-sensing axial piston pump.

SI units inside; engineering units (bar, l/min, r/min, g/kWh, deg CA) only at the edges and always in the name.

Public API (``import mobilecosim as mc``; the names load on first use, so ``import mobilecosim`` stays fast)::

    m = mc.load_machine("paper_yanmar_casappa")     # or mc.Machine.load("my_machine.yaml")
    eng = m.engine()                                # mc.Engine: run_point, full_load
    sysm = mc.CoupledSystem.from_machine(m)         # simulate(mc.Scenario...)
    ds, summary = mc.run_steady_map(mc.StudyConfig(n_p_ls=2, n_flow=2), machine=m, method="fast")

:class:`Machine`, :func:`load_machine`, :func:`available_machines`, :class:`Engine`, :class:`Circuit`,
:class:`CoupledSystem`, :class:`Scenario`, :class:`StudyConfig`, :func:`run_steady_map`, :func:`run_sensitivity`,
:func:`load_set`,
:func:`load_cycle`, :func:`available_cycles`, :func:`run_cycle`, :func:`run_cycle_study`, :class:`AntiStall`,
:class:`StrategyInputs`,
:class:`DataSheet`, :class:`MeasuredMap`, :func:`load_measured_map`, :func:`compare_map`, :func:`identify_map`,
:func:`optimal_speed_bound`, :func:`run_realtime`, :func:`run_netlist` (a generated circuit module standalone, e.g.
the excavator front, with lever segments); errors :class:`MobilecosimError`, :class:`ParameterError`,
:class:`InputError`, :class:`SimulationError`.
"""

from importlib import import_module

from mobilecosim.errors import InputError, MobilecosimError, ParameterError, SimulationError

# public name -> module that defines it (imported on first access: numba, xarray and dask load only when needed;
# __version__ too)
_LAZY = {
    "Machine": "mobilecosim.machine",
    "load_machine": "mobilecosim.machine",
    "available_machines": "mobilecosim.machine",
    "Engine": "mobilecosim.engine",
    "DataSheet": "mobilecosim.engine",
    "MeasuredMap": "mobilecosim.engine.measured_map",
    "load_measured_map": "mobilecosim.engine.measured_map",
    "compare_map": "mobilecosim.studies.compare_map",
    "identify_map": "mobilecosim.studies.identify",
    "Circuit": "mobilecosim.hydraulics.circuit",
    "CoupledSystem": "mobilecosim.cosim.system",
    "Scenario": "mobilecosim.cosim.scenario",
    "StudyConfig": "mobilecosim.studies.config",
    "run_steady_map": "mobilecosim.studies.steady_map",
    "run_sensitivity": "mobilecosim.studies.sensitivity",
    "load_set": "mobilecosim.params.schema",
    "load_cycle": "mobilecosim.cycles",
    "available_cycles": "mobilecosim.cycles",
    "run_cycle": "mobilecosim.cycles",
    "run_cycle_study": "mobilecosim.cycles.study",
    "optimal_speed_bound": "mobilecosim.cycles.bound",
    "run_realtime": "mobilecosim.realtime.run",
    "run_netlist": "mobilecosim.hydraulics.netlist.module_runtime",
    "AntiStall": "mobilecosim.cycles",
    "StrategyInputs": "mobilecosim.cycles",
}

__all__ = ["__version__", "MobilecosimError", "ParameterError", "InputError", "SimulationError", *_LAZY]


def __getattr__(name: str):
    if name == "__version__":  # importlib.metadata costs a few hundred ms: read on first use
        from mobilecosim._version import __version__ as v

        globals()["__version__"] = v
        return v
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'mobilecosim' has no attribute '{name}'")
    value = getattr(import_module(mod), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
