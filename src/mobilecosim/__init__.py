"""mobilecosim: control-oriented co-simulation of a Diesel engine driving a load-sensing axial piston pump.

SI units inside; engineering units (bar, l/min, r/min, g/kWh, deg CA) only at the edges and always in the name.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("mobilecosim")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without install
    __version__ = "0.0.0+unknown"

from mobilecosim.errors import InputError, MobilecosimError, ParameterError, SimulationError

__all__ = ["__version__", "MobilecosimError", "ParameterError", "InputError", "SimulationError"]
