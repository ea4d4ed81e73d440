"""FMI 2.0 co-simulation: mobilecosim components as FMUs (export, pythonfmu) and FMUs in the master (import,
FMPy). See docs/fmi.md."""

from mobilecosim.fmi.export import (
    KINDS,
    export_circuit,
    export_engine,
    export_fmu,
    export_governor,
    export_machine,
    export_shaft,
)

__all__ = [
    "KINDS",
    "export_circuit",
    "export_engine",
    "export_fmu",
    "export_governor",
    "export_machine",
    "export_shaft",
]
