"""Working cycles: cycle files, the virtual operator with its flow-sharing valve block, engine-speed strategies,
cycle runs and the cycle study (docs/cycles.md)."""

from mobilecosim.cycles.cycle import Cycle, available_cycles, load_cycle
from mobilecosim.cycles.run import AntiStall, CycleRun, run_cycle
from mobilecosim.cycles.strategies import Strategy, StrategyInputs, parse_strategy

__all__ = [
    "Cycle",
    "available_cycles",
    "load_cycle",
    "AntiStall",
    "CycleRun",
    "run_cycle",
    "Strategy",
    "StrategyInputs",
    "parse_strategy",
]
