//! dualcarry core: plain Rust, no Python. The `bindings` module (feature `python`) is the only place that
//! knows PyO3; everything else returns `Result<_, CoreError>`.
//!
//! Every module is private; the crate offers the deliberate list of names below, which is what the binding and
//! the benches use. The modules form layers, lowest first, each using only the ones before it (checked by
//! tests/test_core_layers.py, which reads the `crate::` paths of every file):
//!
//! 1. leaves: `error`, `choice` and `params` (the declared parameter sets), `polygon`, `edt` (distance
//!    transforms);
//! 2. `world`: the collision world of a map (spec, clearance lattice, motion checks, Bézier and body motions,
//!    grid worlds);
//! 3. `grid`: rasterisation, grid search and the guiding path, on a world;
//! 4. `planning`: the planners, on a world and a guiding path;
//! 5. `trajectory` (time-optimal profiles), `simulation` (MPC tracker, UAV plant, the carried object),
//!    `flightlog` (log scanner):
//!    independent of each other and of the layers above the leaves;
//! 6. `bindings` (feature `python`): the Python module `dualcarry._core`.

mod choice;
mod edt;
mod error;
mod params;
mod polygon;

mod world;

mod grid;

mod planning;

mod flightlog;
mod simulation;
mod trajectory;

#[cfg(feature = "python")]
mod bindings;

pub use error::CoreError;
pub use params::{join_doc, Field, ParamValue};

pub use edt::{
    distance_transform, exact_edt, exact_edt_squared, DtMethod, CHAMFER3_MAX_RELATIVE_ERROR,
    CHAMFER5_MAX_RELATIVE_ERROR,
};
pub use polygon::{area as polygon_area, self_intersection as polygon_self_intersection};

pub use world::body::{bodies_of_path, body_of, config_of, Body, BodyMotion};
pub use world::curve::{
    uav_lengths, BlendOptions, BlendStats, BodyCurve, CLEARANCE_TOLERANCE, MAX_TURN as BODY_MAX_TURN,
    SPLITS as BODY_SPLITS,
};
pub use world::{
    lerp, segment_min_distance, uav_distance, BezierMotion, CellRect, Config, Formation, GridFrame, GridSpec,
    Infeasibility, Margin, Obstacle, Part, World, WorldSpec, Zone, CHORD_ALLOWANCE, CONTACT_TOLERANCE,
    MAX_ADVANCEMENT_STEPS, MAX_GRID_CELLS, ZONE_SLOPE,
};

pub use grid::guide::widest_bottleneck;
pub use grid::movingai::{parse_map as parse_movingai_map, parse_scen as parse_movingai_scen, MovingAiMap, Scenario};
pub use grid::search::{astar, dijkstra, grid_successors, octile};
pub use grid::{
    grid_astar, grid_dijkstra, guiding_path, narrowest_place, narrowest_way, needed_width, pair_width, GridPath,
    GuideGrid, GuideMethod, GuideOptions, GuidePath, GuideSearch, Narrowest, OccupancyGrid,
};

pub use planning::quality::{
    body_motion_integrals, coordinate_scale, curve_figures, curve_integrated_cost, polyline_figures, rounding_limits,
    straight_body_integrals, zero_if_rounding, Figures, RoundingLimits, ROUNDING,
};
pub use planning::refine::{objective as refinement_objective, Progress as RefinementProgress};
pub use planning::{
    config_cost, deviation_cost, distance_cost, path_cost, path_statistics, plan, segment_integrated_cost, Algorithm,
    ConfigSpace, CostKind, PathStatistics, PlanOutcome, PlanParams, Problem, StopReason, TransitionKind,
    THESIS_TEMPERATURE_RATIO,
};

pub use flightlog::{crc32, decode_pose, ChannelKind, ChunkReport, Pose, PoseColumns, RawMessage, Scanner};
pub use simulation::{
    swing_angle, AxisLimits, Body as ObjectBody, Command, Event, Formation as ObjectFormation,
    Geometry as ObjectGeometry, Hang, Joint, Link, LoadParams, Mechanics, MpcParams, PairFlight, Plant, PlantParams,
    Sample as ObjectSample, StepOutcome, TimeScaling, Tracker, TrackerStats, Trajectory, Wind,
    CAPTURE_RADIUS as GRIP_CAPTURE_RADIUS, CONTACT_TOLERANCE as GRIP_CONTACT_TOLERANCE, G as GRAVITY,
};
pub use trajectory::{time_optimal, Limits, PathPoint};
