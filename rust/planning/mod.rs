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
pub mod relax;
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
    /// Whether the pair at UAV distance `d` could spin about `centre`: nothing lies within its reach there.
    /// The guiding path's headings turn where it can (`sampling::guide_yaws`). A space that cannot say
    /// answers true everywhere (every turn then counts alike).
    fn room_to_spin(&self, _centre: [f64; 2], _d: f64) -> bool {
        true
    }
    /// Where the pair at UAV distance `d` could not spin about the free point `centre` (the map is narrow there),
    /// the direction across that of the nearest obstacle (rad): along a corridor, round a corner's tip. None
    /// where it could spin, inside an obstacle, or from a space that cannot say. T-RRT's narrow samples
    /// (`PlanParams::narrow_share`) lie along it.
    fn narrow_axis(&self, _centre: [f64; 2], _d: f64) -> Option<f64> {
        None
    }
    /// Metres from the pair at the feasible `q` to the nearest obstacle or border edge (0 when it touches one),
    /// for the squeeze relaxation (`relax`); None from a space that cannot say (the relaxation then does nothing).
    fn pair_clearance(&self, _q: &Config) -> Option<f64> {
        None
    }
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
    fn room_to_spin(&self, centre: [f64; 2], d: f64) -> bool {
        // The pair's reach from its centre: half its length plus a UAV's radius, or the object's corner.
        let f = self.formation();
        let reach = (0.5 * d + f.uav_radius).max(norm(0.5 * d, 0.5 * f.object_width));
        self.clearance(centre) >= reach
    }
    fn narrow_axis(&self, centre: [f64; 2], d: f64) -> Option<f64> {
        let f = self.formation();
        let reach = (0.5 * d + f.uav_radius).max(norm(0.5 * d, 0.5 * f.object_width));
        let clearance = self.clearance(centre);
        if clearance <= 0.0 || clearance >= reach {
            return None;
        }
        let p = self.nearest_obstacle_point(centre)?;
        // Narrow across, not only near a wall: the point d from the nearest obstacle straight across lies in
        // another (a room's walls have room across them, a corridor narrower than d has none).
        let (ux, uy) = ((centre[0] - p[0]) / clearance, (centre[1] - p[1]) / clearance);
        let across = [centre[0] + ux * (d - clearance), centre[1] + uy * (d - clearance)];
        if self.clearance(across) > 0.0 {
            return None;
        }
        Some(uy.atan2(ux) + 0.5 * std::f64::consts::PI)
    }
    fn pair_clearance(&self, q: &Config) -> Option<f64> {
        Some(self.pair_distance(q))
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
    /// Seconds spent in the search loop (and the refinement after it, `refine.rs`).
    pub plan_time: f64,
    /// The first path's largest |d − l| along its motions (before tightening; None without a path).
    pub first_deviation: Option<f64>,
    /// Tightening rounds run.
    pub tightening_rounds: usize,
    /// The widest band |d − l| in which a tightening round found no path (or the start's or goal's own deviation,
    /// which every path has).
    pub tightening_floor: f64,
    /// Node moves of the squeeze relaxation that stood.
    pub relaxed_moves: usize,
    /// Refinement rounds completed (0 without refinement); `PlanParams::refine_rounds` = this repeats the run.
    pub refine_rounds: usize,
    /// The best path's objective over time, one point per improvement, the search's path first (empty without
    /// a path; `refine::Progress`).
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

/// The UAV distances a search may use: the formation's whole band for the first search, a narrower one around
/// the ideal distance for a tightening round.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Band {
    lo: f64,
    hi: f64,
    /// Narrower than the formation's limits (the motion check keeps those already).
    narrowed: bool,
}

impl Band {
    fn whole(problem: &Problem) -> Band {
        Band { lo: problem.min_distance, hi: problem.max_distance, narrowed: false }
    }

    /// Every distance within `deviation` of the ideal one (and within the formation's limits).
    fn around(problem: &Problem, deviation: f64) -> Band {
        let l = problem.ideal_distance;
        Band {
            lo: (l - deviation).max(problem.min_distance),
            hi: (l + deviation).min(problem.max_distance),
            narrowed: true,
        }
    }

