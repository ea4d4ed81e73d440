"""Machines: one file names every component of an engine-pump machine (engine set and data sheet, pump, circuit,
fluid, governor, driveline, solver), resolved into validated parameter sets with their provenance.

Public API: :class:`Machine` (``load``, ``from_dict``, ``from_resolved``, ``engine``, ``circuit``, ``governor``,
``shaft``, ``datasheet``, ``resolved``, ``content_hash``; its coupled system is
``CoupledSystem.from_machine``), :func:`load_machine`,
:func:`available_machines`, :data:`DEFAULT_MACHINE` (the paper's machine). File format: docs/machines.md.
"""

from mobilecosim.machine.machine import (
    COMPONENTS,
    DEFAULT_MACHINE,
    Machine,
    MachineFile,
    available_machines,
    load_machine,
    resolve_machine_path,
)

__all__ = [
    "Machine",
    "MachineFile",
    "load_machine",
    "available_machines",
    "resolve_machine_path",
    "DEFAULT_MACHINE",
    "COMPONENTS",
]
