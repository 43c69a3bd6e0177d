//! The four planners of thesis chapter 6 for the carrying pair: RRT (Algorithm 1), RRT-Path (Algorithm 2),
//! T-RRT (Algorithms 3 and 4) and T-RRT-Path (Algorithm 5), one loop with two switches (guided sampling,
//! transition test). A tree node holds both UAV positions; an expansion moves the pair as a body (its centre
//! toward the sample's, its heading by a bounded turn, its UAV distance toward the ideal distance as far as
//! the map allows: `sampling::steer_body`, `distance_choices`), each UAV at most one step, and every added
//! edge passes the continuous motion check.
//!
//! The planners are generic over [`ConfigSpace`] (the collision world implements it); the guiding path is an
//! input (`&[[f64; 2]]`, object-centre points from start to goal) so that the grid layer stays a separate seam.

pub mod params;
pub mod quality;
pub mod refine;
pub mod sampling;
pub mod transition;
pub mod tree;

#[cfg(test)]
mod tests;

use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

use crate::CoreError;
pub use params::{Algorithm, CostKind, PlanParams, TransitionKind, THESIS_TEMPERATURE_RATIO};
pub use quality::{path_statistics, segment_integrated_cost, PathStatistics};
use sampling::{guide_yaws, norm, resample_guide, sample_pair, steer_body, Orientation, Region, Sample};
use transition::TransitionTest;
pub use transition::{config_cost, deviation_cost, distance_cost, path_cost, uav_distance};
use tree::Tree;

pub use crate::world::Config;
use crate::world::World;

/// What the planners need of the world.
pub trait ConfigSpace {
    /// SPEC §1 feasibility of one configuration, distance bounds included.
    fn config_feasible(&self, q: &Config) -> bool;
    /// The straight motion a → b, checked continuously, both end configurations included.
    fn motion_feasible(&self, a: &Config, b: &Config) -> bool;
    /// `motion_feasible` for an `a` known to be feasible (a tree node); a world may skip checking `a` again.
    fn motion_feasible_from_feasible(&self, a: &Config, b: &Config) -> bool {
        self.motion_feasible(a, b)
    }
    /// The straight motion a → b in body coordinates (centre, heading the short way, UAV distance each
    /// linear: how the trajectories fly a segment, docs/trajectories.md), checked continuously, both ends
    /// included. The anytime refinement (`refine.rs`) keeps every edge feasible both ways.
    fn body_motion_feasible(&self, a: &Config, b: &Config) -> bool;
    /// xmin, ymin, xmax, ymax of the map.
    fn bounds(&self) -> [f64; 4];
}

impl ConfigSpace for World {
    fn config_feasible(&self, q: &Config) -> bool {
        World::config_feasible(self, q)
    }
    fn motion_feasible(&self, a: &Config, b: &Config) -> bool {
        World::motion_feasible(self, a, b)
    }
    fn motion_feasible_from_feasible(&self, a: &Config, b: &Config) -> bool {
        World::motion_feasible_from_feasible(self, a, b)
    }
    fn body_motion_feasible(&self, a: &Config, b: &Config) -> bool {
        World::body_motion_feasible(self, &refine::straight_body_motion(a, b))
    }
    fn bounds(&self) -> [f64; 4] {
        World::bounds(self)
    }
}

impl Problem {
    /// Start and goal on `world` with the world's formation distances.
    pub fn on_world(world: &World, start: Config, goal: Config) -> Problem {
        let f = world.formation();
        Problem {
            start,
            goal,
            ideal_distance: f.ideal_distance,
            min_distance: f.min_distance,
            max_distance: f.max_distance,
        }
    }
}

/// Start, goal and the formation's distances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Problem {
    pub start: Config,
    pub goal: Config,
    pub ideal_distance: f64,
    pub min_distance: f64,
    pub max_distance: f64,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    GoalReached,
    NodeLimit,
    IterationLimit,
    /// A refinement's re-planning search ran into the run's time limit (never the run's own stop).
    TimeLimit,
}

impl StopReason {
    pub fn name(self) -> &'static str {
        match self {
            StopReason::GoalReached => "goal reached",
            StopReason::NodeLimit => "node limit",
            StopReason::IterationLimit => "iteration limit",
            StopReason::TimeLimit => "time limit",
        }
    }
}