    /// Does the straight motion a → b stay within the band? (b is already within it: the expansion chose its
    /// distance so; the UAV distance along a straight motion is largest at an end and smallest in closed form.)
    fn holds_motion(&self, a: &Config, b: &Config) -> bool {
        !self.narrowed || crate::world::segment_min_distance(a, b) >= self.lo
    }
}

/// The largest |d − l| along the straight motion a → b (at an end, or where the chord of a turn dips).
pub fn edge_deviation(a: &Config, b: &Config, ideal_distance: f64) -> f64 {
    let dmin = crate::world::segment_min_distance(a, b);
    (uav_distance(a) - ideal_distance).abs().max((uav_distance(b) - ideal_distance).abs()).max(ideal_distance - dmin)
}

/// The largest |d − l| along a path's straight motions (its one node's for a path without motion).
pub fn path_deviation(path: &[Config], ideal_distance: f64) -> f64 {
    match path {
        [] => 0.0,
        [q] => (uav_distance(q) - ideal_distance).abs(),
        _ => path.windows(2).map(|w| edge_deviation(&w[0], &w[1], ideal_distance)).fold(0.0, f64::max),
    }
}

/// The guiding path as the guided planners follow it: the resampled points and, at each, what it asks of the
/// pair's heading (docs/planning.md, "The guide's headings").
struct Course {
    points: Vec<[f64; 2]>,
    /// The heading along the path (UAV 1 toward UAV 2), its ends chosen for the least turning (`guide_yaws`).
    yaws: Vec<f64>,
    kinds: Vec<HeadingKind>,
}

/// What a guiding point asks of the pair's heading.
#[derive(Debug, Clone, Copy, PartialEq)]
enum HeadingKind {
    /// Face the guide's way (UAV 2 ahead): where the pair could spin about the point, and near the goal.
    Directed,
    /// Lie along the guide, either end first: a narrow, straight stretch, where the pair cannot turn round.
    Axis,
    /// A narrow bend: face the guide's way through it (turning with the way), or lie along the way out of it
    /// (`exit`, either end first: at an acute corner the pair turns by the smaller angle, one end into the
    /// corner's tip, and goes on with the other end first).
    Bend { exit: f64 },
}

impl Course {
    fn new<S: ConfigSpace + ?Sized>(
        space: &S,
        problem: &Problem,
        points: Vec<[f64; 2]>,
        params: &PlanParams,
    ) -> Course {
        let l = problem.ideal_distance;
        let yaw = |q: &Config| (q[3] - q[1]).atan2(q[2] - q[0]);
        let yaws = guide_yaws(&points, yaw(&problem.start), yaw(&problem.goal), l);
        let end = points.last().copied().unwrap_or([0.0; 2]);
        let chords = sampling::guide_chords(&points, 0.5 * l);
        let roomy = |p: &[f64; 2]| norm(p[0] - end[0], p[1] - end[1]) < l || space.room_to_spin(*p, l);
        let mut kinds: Vec<HeadingKind> = points
            .iter()
            .zip(&chords)
            .map(|(p, c)| {
                if roomy(p) {
                    HeadingKind::Directed
                } else if c.1 <= params.guide_bend {
                    HeadingKind::Axis
                } else {
                    HeadingKind::Bend { exit: f64::NAN }
                }
            })
            .collect();
        // A bend's way out: the heading at the first point after it that is not a bend (the goal's at the end).
        let mut exit = yaw(&problem.goal);
        for i in (0..kinds.len()).rev() {
            match &mut kinds[i] {
                HeadingKind::Bend { exit: e } => *e = exit,
                _ => exit = yaws[i],
            }
        }
        Course { points, yaws, kinds }
    }

