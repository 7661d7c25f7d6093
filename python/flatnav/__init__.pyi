"""Type stubs of the flatnav package: the core's types (flatnav._flatnav) and the keyword front doors."""
from typing import Dict, Optional, Sequence, Tuple, Union

from ._flatnav import (Axis as Axis, ChainLimits as ChainLimits, InputError as InputError, Keyframe as Keyframe,
                       Limits as Limits, Map as Map, PlanReport as PlanReport, PrimitiveLibrary as PrimitiveLibrary,
                       Robot as Robot, SimulationReport as SimulationReport, SolveResult as SolveResult,
                       Trajectory as Trajectory, at_rest as at_rest, auto_time as auto_time,
                       generate_library as generate_library, load_library as load_library, load_map as load_map,
                       run_trip as run_trip, save_library as save_library, simulate as simulate,
                       solve_chain as solve_chain, solve_segment as solve_segment,
                       campaign_shard as campaign_shard, merge_campaign as merge_campaign,
                       campaign_timing_keys as campaign_timing_keys)
from . import _flatnav

Point = Tuple[float, float]
DEFAULT_KEYFRAME_SPACING_M: float
DEFAULT_MARGIN_M: float

def plan(map: Union[str, Map], start: Point, goal: Point, *, robot: Union[Robot, str, None] = None,
         planner: str = "lattice", primitives: Union[PrimitiveLibrary, str, None] = None,
         time_budget_ms: float = 2000.0, heuristic_weight: Optional[float] = None, anytime: bool = False,
         keyframe_spacing_m: float = 1.6, goal_velocity: Sequence[float] = (0.0, 0.0),
         margin_m: float = 0.05) -> PlanReport: ...

def campaign(*, trips: int, maps: Sequence[str], seed: int = 7, controllers: Sequence[str] = ("cascaded",),
             rooms: int = 1, robot: str = "", threads: int = 1) -> Dict[str, object]: ...

class Planner(_flatnav.Planner):
    def plan(self, start: Point, goal: Point, *, time_budget_ms: float = 2000.0,
             heuristic_weight: Optional[float] = None, anytime: bool = False, keyframe_spacing_m: float = 1.6,
             goal_velocity: Sequence[float] = (0.0, 0.0)) -> PlanReport: ...