/// The result of one run.
#[derive(Debug, Clone)]
pub struct PlanOutcome {
    pub success: bool,
    pub stop: StopReason,
    /// Start to goal (empty when no path was found).
    pub path: Vec<Config>,
    pub path_cost: f64,
    /// Every tree node and its parent index (`u32::MAX` for the root), for plots.
    pub tree_nodes: Vec<Config>,
    pub tree_parents: Vec<u32>,
    /// The resampled guiding path the run followed (empty for unguided planners).
    pub guide: Vec<[f64; 2]>,
    pub iterations: usize,
    pub rejected_infeasible: usize,
    pub rejected_transition: usize,
    /// Expansions that could not move (the sample coincided with its nearest node).
    pub rejected_no_motion: usize,
    /// Furthest guiding index reached.
    pub guide_index: usize,
    pub final_temperature: f64,
    pub c_max: f64,
    /// Seconds spent in the search loop and the refinement after it.
    pub plan_time: f64,
    /// Refinement rounds completed (0 without refinement); `PlanParams::refine_rounds` = this repeats the run.
    pub refine_rounds: usize,
    /// The best path's objective over time, one point per improvement, the first solution first (empty
    /// without a path; `refine::Progress`).
    pub progress: Vec<refine::Progress>,
}

/// The default c_max: the cost under `kind` at the distance limits (the dearer of min and max; under eq. 6.1 the
/// farther of them from l: 4096 for the shipped formation, 3.0 m in 2.2–3.4 m, and 1296 for the OMPL peer's,
/// 2.6 m in 2.0–3.2 m), so the test never refuses a deviation the map forces. The body expansion already keeps
/// the pair at l wherever the map allows it; half the smaller margin (the default before it, 16 there) left
/// T-RRT-Path stuck at the iteration limit on 3–7% of the generated tight bends, which need the pair closed up
/// further (docs/planning.md).
pub fn default_c_max(problem: &Problem, kind: CostKind) -> f64 {
    let l = problem.ideal_distance;
    deviation_cost(problem.max_distance - l, kind).max(deviation_cost(problem.min_distance - l, kind))
}

fn check_problem(problem: &Problem) -> Result<(), CoreError> {
    let all = problem.start.iter().chain(problem.goal.iter());
    if !all.clone().all(|v| v.is_finite()) {
        return Err(CoreError::InvalidInput("start and goal must be finite".into()));
    }
    let (l, lo, hi) = (problem.ideal_distance, problem.min_distance, problem.max_distance);
    if !(lo.is_finite() && hi.is_finite() && l.is_finite() && 0.0 < lo && lo <= l && l <= hi) {
        return Err(CoreError::InvalidInput(format!(
            "formation distances must satisfy 0 < min ({lo}) <= ideal ({l}) <= max ({hi})"
        )));
    }
    Ok(())
}

fn within_tolerance(q: &Config, goal: &Config, tol: f64) -> bool {
    norm(q[0] - goal[0], q[1] - goal[1]) <= tol && norm(q[2] - goal[2], q[3] - goal[3]) <= tol
}

/// The angle between the pair's yaw (UAV 1 toward UAV 2) and `yaw`, in [0, π].
#[inline]
fn yaw_gap(q: &Config, yaw: f64) -> f64 {
    let d = ((q[3] - q[1]).atan2(q[2] - q[0]) - yaw).rem_euclid(2.0 * std::f64::consts::PI);
    d.min(2.0 * std::f64::consts::PI - d)
}

#[inline]
fn centre(q: &Config) -> [f64; 2] {
    [0.5 * (q[0] + q[2]), 0.5 * (q[1] + q[3])]
}

/// Run one planner. `guide` (object-centre points from start to goal) is required by the guided planners and
/// ignored by the others. Start and goal must be feasible (the map loader checks them); an infeasible start
/// is an input error. With `time_limit` or `refine_rounds` the first path is then refined (`refine.rs`).
pub fn plan<S: ConfigSpace + ?Sized>(
    space: &S,
    problem: &Problem,
    guide: Option<&[[f64; 2]]>,
    params: &PlanParams,
) -> Result<PlanOutcome, CoreError> {
    let first = search(space, problem, guide, params, None)?;
    Ok(refine::refine(space, problem, guide, params, first))
}