    /// The heading an aligned sample at point `i` takes (before its spread) and whether it is ordered.
    fn aligned(&self, i: usize, rng: &mut Pcg64Mcg) -> (f64, bool) {
        match self.kinds[i] {
            HeadingKind::Directed => (self.yaws[i], true),
            HeadingKind::Axis => (self.yaws[i], false),
            HeadingKind::Bend { exit } => {
                if rng.random::<f64>() < 0.5 {
                    (self.yaws[i], true)
                } else {
                    (exit, false)
                }
            }
        }
    }

    /// May the guiding index move on from point `i` now that `q` joined the tree?
    fn passed(&self, i: usize, q: &Config, params: &PlanParams) -> bool {
        let c = centre(q);
        let g = self.points[i];
        if !(i + 1 < self.points.len() && norm(c[0] - g[0], c[1] - g[1]) < params.guide_tolerance) {
            return false;
        }
        let axis_gap = |yaw: f64| {
            let g = yaw_gap(q, yaw);
            g.min(std::f64::consts::PI - g)
        };
        let tol = params.guide_yaw_tolerance;
        match self.kinds[i] {
            HeadingKind::Directed => yaw_gap(q, self.yaws[i]) <= tol,
            HeadingKind::Axis => axis_gap(self.yaws[i]) <= tol,
            HeadingKind::Bend { exit } => yaw_gap(q, self.yaws[i]) <= tol || axis_gap(exit) <= tol,
        }
    }
}

/// How one search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SearchEnd {
    /// The goal joined the tree as this node.
    Goal(usize),
    NodeLimit,
    IterationLimit,
    /// A tightening round made no progress for its allowance of samples.
    Stalled,
    /// The deadline of a refinement's re-planning search (`refine.rs`) passed.
    TimeLimit,
}

/// What may stop a search besides the goal.
#[derive(Debug, Clone, Copy)]
struct Limits {
    nodes: usize,
    iterations: usize,
    /// Samples without progress (the guiding index moving on, or a node nearer the goal than any before).
    stall: usize,
    /// A refinement's re-planning search stops here (`refine.rs`; None for the run's own search).
    deadline: Option<Instant>,
}

/// The state shared by the first search and the tightening rounds: the one random generator and the counters.
struct Search<'a, S: ConfigSpace + ?Sized> {
    space: &'a S,
    problem: &'a Problem,
    params: &'a PlanParams,
    course: Option<&'a Course>,
    rng: Pcg64Mcg,
    c_max: f64,
    iterations: usize,
    rejected_infeasible: usize,
    rejected_transition: usize,
    rejected_no_motion: usize,
    /// The longest run of samples without progress in the last search.
    longest_stall: usize,
}

