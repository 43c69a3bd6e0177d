"""Type stub of the compiled core (`rust/bindings/`). Complete: tests/test_stub.py compares its names with the
module's, and the sections marked GENERATED are written from the core by scripts/update_stub.py."""

from typing import Any, ClassVar, Self, TypedDict, Unpack

import numpy as np
from numpy.typing import NDArray

__version__: str

# Defaults are written `...`: each is defined once, in the core or the binding's signature.

class CoreInputError(ValueError): ...
class CoreJobFailed(RuntimeError): ...

# ---- planner parameters and choices (rust/planning/params.rs, rust/grid/guide.rs) --------------------------

class _Choice:
    # a choice enum of the core: built from a member or its name; members() in the core's order
    def __init__(self, value: Self | str) -> None: ...
    @classmethod
    def members(cls) -> list[Self]: ...
    @property
    def value(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    def __eq__(self, other: object) -> bool: ...
    def __ne__(self, other: object) -> bool: ...
    def __hash__(self) -> int: ...

class Algorithm(_Choice):
    # BEGIN GENERATED Algorithm (scripts/update_stub.py)
    RRT: ClassVar[Algorithm]
    RRT_PATH: ClassVar[Algorithm]
    TRRT: ClassVar[Algorithm]
    TRRT_PATH: ClassVar[Algorithm]
    # END GENERATED Algorithm
    @property
    def guided(self) -> bool: ...
    @property
    def uses_transition_test(self) -> bool: ...

class GuideMethod(_Choice):
    # BEGIN GENERATED GuideMethod (scripts/update_stub.py)
    ASTAR: ClassVar[GuideMethod]
    DIJKSTRA: ClassVar[GuideMethod]
    # END GENERATED GuideMethod

class TransitionKind(_Choice):
    # BEGIN GENERATED TransitionKind (scripts/update_stub.py)
    THESIS: ClassVar[TransitionKind]
    JAILLET: ClassVar[TransitionKind]
    LOCAL: ClassVar[TransitionKind]
    # END GENERATED TransitionKind

class CostKind(_Choice):
    # BEGIN GENERATED CostKind (scripts/update_stub.py)
    THESIS: ClassVar[CostKind]
    ASYMMETRIC: ClassVar[CostKind]
    # END GENERATED CostKind

class _PlanParamsFields(TypedDict, total=False):
    """The keywords PlanParams takes: every field, each as a caller may give it (a choice also by name)."""

    # BEGIN GENERATED fields (scripts/update_stub.py)
    algorithm: Algorithm | str
    seed: int
    max_nodes: int
    max_iterations: int
    step: float
    goal_tolerance: float
    goal_bias: float
    sample_distance_spread: float
    guide: GuideMethod | str
    guide_resolution: float
    guide_radius: float
    guide_tolerance: float
    guide_yaw_tolerance: float
    guide_spacing: float
    aligned_share: float
    aligned_spread: float
    narrow_share: float
    narrow_straight_keep: float
    transition: TransitionKind | str
    initial_temperature: float
    min_temperature: float
    temperature_ratio: float
    c_max: float | None
    jaillet_k: float
    jaillet_max_fails: int
    cost: CostKind | str
    slide: bool
    max_turn: float
    distance_step: float
    tighten_rounds: int
    tighten_tolerance: float
    tighten_stall: float
    relax_sweeps: int
    guide_bend: float
    guide_patience: int
    time_limit: float | None
    refine_rounds: int
    integrated_cost_weight: float
    # END GENERATED fields

class PlanParams:
    """Every parameter of a planning run (rust/planning/params.rs): keyword-only, immutable, checked by the core."""

    def __init__(self, **fields: Unpack[_PlanParamsFields]) -> None: ...
    def replace(self, **changes: Unpack[_PlanParamsFields]) -> PlanParams: ...

    # BEGIN GENERATED PlanParams (scripts/update_stub.py)
    @property
    def algorithm(self) -> Algorithm:
        """The planner: rrt, rrt-path, trrt or trrt-path. Default 'trrt-path', allowed rrt, rrt-path, trrt, trrt-
        path."""
    @property
    def seed(self) -> int:
        """Seed of the run's one random generator (same seed, same path). Default 1, allowed [0,
        18446744073709551615]."""
    @property
    def max_nodes(self) -> int:
        """Stop when the tree holds this many nodes (the thesis's limit: 10 000). Default 10000, allowed [2,
        2147483647]."""
    @property
    def max_iterations(self) -> int:
        """Stop after this many samples. Default 200000, allowed [1, 18446744073709551615]."""
    @property
    def step(self) -> float:
        """Longest move of one UAV in one expansion (m). Default 0.25, allowed (0, inf)."""
    @property
    def goal_tolerance(self) -> float:
        """Both UAVs within this of their goal positions ends the search (m); the exact goal is then connected.
        Default 0.25, allowed (0, inf)."""
    @property
    def goal_bias(self) -> float:
        """Share of samples that are the goal configuration itself. Default 0.05, allowed [0, 1)."""
    @property
    def sample_distance_spread(self) -> float:
        """Sampled UAV distance: uniform in [l − s·(l − min), l + s·(max − l)], l the ideal distance, s this spread
        (0: always the ideal distance, 1: the whole feasible range). Default 1.0, allowed [0, 1]."""
    @property
    def guide(self) -> GuideMethod:
        """Guided planners: the grid search behind the guiding path (astar: shortest; dijkstra: widest). Default
        'dijkstra', allowed astar, dijkstra."""
    @property
    def guide_resolution(self) -> float:
        """Guided planners: cell side of the guiding path's grid (m). Default 0.35, allowed [0.01, 10]."""
    @property
    def guide_radius(self) -> float:
        """Guided planners: samples are drawn within this radius around the current guiding-path point (m). Default
        1.5, allowed (0, inf)."""
    @property
    def guide_tolerance(self) -> float:
        """Guided planners: the guiding index advances when a new node's object centre comes this close (m).
        Default 1.0, allowed (0, inf)."""
    @property
    def guide_yaw_tolerance(self) -> float:
        """Guided planners: ... and when its yaw (UAV 1 toward UAV 2) is within this of the guiding point's (rad;
        inf: no yaw condition). Default 0.5, allowed [0, inf]."""
    @property
    def guide_spacing(self) -> float:
        """Guided planners: the guiding path is resampled at this arc-length spacing (m). Default 0.75, allowed (0,
        inf)."""
    @property
    def aligned_share(self) -> float:
        """Share of samples oriented lengthwise along the way rather than uniformly: along the guiding path for the
        guided planners, toward the goal for RRT and T-RRT; the goal's orientation near the goal. Default 0.8,
        allowed [0, 1]."""
    @property
    def aligned_spread(self) -> float:
        """Aligned samples deviate uniformly up to this much from their direction (rad). Default 0.26, allowed [0,
        inf)."""
    @property
    def narrow_share(self) -> float:
        """Unguided planners: share of samples drawn where the map is narrow (an object centre where the pair at
        the ideal distance could not spin, `ConfigSpace::narrow_axis`), lying along the narrow place (across the
        nearest obstacle's direction, within `aligned_spread`), either end first. Default 0.5 for T-RRT, 0 for
        RRT (docs/planning.md, "Forced deformation: the T-RRT planners"). Default 0.0, allowed [0, 1]."""
    @property
    def narrow_straight_keep(self) -> float:
        """Unguided planners' narrow samples: a narrow place that runs straight on is kept with this probability
        (else redrawn), so corners draw more of them (1: uniform over the narrow places). Default 0.25, allowed
        [0, 1]."""
    @property
    def transition(self) -> TransitionKind:
        """T-RRT planners: the transition test (thesis: Algorithm 4; jaillet: Jaillet et al. 2008; local: Algorithm
        4 with one temperature per node). Default thesis for T-RRT-Path, local for T-RRT. Default 'thesis',
        allowed thesis, jaillet, local."""
    @property
    def initial_temperature(self) -> float:
        """Initial temperature of the transition test (cost units). Default 0.0625, allowed (0, inf)."""
    @property
    def min_temperature(self) -> float:
        """The temperature never drops below this (cost units): Algorithm 4's `T = c_new` would otherwise let one
        near-zero-cost move reset T to about 0 and starve every later uphill move. Default 0.0625, allowed [0,
        inf)."""
    @property
    def temperature_ratio(self) -> float:
        """Temperature change ratio (thesis: 2^0.8). Default 1.7411011265922485, allowed (1, inf)."""
    @property
    def c_max(self) -> float | None:
        """Nodes dearer than this are refused by the transition test; None: the cost at the distance limits (the
        dearer of min and max under `cost`: 4096 for the shipped formation under eq. 6.1). Default None, allowed
        (0, inf) or None."""
    @property
    def jaillet_k(self) -> float:
        """Jaillet test: cost normalisation K. Default 1.0, allowed (0, inf)."""
    @property
    def jaillet_max_fails(self) -> int:
        """Jaillet test: refusals in a row before the temperature rises. Default 10, allowed [0, 4294967295]."""
    @property
    def cost(self) -> CostKind:
        """The configuration cost every node, path cost and statistic uses (thesis: eq. 6.1, Table 6.1's;
        asymmetric: closing in 16× cheaper than stretching, thesis §6.3). Default 'thesis', allowed thesis,
        asymmetric."""
    @property
    def slide(self) -> bool:
        """When the map refuses every motion toward a sample, try once more toward the sample's centre slid onto
        the node's axis (its heading and distance kept): along a corridor the pair lies in, the way on. Default
        on for RRT-Path, T-RRT and T-RRT-Path (on forced-deformation maps samples beyond a corridor's bend pull
        its front nodes into the walls: docs/planning.md, "Forced deformation"); off for RRT, whose Table 6.1
        path costs it would raise. Default False, allowed true, false."""
    @property
    def max_turn(self) -> float:
        """Largest turn of the pair's heading in one expansion (rad); the centre moves at most `step` and each UAV
        at most `step` whatever the turn. Default 0.1, allowed (0, inf)."""
    @property
    def distance_step(self) -> float:
        """When the map refuses the motion at the ideal distance, the UAV distance changes by at most this (m) from
        its node's toward the sample's in one expansion, so the pair closes up or stretches only as far as the
        map forces it. Default 0.05, allowed (0, inf)."""
    @property
    def tighten_rounds(self) -> int:
        """T-RRT planners: after the first path, at most this many tightening rounds, each a search within a
        narrower band of UAV distances (bisection on max |d − l|); 0: the first path as it is, relaxed. Since
        the squeeze relaxation pivots the pair, 8 rounds (the default before) doubled the time on the forced
        maps for no gain there; 2 find the path at l on a bend the first search squeezed through. Default 2,
        allowed [0, 1000]."""
    @property
    def tighten_tolerance(self) -> float:
        """Tightening stops when the band that failed and the best path's max |d − l| are this close (m). Default
        0.02, allowed (0, inf)."""
    @property
    def tighten_stall(self) -> float:
        """A tightening round gives up after this many times the first search's longest run of samples without
        progress (the guiding index moving on, or a node nearer the goal). Default 2.0, allowed (0, inf)."""
    @property
    def relax_sweeps(self) -> int:
        """T-RRT planners: sweeps of the squeeze relaxation over the final path (0: none). Default 3, allowed [0,
        1000]."""
    @property
    def guide_bend(self) -> float:
        """Guided planners: a narrow stretch of the guiding path counts as a bend where it turns by more than this
        (rad) within half the ideal distance on either side of a point. Default 0.5, allowed [0, inf)."""
    @property
    def guide_patience(self) -> int:
        """Guided planners: the guiding index steps back by one when this many samples in a row add no node.
        Default 1000, allowed [1, 18446744073709551615]."""
    @property
    def time_limit(self) -> float | None:
        """Anytime refinement (`refine.rs`): after the first solution, keep improving the path under the objective
        J = length + `integrated_cost_weight` · ∫ c dσ until this many seconds after the search began (s; None:
        the first solution, unless `refine_rounds` asks for rounds). Never turns a found path into a failure:
        the first search runs to its own limits. Default None, allowed (0, inf) or None."""
    @property
    def refine_rounds(self) -> int:
        """Anytime refinement: at most this many rounds (0: no limit with `time_limit`, no refinement without it).
        The plan's stats record the rounds a run completed; the same seed and that many rounds give the same
        path, with or without a time limit. Default 0, allowed [0, 18446744073709551615]."""
    @property
    def integrated_cost_weight(self) -> float:
        """Anytime refinement: λ of the objective J = length + λ · ∫ c dσ (length in metres, ∫ c dσ the
        configuration cost integrated along the path, cost · m): at 1, a metre flown at 0.1 m from l (c = 1)
        weighs as much as a metre of path (docs/planning.md, "Anytime refinement"). Default 1.0, allowed [0,
        inf)."""
    # END GENERATED PlanParams
    @staticmethod
    def for_algorithm(algorithm: Algorithm | str) -> PlanParams: ...
    def to_dict(self) -> dict[str, Any]: ...
    @staticmethod
    def from_dict(data: dict[str, Any]) -> PlanParams: ...
    def with_text(self, name: str, text: str) -> PlanParams: ...
    @staticmethod
    def field_names() -> list[str]: ...
    @staticmethod
    def describe() -> list[dict[str, Any]]: ...
    def __eq__(self, other: object) -> bool: ...
    def __ne__(self, other: object) -> bool: ...
    def __hash__(self) -> int: ...

# ---- collision world (rust/world.rs, rust/world/) ----------------------------------------------------------

MAX_GRID_CELLS: int
CHORD_ALLOWANCE: float

class World:
    def __init__(
        self,
        border: list[list[float]],
        polygons: list[tuple[int, list[list[float]]]],
        circles: list[tuple[int, tuple[float, float], float]],
        formation: tuple[float, float, float, float, float],
    ) -> None: ...
    @staticmethod
    def from_grid(
        blocked: NDArray[np.bool_],
        resolution: float,
        origin: tuple[float, float, float],
        *,
        polygons: list[tuple[int, list[list[float]]]],
        circles: list[tuple[int, tuple[float, float], float]],
        formation: tuple[float, float, float, float, float],
    ) -> World: ...
    def cell_rectangles(self) -> NDArray[np.int64]: ...
    @property
    def grid_frame(self) -> tuple[int, int, float, tuple[float, float, float]] | None: ...
    @property
    def bounds(self) -> tuple[float, float, float, float]: ...
    def obstacles_outside_border(self) -> list[int]: ...
    def piece_count(self, index: int) -> int: ...
    def inside_obstacle(self, index: int, x: float, y: float) -> bool: ...
    def feasible(self, q: NDArray[np.float64]) -> NDArray[np.bool_]: ...
    def motion_feasible(self, a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.bool_]: ...
    def bezier_motion_feasible(
        self, start: NDArray[np.float64], control: NDArray[np.float64], end: NDArray[np.float64]
    ) -> NDArray[np.bool_]: ...
    def bezier_distance_range(
        self, start: NDArray[np.float64], control: NDArray[np.float64], end: NDArray[np.float64]
    ) -> NDArray[np.float64]: ...
    def body_motion_feasible(
        self, start: NDArray[np.float64], control: NDArray[np.float64], end: NDArray[np.float64]
    ) -> NDArray[np.bool_]: ...
    def pair_distance(self, q: NDArray[np.float64]) -> NDArray[np.float64]: ...
    def clearance(self, p: NDArray[np.float64]) -> NDArray[np.float64]: ...
    def with_margin(self, base: float, zones: list[tuple[float, float, float, float]] = ...) -> World: ...
    @property
    def margin(self) -> tuple[float, list[tuple[float, float, float, float]]]: ...
    def margin_at(self, q: NDArray[np.float64]) -> NDArray[np.float64]: ...
    def free_cells(
        self, xs: NDArray[np.float64], ys: NDArray[np.float64], origin: tuple[float, float], resolution: float
    ) -> int: ...
    def explain(
        self, q: tuple[float, float, float, float]
    ) -> tuple[str, str | None, int | None, float | None] | None: ...
    def bench_checks(self, q: NDArray[np.float64], motions: bool) -> tuple[float, int]: ...

def polygon_self_intersection(points: list[list[float]]) -> tuple[int, int] | None: ...

# ---- one definition of each rule, vectorized (rust/bindings/formulas.rs) ------------------------------------

def distance_cost(
    d: NDArray[np.float64], ideal_distance: float, kind: CostKind | str | None = None
) -> NDArray[np.float64]: ...
def path_statistics(
    path: NDArray[np.float64], ideal_distance: float, kind: CostKind | str | None = None
) -> dict[str, float]: ...
def segment_integrated_costs(
    a: NDArray[np.float64], b: NDArray[np.float64], ideal_distance: float, kind: CostKind | str | None = None
) -> NDArray[np.float64]: ...
def segment_distance_range(
    a: NDArray[np.float64], b: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
def polygon_area(points: list[list[float]]) -> float: ...
def body_configs(body: NDArray[np.float64]) -> NDArray[np.float64]: ...
def path_bodies(path: NDArray[np.float64]) -> NDArray[np.float64]: ...
def body_curve(
    start: NDArray[np.float64], control: NDArray[np.float64], end: NDArray[np.float64], t: NDArray[np.float64]
) -> NDArray[np.float64]: ...
def body_distance_range(
    start: NDArray[np.float64], control: NDArray[np.float64], end: NDArray[np.float64]
) -> NDArray[np.float64]: ...

# ---- the pair's path as one curve, and the figures of a path (rust/bindings/curve.rs) ------------------------

BODY_MAX_TURN: float
CLEARANCE_TOLERANCE: float
ROUNDING: float

class BodyCurve:
    @staticmethod
    def of_path(world: World, path: NDArray[np.float64], splits: int = ...) -> BodyCurve: ...
    @staticmethod
    def straight(path: NDArray[np.float64]) -> BodyCurve: ...
    def blended(
        self,
        world: World,
        ideal_distance: float,
        *,
        max_deviation: float | None = None,
        shrink: float = ...,
        tries: int = ...,
        short: float = ...,
    ) -> BodyCurve: ...
    @property
    def control(self) -> NDArray[np.float64]: ...
    @property
    def spans(self) -> NDArray[np.float64]: ...
    @property
    def stop(self) -> NDArray[np.bool_]: ...
    @property
    def blend(self) -> NDArray[np.bool_]: ...
    @property
    def ends(self) -> NDArray[np.float64]: ...
    @property
    def nodes(self) -> NDArray[np.float64]: ...
    @property
    def bodies(self) -> NDArray[np.float64]: ...
    @property
    def segments_split(self) -> int: ...
    @property
    def blending(self) -> dict[str, int | float]: ...
    @property
    def span(self) -> float: ...
    def __len__(self) -> int: ...
    def at(self, piece: NDArray[np.int64], t: NDArray[np.float64]) -> NDArray[np.float64]: ...
    def derivatives(self, piece: NDArray[np.int64], t: NDArray[np.float64]) -> NDArray[np.float64]: ...
    def sample(self, s: NDArray[np.float64]) -> NDArray[np.float64]: ...
    def uav_lengths(self) -> tuple[float, float]: ...
    def distance_range(self) -> tuple[float, float]: ...
    def integrated_cost(self, ideal_distance: float, kind: CostKind | str | None = None) -> float: ...
    def figures(self, world: World, ideal_distance: float, kind: CostKind | str | None = None) -> dict[str, float]: ...
    def feasible(self, world: World) -> NDArray[np.bool_]: ...
    def intervals(
        self, piece: NDArray[np.int64], t: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.int64]]: ...
    def first_infeasible_interval(
        self, world: World, piece: NDArray[np.int64], t: NDArray[np.float64]
    ) -> int | None: ...

def polyline_figures(
    world: World, samples: NDArray[np.float64], ideal_distance: float, kind: CostKind | str | None = None
) -> dict[str, float]: ...
def straight_body_integrals(
    a: NDArray[np.float64], b: NDArray[np.float64], ideal_distance: float, kind: CostKind | str | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
def body_motion_lengths(
    start: NDArray[np.float64], control: NDArray[np.float64], end: NDArray[np.float64]
) -> NDArray[np.float64]: ...
def body_motion_integrals(
    start: NDArray[np.float64],
    control: NDArray[np.float64],
    end: NDArray[np.float64],
    ideal_distance: float,
    kind: CostKind | str | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
def rounding_limits(
    ideal_distance: float, configs: NDArray[np.float64], kind: CostKind | str | None = None
) -> tuple[float, float]: ...
def zero_if_rounding(value: float, limit: float) -> float: ...

# ---- planners and guiding path (rust/planning/, rust/grid/guide.rs) ------------------------------------------

def plan(
    world: World,
    start: NDArray[np.float64] | tuple[float, float, float, float],
    goal: NDArray[np.float64] | tuple[float, float, float, float],
    guide: list[list[float]] | None,
    params: PlanParams,
) -> dict[str, Any]: ...
def path_objective(path: NDArray[np.float64], ideal_distance: float, params: PlanParams) -> float: ...
def guiding_path(
    world: World, start: tuple[float, float], goal: tuple[float, float], params: PlanParams
) -> dict[str, Any]: ...
def narrowest_place(world: World, point: tuple[float, float]) -> dict[str, Any]: ...
def narrowest_way(
    world: World, start: tuple[float, float], goal: tuple[float, float], resolution: float | None = None
) -> dict[str, Any] | None: ...
def needed_width(uav_radius: float, object_width: float) -> tuple[float, bool]: ...

# ---- grid layer (rust/grid/) ------------------------------------------------------------------------------------

def grid_distance_transform(occupied: NDArray[np.bool_], method: str = ...) -> NDArray[np.float64]: ...
def grid_astar(
    free: NDArray[np.bool_], start: tuple[int, int], goal: tuple[int, int]
) -> tuple[NDArray[np.int64], float] | None: ...
def grid_dijkstra(
    free: NDArray[np.bool_],
    start: tuple[int, int],
    goal: tuple[int, int],
    weights: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.int64], float] | None: ...
def grid_world_distance_map(
    world: World, resolution: float
) -> tuple[NDArray[np.bool_], NDArray[np.float64], tuple[float, float]]: ...
def grid_read_movingai(map_text: str, scen_text: str) -> tuple[NDArray[np.bool_], NDArray[np.float64]]: ...

# ---- trajectories (rust/trajectory/) ----------------------------------------------------------------------------

def time_optimal(points: NDArray[np.float64], max_speed: float, max_acceleration: float) -> NDArray[np.float64]: ...

# ---- simulation (rust/simulation/) ------------------------------------------------------------------------------

def simulation_defaults() -> dict[str, dict[str, Any]]: ...

class MpcTracker:
    def __init__(self, params: dict[str, Any], position: tuple[float, float, float]) -> None: ...
    def set_trajectory(self, points: NDArray[np.float64], dt: float) -> None: ...
    def step(self, tau: float, hold: bool = ..., rate: float = ..., ramp: float = ...) -> tuple[bool, int]: ...
    def position(self) -> tuple[float, float, float]: ...
    def velocity(self) -> tuple[float, float, float]: ...
    def acceleration(self) -> tuple[float, float, float]: ...
    def setpoint(self, index: int) -> tuple[float, float, float]: ...
    def trajectory_length(self) -> int: ...
    def stats(self) -> dict[str, Any]: ...

def object_geometry(params: dict[str, Any], formation: tuple[float, float, float]) -> dict[str, float]: ...
def object_hang(
    params: dict[str, Any], formation: tuple[float, float, float], distance: float
) -> dict[str, float] | None: ...
def swing_angles(
    uav1: NDArray[np.float64], uav2: NDArray[np.float64], centre: NDArray[np.float64]
) -> NDArray[np.float64]: ...
def time_scaling_advance(rate: float, ramp: float, after: float) -> float: ...

class PairPlant:
    def __init__(
        self,
        params: dict[str, Any],
        wind: dict[str, Any],
        seeds: tuple[int, int],
        positions: tuple[tuple[float, float, float], tuple[float, float, float]],
        *,
        object: dict[str, Any] | None = None,
        formation: tuple[float, float, float] | None = None,
    ) -> None: ...
    def step(self, tracker1: MpcTracker, tracker2: MpcTracker, duration: float) -> list[tuple[int, float]]: ...
    def place_object(self, centre: tuple[float, float], yaw: float) -> None: ...
    def hang_object(self) -> None: ...
    def attach(self, uav: int) -> bool: ...
    def let_go(self, uav: int) -> None: ...
    def touches(self, uav: int) -> bool: ...
    def holding(self, uav: int) -> bool: ...
    def set_joint(self, uav: int, locked: bool) -> None: ...
    def hang_depth(self, uav: int) -> float: ...
    def set_floor(self, uav: int, z: float) -> None: ...
    def on_floor(self, uav: int) -> bool: ...
    def position(self, uav: int) -> tuple[float, float, float]: ...
    def velocity(self, uav: int) -> tuple[float, float, float]: ...
    def grip_points(self) -> tuple[tuple[float, float, float], tuple[float, float, float]] | None: ...
    def max_thrust(self) -> float: ...
    def unconverged(self) -> int: ...
    def history(self, start: int = ...) -> dict[str, NDArray[np.float64]]: ...

class ObjectRig:
    def __init__(
        self,
        object: dict[str, Any],
        formation: tuple[float, float, float],
        uav_masses: tuple[float, float],
        positions: NDArray[np.float64],
    ) -> None: ...
    def set_velocities(self, velocities: NDArray[np.float64]) -> None: ...
    def step(self, thrust: NDArray[np.float64], h: float) -> NDArray[np.float64]: ...
    def positions(self) -> NDArray[np.float64]: ...
    def velocities(self) -> NDArray[np.float64]: ...
    def energy(self) -> float: ...
    def taut(self) -> tuple[bool, bool]: ...

# ---- flight logs (rust/flightlog/) ------------------------------------------------------------------------------

class FlightLogScanner:
    def __init__(self) -> None: ...
    def set_channel(self, channel_id: int, kind: int) -> None: ...
    def knows(self, channel_id: int) -> bool: ...
    def scan(
        self, data: bytes
    ) -> tuple[list[tuple[int, int, int]], int, int, str | None, list[tuple[int, int, bytes]]]: ...
    def scan_ros1(
        self, data: bytes
    ) -> tuple[list[tuple[int, int, int]], int, int, str | None, list[tuple[int, int, bytes]]]: ...
    def add_batch(
        self, channels: list[int], log_times: list[int], payloads: list[bytes]
    ) -> list[tuple[int, int, bytes]]: ...
    def add_message(self, channel_id: int, log_time: int, data: bytes) -> tuple[int, int, bytes] | None: ...
    def counts(self) -> dict[int, int]: ...
    def take(
        self, channel_id: int
    ) -> tuple[NDArray[np.uint64], NDArray[np.int64], NDArray[np.float64], int, str | None, bytes | None]: ...

def mcap_crc32(data: bytes) -> int: ...
def decode_pose(kind: int, data: bytes) -> tuple[int, float, float, float]: ...