/// The search of `plan` up to its first solution; a `deadline` stops it early (`StopReason::TimeLimit`).
fn search<S: ConfigSpace + ?Sized>(
    space: &S,
    problem: &Problem,
    guide: Option<&[[f64; 2]]>,
    params: &PlanParams,
    deadline: Option<Instant>,
) -> Result<PlanOutcome, CoreError> {
    params.validate()?;
    check_problem(problem)?;
    let algorithm = params.algorithm;
    let guide: Vec<[f64; 2]> = if algorithm.guided() {
        let g = guide
            .filter(|g| !g.is_empty())
            .ok_or_else(|| CoreError::InvalidInput(format!("{} needs a guiding path", algorithm.name())))?;
        if !g.iter().all(|p| p[0].is_finite() && p[1].is_finite()) {
            return Err(CoreError::InvalidInput("guiding path must be finite".into()));
        }
        resample_guide(g, params.guide_spacing)
    } else {
        Vec::new()
    };
    if !space.config_feasible(&problem.start) {
        return Err(CoreError::InvalidInput("the start configuration is not feasible".into()));
    }
    if !space.config_feasible(&problem.goal) {
        return Err(CoreError::InvalidInput("the goal configuration is not feasible".into()));
    }

    let clock = Instant::now();
    let l = problem.ideal_distance;
    let cost = params.cost;
    let c_max = params.c_max.unwrap_or_else(|| default_c_max(problem, cost));
    let mut rng = Pcg64Mcg::seed_from_u64(params.seed);
    let mut transition = TransitionTest::new(params, c_max);
    let bounds = space.bounds();
    let capacity = params.max_nodes.min(1 << 16);
    let mut tree = Tree::new(problem.start, config_cost(&problem.start, l, cost), capacity);
    tree.track_target(problem.goal);

    let goal_yaw = (problem.goal[3] - problem.goal[1]).atan2(problem.goal[2] - problem.goal[0]);
    let goal_distance = uav_distance(&problem.goal);
    let start_yaw = (problem.start[3] - problem.start[1]).atan2(problem.start[2] - problem.start[0]);
    let yaws = if guide.is_empty() { Vec::new() } else { guide_yaws(&guide, start_yaw, goal_yaw, l) };
    let mut guide_index = 0usize;
    let mut iterations = 0usize;
    let (mut rej_infeasible, mut rej_transition, mut rej_still) = (0usize, 0usize, 0usize);
    let mut goal_node: Option<usize> = None;
    let mut stop = StopReason::IterationLimit;

    // A start already within tolerance of the goal connects directly.
    if within_tolerance(&problem.start, &problem.goal, params.goal_tolerance) {
        goal_node = connect_goal(space, &mut tree, 0, problem, cost);
    }

    if goal_node.is_none() {
        loop {
            if tree.len() >= params.max_nodes {
                stop = StopReason::NodeLimit;
                break;
            }
            if iterations >= params.max_iterations {
                stop = StopReason::IterationLimit;
                break;
            }
            if deadline.is_some_and(|d| Instant::now() >= d) {
                stop = StopReason::TimeLimit;
                break;
            }
            iterations += 1;

            let sample = if rng.random::<f64>() < params.goal_bias {
                Sample::Goal
            } else {
                let aligned = rng.random::<f64>() < params.aligned_share;
                let (region, orientation) = if algorithm.guided() {
                    let region = Region::Disc { center: guide[guide_index], radius: params.guide_radius };
                    let orientation = if aligned {
                        Orientation::Along { yaw: yaws[guide_index], spread: params.aligned_spread }
                    } else {
                        Orientation::Uniform
                    };
                    (region, orientation)
                } else {
                    let orientation = if aligned {
                        Orientation::TowardGoal {
                            goal: centre(&problem.goal),
                            goal_yaw,
                            zone: l,
                            spread: params.aligned_spread,
                        }
                    } else {
                        Orientation::Uniform
                    };
                    (Region::Bounds(bounds), orientation)
                };
                let spread = params.sample_distance_spread;
                let lo = l + (problem.min_distance - l) * spread;
                let hi = l + (problem.max_distance - l) * spread;
                sample_pair(&mut rng, region, lo, hi, orientation)
            };
            let (near, target, ordered) = match sample {
                Sample::Goal => (tree.nearest_to_target().expect("the goal is tracked").0, problem.goal, true),
                Sample::Ordered(a) => (tree.nearest(&a).0, a, true),
                // The nearer of the two assignments, in one query of the mirrored index.
                Sample::Unordered([a, b]) => match tree.nearest_either(&a) {
                    (i, false, _) => (i, a, false),
                    (i, true, _) => (i, b, false),
                },
            };
            let q_near = *tree.node(near);
            // The goal sample aims at the goal's own UAV distance (a load put down closed up, say: the goal is
            // reached only within `goal_tolerance` of each UAV's position); every other sample at l.
            let aim = if matches!(sample, Sample::Goal) { goal_distance } else { l };
            let mut expansion = Expansion::NoMotion;
            for d in distance_choices(aim, uav_distance(&q_near), uav_distance(&target), params.distance_step) {
                let q_new = steer_body(&q_near, &target, ordered, d, params.step, params.max_turn);
                if q_new == q_near {
                    continue;
                }
                let c_new = config_cost(&q_new, l, cost);
                // Algorithm 4 refuses c_new > c_max without touching T, so testing it before the (dear) collision
                // check changes no outcome, only the work. The later choices lie no nearer l than this one.
                if algorithm.uses_transition_test() && c_new > c_max {
                    expansion = Expansion::AboveCMax;
                    break;
                }
                // q_near is a tree node: the start and every node passed this check, so q_near is feasible.
                if space.motion_feasible_from_feasible(&q_near, &q_new) {
                    expansion = Expansion::Feasible(q_new, c_new);
                    break;
                }
                expansion = Expansion::Infeasible;
            }
            let (q_new, c_new) = match expansion {
                Expansion::Feasible(q, c) => (q, c),
                Expansion::NoMotion => {
                    rej_still += 1;
                    continue;
                }
                Expansion::AboveCMax => {
                    rej_transition += 1;
                    continue;
                }
                Expansion::Infeasible => {
                    rej_infeasible += 1;
                    continue;
                }
            };
            if algorithm.uses_transition_test() && !transition.accept(near, tree.cost(near), c_new, &mut rng) {
                rej_transition += 1;
                continue;
            }
            let new = tree.add(q_new, c_new, near);
            transition.added(new, near, tree.cost(near), c_new);

            if algorithm.guided() {
                let c = centre(&q_new);
                let g = guide[guide_index];
                if guide_index + 1 < guide.len()
                    && norm(c[0] - g[0], c[1] - g[1]) < params.guide_tolerance
                    && yaw_gap(&q_new, yaws[guide_index]) <= params.guide_yaw_tolerance
                {
                    guide_index += 1;
                }
            }
            if within_tolerance(&q_new, &problem.goal, params.goal_tolerance) {
                goal_node = connect_goal(space, &mut tree, new, problem, cost);
                if goal_node.is_some() {
                    break;
                }
            }
        }
    }

    let plan_time = clock.elapsed().as_secs_f64();
    let (success, path) = match goal_node {
        Some(i) => {
            stop = StopReason::GoalReached;
            (true, tree.path_to(i))
        }
        None => (false, Vec::new()),
    };
    let path_cost = path_cost(&path, l, cost);
    let tree_parents = tree.parents().to_vec();
    Ok(PlanOutcome {
        success,
        stop,
        path,
        path_cost,
        tree_nodes: tree.nodes().to_vec(),
        tree_parents,
        guide,
        iterations,
        rejected_infeasible: rej_infeasible,
        rejected_transition: rej_transition,
        rejected_no_motion: rej_still,
        guide_index,
        final_temperature: transition.temperature(),
        c_max,
        plan_time,
        refine_rounds: 0,
        progress: Vec::new(),
    })
}

