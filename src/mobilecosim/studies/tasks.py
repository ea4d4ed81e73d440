"""What a steady-study task is and what it returns, shared by the evaluators and the study driver.

A task is one (working point, speed): load-sensing pressure p_LS [bar], flow demand Q [l/min] and engine target
speed [r/min]. Its result is a dict with a ``status`` (codes below) and, when ``ok``, the fields of
:data:`RESULT_FIELDS` (engineering units in the names).
"""

from __future__ import annotations

from dataclasses import dataclass

# status codes of a (point, speed) result, stored as int8 with CF flag attributes
STATUS_OK = 0
STATUS_INFEASIBLE_FLOW = 1  # full displacement cannot give the flow at this speed
STATUS_INFEASIBLE_POWER = 2  # the engine cannot give the torque at this speed
STATUS_NOT_SETTLED = 3  # the run did not reach the steady criterion in max_time_s
STATUS_FAILED = 4  # the run stopped with an error (message kept)
STATUS_OUTSIDE_MAP = 5  # fast path: the speed lies outside the engine map's speed range (never extrapolated)
STATUS_MEANINGS = "ok infeasible_flow infeasible_power not_settled failed outside_map"

RESULT_FIELDS = (
    "fuel_rate_g_s",
    "engine_torque_Nm",
    "pump_torque_Nm",
    "rack_1",
    "speed_mean_rpm",
    "p_delivery_bar",
    "margin_bar",
    "delivered_flow_l_min",
    "valve_loss_kW",
    "shaft_power_kW",
    "settle_time_s",
    "sim_time_s",
    "wall_s",
    "map_extrapolated_1",
)
RESULT_UNITS = {
    "fuel_rate_g_s": "g/s",
    "engine_torque_Nm": "N m",
    "pump_torque_Nm": "N m",
    "rack_1": "1",
    "speed_mean_rpm": "r/min",
    "p_delivery_bar": "bar",
    "margin_bar": "bar",
    "delivered_flow_l_min": "l/min",
    "valve_loss_kW": "kW",
    "shaft_power_kW": "kW",
    "settle_time_s": "s",
    "sim_time_s": "s",
    "wall_s": "s",
    "map_extrapolated_1": "1",
}
# map_extrapolated_1: 1 where the fast path's fuel lies below the engine map's lowest fuel node at that speed and
# comes from the straight line through the two lowest nodes (the Willans line: fuel linear in brake torque at
# constant speed at part load; tests/validation/test_engine_willans.py), 0 inside the map and on the simulated path


def task_key(p_ls_bar: float, flow_l_min: float, speed_rpm: float) -> str:
    """File-name key of one (point, speed) task."""
    return f"p{p_ls_bar:.6g}_q{flow_l_min:.6g}_n{speed_rpm:.6g}"


@dataclass(frozen=True)
class Task:
    """One (working point, speed) of the study."""

    p_ls_bar: float
    flow_l_min: float
    speed_rpm: float

    @property
    def key(self) -> str:
        """File-name key (:func:`task_key`)."""
        return task_key(self.p_ls_bar, self.flow_l_min, self.speed_rpm)


def all_tasks(cfg, extra_points: list[tuple[float, float]] = ()) -> list[Task]:
    """Every (point, speed) of a :class:`~mobilecosim.studies.config.StudyConfig`, plus extra points (e.g. the
    paper's Fig. 15 point) over the same speeds."""
    speeds = cfg.speed_grid_rpm()
    pts = [(float(p), float(q)) for p in cfg.p_ls_grid_bar() for q in cfg.flow_grid_l_min()]
    pts += [(float(p), float(q)) for p, q in extra_points if (float(p), float(q)) not in pts]
    return [Task(p, q, float(n)) for p, q in pts for n in speeds]