impl<'a, S: ConfigSpace + ?Sized> Search<'a, S> {
    /// Grow `tree` toward the goal within `band` from guiding index `guide_index` until the goal is reached or
    /// a limit stops it.
    fn grow(
        &mut self,
        tree: &mut Tree,
        band: Band,
        guide_index: &mut usize,
        transition: &mut TransitionTest,
        limits: Limits,
    ) -> SearchEnd {
        let (space, problem, params) = (self.space, self.problem, self.params);
        let algorithm = params.algorithm;
        let l = problem.ideal_distance;
        let cost = params.cost;
        let c_max = self.c_max;
        let bounds = space.bounds();
        let goal_yaw = (problem.goal[3] - problem.goal[1]).atan2(problem.goal[2] - problem.goal[0]);
        let goal_distance = uav_distance(&problem.goal);
        let goal_cost = config_cost(&problem.goal, l, cost);
        let spread = params.sample_distance_spread;
        let sample_lo = (l + (problem.min_distance - l) * spread).max(band.lo);
        let sample_hi = (l + (problem.max_distance - l) * spread).min(band.hi);
        let start_iterations = self.iterations;
        let mut last_progress = self.iterations;
        let mut nearest_goal = tree.nearest_to_target().map_or(f64::INFINITY, |(_, d)| d);
        // The furthest guiding index of this search: the index stepping back and on again is no progress.
        let mut furthest = *guide_index;
        let mut last_growth = self.iterations;
        self.longest_stall = 0;

        // A start already within tolerance of the goal connects directly.
        if within_tolerance(tree.node(0), &problem.goal, params.goal_tolerance) {
            if let Some(g) = connect_goal(space, tree, 0, problem, cost, band) {
                return SearchEnd::Goal(g);
            }
        }
        loop {
            let stalled = self.iterations - last_progress;
            self.longest_stall = self.longest_stall.max(stalled);
            if tree.len() >= limits.nodes {
                return SearchEnd::NodeLimit;
            }
            if self.iterations - start_iterations >= limits.iterations {
                return SearchEnd::IterationLimit;
            }
            if stalled >= limits.stall {
                return SearchEnd::Stalled;
            }
            if limits.deadline.is_some_and(|d| Instant::now() >= d) {
                return SearchEnd::TimeLimit;
            }
            self.iterations += 1;
            // The guiding index steps back when the tree has not grown for `guide_patience` samples: the node
            // that moved it on may be a dead end, and the samples around the earlier point grow the tree anew.
            if self.course.is_some() && *guide_index > 0 && self.iterations - last_growth > params.guide_patience {
                *guide_index -= 1;
                last_growth = self.iterations;
            }
            let rng = &mut self.rng;

            // Unguided: a share of the samples where the map is narrow (T-RRT's default, `narrow_share`).
            let goal = rng.random::<f64>() < params.goal_bias;
            let narrow = !goal
                && self.course.is_none()
                && params.narrow_share > 0.0
                && rng.random::<f64>() < params.narrow_share;
            let narrow = if narrow {
                sampling::narrow_sample(
                    space,
                    rng,
                    bounds,
                    l,
                    sample_lo,
                    sample_hi,
                    params.aligned_spread,
                    params.guide_bend,
                    params.narrow_straight_keep,
                )
            } else {
                None
            };
            let sample = if goal {
                Sample::Goal
            } else if let Some(s) = narrow {
                s
            } else {
                let aligned = rng.random::<f64>() < params.aligned_share;
                let (region, orientation) = match self.course {
                    Some(course) => {
                        let i = *guide_index;
                        let region = Region::Disc { center: course.points[i], radius: params.guide_radius };
                        let orientation = if aligned {
                            let (yaw, ordered) = course.aligned(i, rng);
                            Orientation::Along { yaw, spread: params.aligned_spread, ordered }
                        } else {
                            Orientation::Uniform
                        };
                        (region, orientation)
                    }
                    None => {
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
                    }
                };
                sample_pair(rng, region, sample_lo, sample_hi, orientation)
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
            // Within the goal zone (the object's centre within l of the goal's) the goal sample aims at the goal's
            // own UAV distance (a load put down closed up, say: the goal is reached only within `goal_tolerance`
            // of each UAV's position); every other sample, and the goal sample farther away, at l.
            let toward_goal = matches!(sample, Sample::Goal) && {
                let (c, g) = (centre(&q_near), centre(&problem.goal));
                norm(c[0] - g[0], c[1] - g[1]) < l
            };
            let aim = if toward_goal { goal_distance } else { l };
            let mut expansion = Expansion::NoMotion;
            // The sample, then (`slide`) the sample slid onto the node's axis when the map refuses every motion
            // toward it.
            let slid = if params.slide { sampling::slide_target(&q_near, &target) } else { None };
            'targets: for target in [Some(target), slid].into_iter().flatten() {
                for d in distance_choices(aim, uav_distance(&q_near), uav_distance(&target), params.distance_step) {
                    let d = d.clamp(band.lo, band.hi);
                    let q_new = steer_body(&q_near, &target, ordered, d, params.step, params.max_turn);
                    if q_new == q_near {
                        continue;
                    }
                    let c_new = config_cost(&q_new, l, cost);
                    // Algorithm 4 refuses c_new > c_max without touching T, so testing it before the (dear)
                    // collision check changes no outcome, only the work. The later choices lie no nearer l.
                    if algorithm.uses_transition_test() && c_new > c_max {
                        expansion = Expansion::AboveCMax;
                        break 'targets;
                    }
                    // q_near is a tree node: the start and every node passed this check, so it is feasible.
                    if band.holds_motion(&q_near, &q_new) && space.motion_feasible_from_feasible(&q_near, &q_new) {
                        expansion = Expansion::Feasible(q_new, c_new);
                        break 'targets;
                    }
                    expansion = Expansion::Infeasible;
                }
            }
            let (q_new, c_new) = match expansion {
                Expansion::Feasible(q, c) => (q, c),
                Expansion::NoMotion => {
                    self.rejected_no_motion += 1;
                    continue;
                }
                Expansion::AboveCMax => {
                    self.rejected_transition += 1;
                    continue;
                }
                Expansion::Infeasible => {
                    self.rejected_infeasible += 1;
                    continue;
                }
            };
            // The goal's own deviation is the goal's demand, not the planner's choice: a step toward it within the
            // goal zone that costs no more than the goal itself passes without the transition test (which would
            // otherwise refuse the climb to a goal far from l almost always, docs/planning.md "Ends off l").
            let demanded = toward_goal && c_new <= goal_cost;
            if algorithm.uses_transition_test()
                && !demanded
                && !transition.accept(near, tree.cost(near), c_new, &mut self.rng)
            {
                self.rejected_transition += 1;
                continue;
            }
            let deviation = tree.deviation(near).max(edge_deviation(&q_near, &q_new, l));
            let new = tree.add(q_new, c_new, near, deviation, *guide_index as u32);
            last_growth = self.iterations;
            transition.added(new, near, tree.cost(near), c_new);

            if let Some(course) = self.course {
                if course.passed(*guide_index, &q_new, params) {
                    *guide_index += 1;
                    tree.mark_guide(new, *guide_index as u32);
                    if *guide_index > furthest {
                        furthest = *guide_index;
                        last_progress = self.iterations;
                    }
                }
            }
            if let Some((_, d)) = tree.nearest_to_target() {
                if d < nearest_goal {
                    nearest_goal = d;
                    last_progress = self.iterations;
                }
            }
            if within_tolerance(&q_new, &problem.goal, params.goal_tolerance) {
                if let Some(g) = connect_goal(space, tree, new, problem, cost, band) {
                    return SearchEnd::Goal(g);
                }
            }
        }
    }
}

