"""flatnav: flat-output trajectories, maps and planning for the ballbot, from Python.

The C++ core (flatnav._flatnav) does the work; this module adds keyword-argument front doors.
Units are SI and angles radians throughout; trajectories and logs sample as dicts of NumPy arrays
named as the trajectory CSV's columns (t, x, y, vx, vy, lean_x, lean_y, ...). Bad input raises
flatnav.InputError (a ValueError) with the one-line message the CLI prints. The GIL is released
while solves, plans and simulations run, so threads plan at once.

    report = flatnav.plan("map.yaml", (1.0, 1.0), (8.0, 4.0))
    if report.status == "ok":
        columns = report.sample(0.01)
"""

from typing import Optional, Sequence, Tuple, Union

from ._flatnav import (  # noqa: F401  (the public API)
    Axis,
    ChainLimits,
    InputError,
    Keyframe,
    Limits,
    Map,
    PlanReport,
    PrimitiveLibrary,
    Robot,
    SimulationReport,
    SolveResult,
    Trajectory,
    at_rest,
    auto_time,
    campaign_shard,
    campaign_timing_keys,
    generate_library,
    load_library,
    load_map,
    merge_campaign,
    run_trip,
    save_library,
    simulate,
    solve_chain,
    solve_segment,
)
from . import _flatnav

__all__ = [
    "Axis", "ChainLimits", "InputError", "Keyframe", "Limits", "Map", "PlanReport", "Planner",
    "PrimitiveLibrary", "Robot", "SimulationReport", "SolveResult", "Trajectory", "at_rest", "auto_time",
    "campaign", "campaign_shard", "campaign_timing_keys", "merge_campaign",
    "generate_library", "load_library", "load_map", "plan", "run_trip", "save_library", "simulate",
    "solve_chain", "solve_segment",
]

Point = Tuple[float, float]
DEFAULT_KEYFRAME_SPACING_M = 1.6
DEFAULT_MARGIN_M = 0.05


def _arguments(time_budget_ms, heuristic_weight, anytime, keyframe_spacing_m, goal_velocity):
    return _flatnav._PlanArguments(float(time_budget_ms), heuristic_weight, bool(anytime),
                                   float(keyframe_spacing_m), tuple(goal_velocity))


def plan(map: Union[str, Map], start: Point, goal: Point, *, robot: Union[Robot, str, None] = None,
         planner: str = "lattice", primitives: Union[PrimitiveLibrary, str, None] = None,
         time_budget_ms: float = 2000.0, heuristic_weight: Optional[float] = None, anytime: bool = False,
         keyframe_spacing_m: float = DEFAULT_KEYFRAME_SPACING_M,
         goal_velocity: Sequence[float] = (0.0, 0.0), margin_m: float = DEFAULT_MARGIN_M) -> PlanReport:
    """Plans from rest at start to goal on a map, as `flatnav plan` does (the same checks, defaults
    and report). map: a flatnav.Map or a map file's path; planner: lattice, ompl-rrtconnect,
    ompl-bitstar or ompl-prmstar; margin_m: kept off obstacles wherever a path with room for it
    exists (report.margin_kept says whether it was). The report's status is "ok" or "no_path" (with
    its reason). A Planner answers many queries on one map faster: its tables are built once."""
    return _flatnav._plan(map, tuple(start), tuple(goal), robot, planner, primitives,
                          _arguments(time_budget_ms, heuristic_weight, anytime, keyframe_spacing_m, goal_velocity),
                          float(margin_m))


def campaign(*, trips: int, maps: Sequence[str], seed: int = 7, controllers: Sequence[str] = ("cascaded",),
             rooms: int = 1, robot: str = "", threads: int = 1) -> dict:
    """The whole campaign in this process: the report merge_campaign gives for its one shard."""
    text = campaign_shard(trips, seed, list(controllers), list(maps), rooms, robot, (1, 1), threads)
    return merge_campaign([text])


class Planner(_flatnav.Planner):
    """A lattice planner of one map, robot and primitive library, kept for query after query; its
    plans keep margin_m (default 0.05 m) off obstacles wherever a path with room for it exists."""

    def plan(self, start: Point, goal: Point, *, time_budget_ms: float = 2000.0,
             heuristic_weight: Optional[float] = None, anytime: bool = False,
             keyframe_spacing_m: float = DEFAULT_KEYFRAME_SPACING_M,
             goal_velocity: Sequence[float] = (0.0, 0.0)) -> PlanReport:
        """Plans from rest at start to goal, as flatnav.plan does."""
        return self._plan(tuple(start), tuple(goal),
                          _arguments(time_budget_ms, heuristic_weight, anytime, keyframe_spacing_m, goal_velocity))