/// How one expansion ended.
enum Expansion {
    /// Every choice of distance was the node itself (the sample coincides with it).
    NoMotion,
    /// The first choice that moved was dearer than c_max.
    AboveCMax,
    /// No choice passed the motion check.
    Infeasible,
    Feasible(Config, f64),
}

/// The UAV distances an expansion aims at, in order: the ideal distance `l` (the goal's distance for a goal
/// sample); then, when the map refuses that
/// motion, halfway between the node's distance and l, the node's own distance, and the node's distance moved
/// by at most `distance_step` toward the sample's. So the pair keeps (or regains) the ideal distance wherever
/// the map allows and otherwise deviates a little at a time, as far as the map forces it and the transition
/// test lets it; the sample's distance, uniform over the band, says which way. Choices equal to an earlier one
/// are left out.
fn distance_choices(l: f64, node: f64, sample: f64, distance_step: f64) -> impl Iterator<Item = f64> {
    let nudged = node + (sample - node).clamp(-distance_step, distance_step);
    let choices = [l, 0.5 * (l + node), node, nudged, sample];
    (0..choices.len()).filter_map(move |i| {
        let d = choices[i];
        (!choices[..i].iter().any(|&e| (e - d).abs() < 1e-9)).then_some(d)
    })
}

/// Node `from` is within tolerance: end the path on the exact goal if that last motion is feasible.
fn connect_goal<S: ConfigSpace + ?Sized>(
    space: &S,
    tree: &mut Tree,
    from: usize,
    problem: &Problem,
    kind: CostKind,
) -> Option<usize> {
    let q = *tree.node(from);
    if q == problem.goal {
        return Some(from);
    }
    if space.motion_feasible_from_feasible(&q, &problem.goal) {
        Some(tree.add(problem.goal, config_cost(&problem.goal, problem.ideal_distance, kind), from))
    } else {
        None
    }
}