/// Run one planner. `guide` (object-centre points from start to goal) is required by the guided planners and
/// ignored by the others. Start and goal must be feasible (the map loader checks them); an infeasible start
/// is an input error. With `time_limit` or `refine_rounds` the path found is then refined (`refine.rs`).
pub fn plan<S: ConfigSpace + ?Sized>(
    space: &S,
    problem: &Problem,
    guide: Option<&[[f64; 2]]>,
    params: &PlanParams,
) -> Result<PlanOutcome, CoreError> {
    let found = search(space, problem, guide, params, None)?;
    Ok(refine::refine(space, problem, guide, params, found))
}

/// The search of `plan` up to its path (tightened and relaxed for the T-RRT planners); a `deadline` stops it
/// early (`StopReason::TimeLimit`: a refinement's re-planning search).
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
    let course = (!guide.is_empty()).then(|| Course::new(space, problem, guide, params));
    let mut search = Search {
        space,
        problem,
        params,
        course: course.as_ref(),
        rng: Pcg64Mcg::seed_from_u64(params.seed),
        c_max,
        iterations: 0,
        rejected_infeasible: 0,
        rejected_transition: 0,
        rejected_no_motion: 0,
        longest_stall: 0,
    };
    let capacity = params.max_nodes.min(1 << 16);
    let mut tree = Tree::new(
        problem.start,
        config_cost(&problem.start, l, cost),
        capacity,
        (uav_distance(&problem.start) - l).abs(),
    );
    tree.track_target(problem.goal);
    let mut transition = TransitionTest::new(params, c_max, 1);
    let mut guide_index = 0usize;
    let first_limits =
        Limits { nodes: params.max_nodes, iterations: params.max_iterations, stall: usize::MAX, deadline };
    let end = search.grow(&mut tree, Band::whole(problem), &mut guide_index, &mut transition, first_limits);
    let first_stall = search.longest_stall;
    let mut final_temperature = transition.temperature();

    let mut best = match end {
        SearchEnd::Goal(g) => Some(tree.path_to(g)),
        _ => None,
    };
    let first_deviation = best.as_ref().map(|p| path_deviation(p, l));
    let mut rounds = 0usize;
    // The least deviation any path needs (the start's and the goal's own) and the narrowest band that failed.
    let mut floor = (uav_distance(&problem.start) - l).abs().max((uav_distance(&problem.goal) - l).abs());
    if let (Some(mut bound), true) = (first_deviation, algorithm.uses_transition_test()) {
        // Tightening (docs/planning.md): bisection on the band of UAV distances, each round a search within the
        // narrower band grown from the part of the tree that lies within it.
        let stall = ((first_stall.max(1) as f64) * params.tighten_stall).ceil() as usize;
        let mut spent = 0usize;
        while rounds < params.tighten_rounds && bound - floor > params.tighten_tolerance {
            if spent >= params.max_iterations {
                break;
            }
            rounds += 1;
            let trial = 0.5 * (floor + bound);
            let (mut round, origin) = tree.within(trial);
            let mut index = round.guide_mark_max() as usize;
            let round_c_max = c_max.min(deviation_cost(trial, cost).max(deviation_cost(-trial, cost)));
            let mut test = TransitionTest::new(params, round_c_max, round.len());
            let limits = Limits { nodes: params.max_nodes, iterations: params.max_iterations - spent, stall, deadline };
            let before = search.iterations;
            let end = search.grow(&mut round, Band::around(problem, trial), &mut index, &mut test, limits);
            spent += search.iterations - before;
            final_temperature = test.temperature();
            match end {
                SearchEnd::Goal(g) => {
                    let path = round.path_to(g);
                    bound = path_deviation(&path, l).min(trial);
                    best = Some(path);
                }
                _ => floor = trial,
            }
            tree.absorb(&round, &origin);
            guide_index = guide_index.max(index);
        }
    }

    let mut relaxed = 0;
    if let (Some(path), true) = (best.as_mut(), algorithm.uses_transition_test()) {
        relaxed = relax::relax_squeezes(space, path, l, params);
    }
    let plan_time = clock.elapsed().as_secs_f64();
    let success = best.is_some();
    let stop = match end {
        _ if success => StopReason::GoalReached,
        SearchEnd::NodeLimit => StopReason::NodeLimit,
        SearchEnd::TimeLimit => StopReason::TimeLimit,
        _ => StopReason::IterationLimit,
    };
    let path = best.unwrap_or_default();
    let path_cost = path_cost(&path, l, cost);
    Ok(PlanOutcome {
        success,
        stop,
        path,
        path_cost,
        tree_nodes: tree.nodes().to_vec(),
        tree_parents: tree.parents().to_vec(),
        guide: course.as_ref().map(|c| c.points.clone()).unwrap_or_default(),
        iterations: search.iterations,
        rejected_infeasible: search.rejected_infeasible,
        rejected_transition: search.rejected_transition,
        rejected_no_motion: search.rejected_no_motion,
        guide_index,
        final_temperature,
        c_max,
        plan_time,
        first_deviation,
        tightening_rounds: rounds,
        tightening_floor: floor,
        relaxed_moves: relaxed,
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
    band: Band,
) -> Option<usize> {
    let q = *tree.node(from);
    if q == problem.goal {
        return Some(from);
    }
    if band.holds_motion(&q, &problem.goal) && space.motion_feasible_from_feasible(&q, &problem.goal) {
        let l = problem.ideal_distance;
        let deviation = tree.deviation(from).max(edge_deviation(&q, &problem.goal, l));
        let mark = tree.guide_mark(from);
        Some(tree.add(problem.goal, config_cost(&problem.goal, l, kind), from, deviation, mark))
    } else {
        None
    }
}
