//! Anytime refinement of a found path (issue #21 item 5; docs/planning.md, "Anytime refinement").
//!
//! After the first solution the run keeps improving the path until `PlanParams::time_limit` or
//! `PlanParams::refine_rounds`, under one named objective,
//!
//! J = length + λ · ∫ c dσ   (metres; λ = `PlanParams::integrated_cost_weight`),
//!
//! length and ∫ c dσ being the path's figures of `quality::path_statistics` (σ the mean of the two UAVs'
//! travelled distances, c the plan's configuration cost, eq. 6.1 by default). The best path is kept: a
//! candidate replaces it only when its J is lower **and** its max |d − l| is no higher, so neither figure ever
//! rises.
//!
//! The method is a sequence of rounds, anchored on T-RRT* and AT-RRT (Devaurs, Siméon and Cortés, IEEE T-ASE
//! 2016): where they rewire a tree and grow a second one under the transition test, this refines the one path
//! found, alternating
//! - **local rounds** on the best path, `LOCAL_ATTEMPTS` attempts each: *body shortcuts* (two points of the
//!   path joined by a straight motion in body coordinates, centre, heading and UAV distance each linear) and
//!   *windowed relaxation* (the nodes around one, weighted by a cosine window, moved toward l in d, shifted
//!   sideways or turned, or both, by sizes log-uniform over two decades);
//! - **re-planning rounds**: the stretch of the best path that leaves a tightened distance band |d − l| ≤ e
//!   (with `SECTION_MARGIN` ideal distances of path on either side) searched again inside the band, by
//!   RRT-Path along the run's guide (the band bounds the deformation, so no transition test) with a seed of its
//!   own; e lies halfway between the largest band that last failed and the best path's max |d − l|, so a path
//!   found deforms less. The new stretch gets `POLISH_ROUNDS` local rounds and then competes with the best
//!   path. A round gaining nothing, or `LOCALS_PER_REPLAN` local rounds, call the next re-planning.
//!
//! Every new edge is cut so that each UAV moves at most `step` and the heading at most `max_turn`, and passes
//! both of the world's exact continuous checks: the straight 4-D motion (the planner's edge) and the straight
//! body motion (how the trajectories fly it; a search's edge that fails it is split on its 4-D motion, as the
//! trajectories would). Rounds are atomic: a round the time limit interrupts is undone, so the path after k
//! completed rounds is the same with or without a time limit (`refine_rounds` = k repeats a time-limited run),
//! and one seeded generator (and seeds derived from the round number for the searches) drives every choice.

use std::f64::consts::PI;
use std::time::{Duration, Instant};

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

use super::params::{Algorithm, CostKind, PlanParams};
use super::quality::{edge_length, path_statistics, segment_integrated_cost, PathStatistics};
use super::transition::{path_cost, uav_distance};
use super::{default_c_max, search, Config, ConfigSpace, PlanOutcome, Problem, StopReason};
use crate::world::body::{body_of, config_of, Body, BodyMotion};
use crate::world::segment_min_distance;

/// Attempts (shortcuts and relaxations) in one local round.
const LOCAL_ATTEMPTS: usize = 16;
/// Share of the attempts that are body shortcuts; the rest relax a window of nodes.
const SHORTCUT_SHARE: f64 = 0.5;
/// Chance that a shortcut's end snaps to the nearest node (so whole nodes disappear).
const SNAP_SHARE: f64 = 0.35;
/// Largest half-width of a relaxation window, in nodes.
const MAX_WINDOW: usize = 24;
/// Local rounds of a re-planned candidate before it competes with the best path.
const POLISH_ROUNDS: usize = 12;
/// At most this many local rounds run between two re-planning rounds (fewer when a local round gains nothing).
const LOCALS_PER_REPLAN: usize = 6;
/// A re-planning search may take this many times the first search's iterations (within
/// `REPLAN_ITERATIONS`, and at most `max_iterations`): a band too tight to pass fails within a bounded effort.
const REPLAN_ITERATION_FACTOR: usize = 4;
const REPLAN_ITERATIONS: (usize, usize) = (2_000, 20_000);
/// A re-planned stretch reaches this many ideal distances of path beyond the part that leaves the band, where
/// the pair has room to set up its turn.
const SECTION_MARGIN: f64 = 2.0;
/// An edge whose body motion the world refuses is halved at most this many times (as the trajectories do).
const MAX_SPLITS: usize = 16;
/// Bands closer than this (m) to what already failed or to the best path's deviation are not tried.
const MIN_BAND_GAP: f64 = 1e-3;

/// One point of the best-cost progress: the best path's figures when it improved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Seconds since the search began.
    pub time: f64,
    /// J = length + λ · ∫ c dσ (m).
    pub objective: f64,
    /// `PathStatistics::length` (m).
    pub length: f64,
    /// `PathStatistics::integrated_cost` (cost · m).
    pub integrated_cost: f64,
    /// `PathStatistics::max_deviation` (m).
    pub max_deviation: f64,
}

/// The refinement's objective of a path with figures `stats`: J = length + `weight` · ∫ c dσ (m). The one
/// definition (the stats' `objective`, the progress and every comparison use it).
pub fn objective(stats: &PathStatistics, weight: f64) -> f64 {
    stats.length + weight * stats.integrated_cost
}

/// One edge's share of J, summed over a stretch to screen a candidate before its (dear) motion checks.
fn edge_objective(a: &Config, b: &Config, ideal_distance: f64, kind: CostKind, weight: f64) -> f64 {
    edge_length(a, b) + weight * segment_integrated_cost(a, b, ideal_distance, kind)
}

/// `turn` reduced to (−π, π] (the short way), as `world::body::bodies_of_path` unwraps headings.
#[inline]
fn short_turn(turn: f64) -> f64 {
    turn - std::f64::consts::TAU * (turn / std::f64::consts::TAU).round()
}

/// The pair's heading at `q` (UAV 1 toward UAV 2).
#[inline]
fn heading(q: &Config) -> f64 {
    (q[3] - q[1]).atan2(q[2] - q[0])
}

/// The turn from `a`'s heading to `b`'s, the short way.
#[inline]
fn turn_between(a: &Config, b: &Config) -> f64 {
    short_turn(heading(b) - heading(a))
}

#[inline]
fn lerp_body(a: &Body, b: &Body, t: f64) -> Body {
    std::array::from_fn(|i| a[i] + (b[i] - a[i]) * t)
}

/// The straight motion a → b in body coordinates, the heading turning the short way.
pub fn straight_body_motion(a: &Config, b: &Config) -> BodyMotion {
    let (ba, mut bb) = (body_of(a), body_of(b));
    bb[2] = ba[2] + short_turn(bb[2] - ba[2]);
    BodyMotion::straight(&ba, &bb)
}

/// The configuration a fraction `t` of the way along the straight body motion a → b (the short way).
fn body_point(a: &Config, b: &Config, t: f64) -> Config {
    let (ba, mut bb) = (body_of(a), body_of(b));
    bb[2] = ba[2] + short_turn(bb[2] - ba[2]);
    config_of(&lerp_body(&ba, &bb, t))
}

/// A point of a path: node `edge` itself (`fraction` 0) or a point of the edge from it to the next node.
#[derive(Debug, Clone, Copy)]
struct PathPoint {
    edge: usize,
    fraction: f64,
}

/// The best path and its figures.
#[derive(Debug, Clone)]
struct Scored {
    path: Vec<Config>,
    stats: PathStatistics,
    objective: f64,
}

impl Scored {
    fn progress(&self, time: f64) -> Progress {
        Progress {
            time,
            objective: self.objective,
            length: self.stats.length,
            integrated_cost: self.stats.integrated_cost,
            max_deviation: self.stats.max_deviation,
        }
    }

    /// Does `other` replace this path: lower J, and no larger max |d − l|.
    fn beaten_by(&self, other: &Scored) -> bool {
        other.objective < self.objective && other.stats.max_deviation <= self.stats.max_deviation
    }
}

/// The space of a re-planning search: `space` with the UAV distance held within [lo, hi].
struct Banded<'a, S: ?Sized> {
    space: &'a S,
    lo: f64,
    hi: f64,
}

impl<S: ?Sized> Banded<'_, S> {
    #[inline]
    fn within(&self, d: f64) -> bool {
        d >= self.lo && d <= self.hi
    }

    /// The straight 4-D motion a → b keeps d in the band: d is convex along it, its largest value at an end,
    /// its smallest `segment_min_distance`.
    #[inline]
    fn motion_within(&self, a: &Config, b: &Config) -> bool {
        self.within(uav_distance(a)) && self.within(uav_distance(b)) && segment_min_distance(a, b) >= self.lo
    }
}

impl<S: ConfigSpace + ?Sized> ConfigSpace for Banded<'_, S> {
    fn config_feasible(&self, q: &Config) -> bool {
        self.within(uav_distance(q)) && self.space.config_feasible(q)
    }
    fn motion_feasible(&self, a: &Config, b: &Config) -> bool {
        self.motion_within(a, b) && self.space.motion_feasible(a, b)
    }
    fn motion_feasible_from_feasible(&self, a: &Config, b: &Config) -> bool {
        self.motion_within(a, b) && self.space.motion_feasible_from_feasible(a, b)
    }
    fn body_motion_feasible(&self, a: &Config, b: &Config) -> bool {
        // d is linear along a body motion: its ends bound it.
        self.within(uav_distance(a)) && self.within(uav_distance(b)) && self.space.body_motion_feasible(a, b)
    }
    fn bounds(&self) -> [f64; 4] {
        self.space.bounds()
    }
    fn room_to_spin(&self, centre: [f64; 2], d: f64) -> bool {
        self.space.room_to_spin(centre, d)
    }
    fn pair_clearance(&self, q: &Config) -> Option<f64> {
        self.space.pair_clearance(q)
    }
}

/// SplitMix64's finaliser: well-spread seeds of sub-searches from the run's seed and a round number.
fn mix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A size log-uniform over two decades, [0.01, 1].
fn log_uniform(rng: &mut Pcg64Mcg) -> f64 {
    10f64.powf(-2.0 * rng.random::<f64>())
}

/// The time limit struck in the middle of a round.
struct TimeUp;

/// What the next round does, and the band of re-planning.
#[derive(Debug)]
struct Schedule {
    /// The deviation no path can go below: the start's and the goal's own.
    floor: f64,
    /// The largest band a re-planning search failed in since the last reset (starts at `floor`).
    failed: f64,
    locals_since_replan: usize,
    last_local_gained: bool,
}

impl Schedule {
    fn replan_next(&self, best_deviation: f64) -> bool {
        best_deviation - self.failed.max(self.floor) > 2.0 * MIN_BAND_GAP
            && (self.locals_since_replan >= LOCALS_PER_REPLAN
                || (self.locals_since_replan > 0 && !self.last_local_gained))
    }

    /// The band of the next re-planning: halfway between what failed and what the best path needs.
    fn band(&self, best_deviation: f64) -> f64 {
        0.5 * (self.failed.max(self.floor) + best_deviation)
    }

    fn replanned(&mut self, band: f64, found: bool, best_deviation: f64) {
        self.locals_since_replan = 0;
        if !found {
            self.failed = self.failed.max(band);
        }
        // Bisected down to nothing: a failure may have been the seed's, not the band's; start again.
        if best_deviation - self.failed < 10.0 * MIN_BAND_GAP {
            self.failed = self.floor;
        }
    }

    fn local_done(&mut self, gained: bool) {
        self.locals_since_replan += 1;
        self.last_local_gained = gained;
    }
}

struct Refiner<'a, S: ConfigSpace + ?Sized> {
    space: &'a S,
    problem: &'a Problem,
    guide: Option<&'a [[f64; 2]]>,
    params: &'a PlanParams,
    /// The first search's iterations, which scale a re-planning search's budget.
    first_iterations: usize,
    rng: Pcg64Mcg,
    deadline: Option<Instant>,
}

impl<S: ConfigSpace + ?Sized> Refiner<'_, S> {
    fn time_up(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    fn score(&self, path: Vec<Config>) -> Option<Scored> {
        let (l, kind) = (self.problem.ideal_distance, self.params.cost);
        // Zero up to rounding as 0, as every reported figure (`planning::quality`): the progress's last point is the
        // plan's own figures.
        let stats = path_statistics(&path, l, kind).ok()?.without_rounding(&path, l, kind);
        let objective = objective(&stats, self.params.integrated_cost_weight);
        objective.is_finite().then_some(Scored { path, stats, objective })
    }

    fn stretch_objective(&self, stretch: &[Config]) -> f64 {
        let (l, kind, weight) = (self.problem.ideal_distance, self.params.cost, self.params.integrated_cost_weight);
        stretch.windows(2).map(|w| edge_objective(&w[0], &w[1], l, kind, weight)).sum()
    }

    /// Every edge of `stretch` (its first node a feasible node of the path) passes both exact checks; each
    /// later node is checked as the end of the edge before it.
    fn stretch_feasible(&self, stretch: &[Config]) -> bool {
        // The nodes first: one configuration check each refuses most candidates before any motion check.
        stretch[1..].iter().all(|q| self.space.config_feasible(q))
            && stretch.windows(2).all(|w| {
                self.space.motion_feasible_from_feasible(&w[0], &w[1]) && self.space.body_motion_feasible(&w[0], &w[1])
            })
    }

    /// The straight body motion from `a` to `b`, the heading turning by `turn` (not necessarily the short way:
    /// a shortcut turns as the path it replaces did), cut into pieces on which each UAV moves at most `step`
    /// and the heading at most `max_turn`; pushes the points after `a`, the last exactly `b`. A UAV at
    /// c ∓ (d/2)·u(θ) moves at most |Δc| + |Δd|/2 + (d_max/2)·|Δθ| along the whole motion.
    fn densify(&self, a: &Config, b: &Config, turn: f64, out: &mut Vec<Config>) {
        let (ba, mut bb) = (body_of(a), body_of(b));
        bb[2] = ba[2] + turn;
        let reach =
            (bb[0] - ba[0]).hypot(bb[1] - ba[1]) + 0.5 * (bb[3] - ba[3]).abs() + 0.5 * ba[3].max(bb[3]) * turn.abs();
        let pieces = (reach / self.params.step).max(turn.abs() / self.params.max_turn).ceil().clamp(1.0, 1e5) as usize;
        for k in 1..pieces {
            out.push(config_of(&lerp_body(&ba, &bb, k as f64 / pieces as f64)));
        }
        out.push(*b);
    }

    /// A uniformly drawn point of the path by arc length (`cumulative`: the arc length at each node), snapped
    /// to the nearer node with probability `SNAP_SHARE`.
    fn draw_point(&mut self, cumulative: &[f64]) -> PathPoint {
        let total = *cumulative.last().expect("a path has nodes");
        let s = self.rng.random::<f64>() * total;
        let edge = (cumulative.partition_point(|&c| c <= s).max(1) - 1).min(cumulative.len() - 2);
        let span = cumulative[edge + 1] - cumulative[edge];
        let fraction = if span > 0.0 { ((s - cumulative[edge]) / span).clamp(0.0, 1.0) } else { 0.0 };
        if self.rng.random::<f64>() < SNAP_SHARE || fraction >= 1.0 {
            return if fraction < 0.5 {
                PathPoint { edge, fraction: 0.0 }
            } else {
                PathPoint { edge: edge + 1, fraction: 0.0 }
            };
        }
        PathPoint { edge, fraction }
    }

    fn point(path: &[Config], p: PathPoint) -> Config {
        if p.fraction == 0.0 {
            path[p.edge]
        } else {
            body_point(&path[p.edge], &path[p.edge + 1], p.fraction)
        }
    }

    /// A body shortcut between two drawn points of `path`, or None when it would not lower J or is infeasible.
    fn shortcut(&mut self, path: &[Config]) -> Option<Vec<Config>> {
        let n = path.len();
        if n < 3 {
            return None;
        }
        let mut cumulative = Vec::with_capacity(n);
        cumulative.push(0.0);
        for w in path.windows(2) {
            cumulative.push(cumulative.last().unwrap() + edge_length(&w[0], &w[1]));
        }
        let total = *cumulative.last().unwrap();
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        let (a, b) = (self.draw_point(&cumulative), self.draw_point(&cumulative));
        let (p1, p2) = if (a.edge, a.fraction) <= (b.edge, b.fraction) { (a, b) } else { (b, a) };
        if p2.edge <= p1.edge {
            return None; // within one edge: nothing to cut
        }
        let (q1, q2) = (Self::point(path, p1), Self::point(path, p2));
        // The turn the path makes from q1 to q2, which the shortcut makes too.
        let mut turn = turn_between(&q1, &path[p1.edge + 1]);
        for k in p1.edge + 1..p2.edge {
            turn += turn_between(&path[k], &path[k + 1]);
        }
        turn += turn_between(&path[p2.edge], &q2);

        let mut new: Vec<Config> = path[..=p1.edge].to_vec();
        if p1.fraction > 0.0 {
            self.densify(&path[p1.edge], &q1, turn_between(&path[p1.edge], &q1), &mut new);
        }
        self.densify(&q1, &q2, turn, &mut new);
        let end = if p2.fraction > 0.0 {
            self.densify(&q2, &path[p2.edge + 1], turn_between(&q2, &path[p2.edge + 1]), &mut new);
            p2.edge + 1
        } else {
            p2.edge
        };
        self.splice(path, new, p1.edge, end)
    }

    /// `new` is `path[..=start]` followed by a replacement of `path[start..=end]` (ending on `path[end]`):
    /// completed with the rest of `path` if the replacement lowers J and passes the checks.
    fn splice(&self, path: &[Config], mut new: Vec<Config>, start: usize, end: usize) -> Option<Vec<Config>> {
        if self.stretch_objective(&new[start..]) >= self.stretch_objective(&path[start..=end]) {
            return None;
        }
        if !self.stretch_feasible(&new[start..]) {
            return None;
        }
        new.extend_from_slice(&path[end + 1..]);
        Some(new)
    }

    /// A window of nodes around one, moved smoothly (a cosine window): relaxed toward l in d, shifted and
    /// turned, or both.
    fn relax(&mut self, path: &[Config], max_deviation: f64) -> Option<Vec<Config>> {
        let n = path.len();
        if n < 3 {
            return None;
        }
        let l = self.problem.ideal_distance;
        let deviation = |q: &Config| (uav_distance(q) - l).abs();
        // A third of the windows centre on the most deformed node, a third on one of the nodes deformed by at
        // least half as much: where J and max |d − l| can fall.
        let pick = self.rng.random::<f64>();
        let centre = if max_deviation > 0.0 && pick < 1.0 / 3.0 {
            (1..n - 1).max_by(|&i, &j| deviation(&path[i]).total_cmp(&deviation(&path[j]))).unwrap_or(1)
        } else if max_deviation > 0.0 && pick < 2.0 / 3.0 {
            let deformed: Vec<usize> = (1..n - 1).filter(|&i| deviation(&path[i]) >= 0.5 * max_deviation).collect();
            if deformed.is_empty() {
                1 + self.rng.random_range(0..n - 2)
            } else {
                deformed[self.rng.random_range(0..deformed.len())]
            }
        } else {
            1 + self.rng.random_range(0..n - 2)
        };
        let half = 1 + self.rng.random_range(0..MAX_WINDOW);
        let (lo, hi) = (centre.saturating_sub(half).max(1), (centre + half).min(n - 2));
        // Sizes log-uniform over two decades: near contact only small moves pass, in the open large ones gain.
        let mode = self.rng.random::<f64>();
        let toward_l = if mode < 0.7 { log_uniform(&mut self.rng) } else { 0.0 };
        let (shift, turn) = if mode >= 0.4 {
            let r = 0.5 * self.params.step * log_uniform(&mut self.rng);
            let t = self.params.max_turn * log_uniform(&mut self.rng);
            let a = 2.0 * PI * self.rng.random::<f64>();
            let sign = if self.rng.random::<f64>() < 0.5 { -1.0 } else { 1.0 };
            ([r * a.cos(), r * a.sin()], sign * t)
        } else {
            ([0.0, 0.0], 0.0)
        };
        let mut new: Vec<Config> = path[..lo].to_vec();
        let mut previous = path[lo - 1];
        for (m, q) in path.iter().enumerate().take(hi + 1).skip(lo) {
            let w = 0.5 * (1.0 + (PI * (m as f64 - centre as f64) / (half as f64 + 1.0)).cos());
            let mut b = body_of(q);
            b[0] += w * shift[0];
            b[1] += w * shift[1];
            b[2] += w * turn;
            b[3] += w * toward_l * (l - b[3]);
            let moved = config_of(&b);
            self.densify(&previous, &moved, turn_between(&previous, &moved), &mut new);
            previous = moved;
        }
        self.densify(&previous, &path[hi + 1], turn_between(&previous, &path[hi + 1]), &mut new);
        self.splice(path, new, lo - 1, hi + 1)
    }

    /// One local round on `best`: `LOCAL_ATTEMPTS` attempts, each kept when it beats the path. Undone when the
    /// time runs out in the middle.
    fn local_round(&mut self, best: &mut Scored) -> Result<bool, TimeUp> {
        let before = best.clone();
        let mut gained = false;
        for _ in 0..LOCAL_ATTEMPTS {
            if self.time_up() {
                *best = before;
                return Err(TimeUp);
            }
            let candidate = if self.rng.random::<f64>() < SHORTCUT_SHARE {
                self.shortcut(&best.path)
            } else {
                self.relax(&best.path, best.stats.max_deviation)
            };
            if let Some(scored) = candidate.and_then(|p| self.score(p)) {
                if best.beaten_by(&scored) {
                    *best = scored;
                    gained = true;
                }
            }
        }
        Ok(gained)
    }

    /// `stretch` with every edge whose straight body motion the world refuses halved on its straight 4-D motion
    /// (feasible: a search's edge) until each part passes, at most `MAX_SPLITS` times, as the trajectories would
    /// split it (docs/trajectories.md); None when an edge still fails.
    fn flyable(&self, stretch: &[Config]) -> Option<Vec<Config>> {
        let mut out = vec![stretch[0]];
        for w in stretch.windows(2) {
            self.split_until_flown(&w[0], &w[1], 0, &mut out)?;
        }
        Some(out)
    }

    fn split_until_flown(&self, a: &Config, b: &Config, depth: usize, out: &mut Vec<Config>) -> Option<()> {
        if self.space.body_motion_feasible(a, b) {
            out.push(*b);
            return Some(());
        }
        if depth >= MAX_SPLITS {
            return None;
        }
        let middle: Config = std::array::from_fn(|i| 0.5 * (a[i] + b[i]));
        self.split_until_flown(a, &middle, depth + 1, out)?;
        self.split_until_flown(&middle, b, depth + 1, out)
    }

    /// One re-planning round in the band |d − l| ≤ `band`: the stretch of `best` that leaves the band, with
    /// `SECTION_MARGIN` ideal distances of path before and after it, searched again by RRT-Path inside the band
    /// (along the run's guide between the stretch's ends; along the path's own object centres for the
    /// unguided planners); the new stretch is polished by local rounds and kept when the whole path then beats
    /// `best`. Ok(None): no path in the band; Ok(Some(gained)) otherwise.
    fn replan_round(&mut self, best: &mut Scored, round: usize, band: f64) -> Result<Option<bool>, TimeUp> {
        let (p, l) = (self.params, self.problem.ideal_distance);
        let path = &best.path;
        let outside = |q: &Config| (uav_distance(q) - l).abs() > band;
        let (Some(first), Some(last)) = (path.iter().position(outside), path.iter().rposition(outside)) else {
            return Ok(None);
        };
        let margin = SECTION_MARGIN * l;
        let (mut start, mut walked) = (first, 0.0);
        while start > 0 && (walked < margin || outside(&path[start])) {
            walked += edge_length(&path[start - 1], &path[start]);
            start -= 1;
        }
        let (mut end, mut walked) = (last, 0.0);
        while end + 1 < path.len() && (walked < margin || outside(&path[end])) {
            walked += edge_length(&path[end], &path[end + 1]);
            end += 1;
        }
        if outside(&path[start]) || outside(&path[end]) {
            return Ok(None); // the start's or the goal's own deviation: no band below it
        }
        let lo = (l - band).max(self.problem.min_distance);
        let hi = (l + band).min(self.problem.max_distance);
        let sub_problem =
            Problem { start: path[start], goal: path[end], min_distance: lo, max_distance: hi, ..*self.problem };
        let centre = |q: &Config| [0.5 * (q[0] + q[2]), 0.5 * (q[1] + q[3])];
        let guide: Vec<[f64; 2]> = match self.guide.filter(|g| g.len() >= 2) {
            // The run's own guide between the points nearest the stretch's ends.
            Some(g) => {
                let nearest = |c: [f64; 2]| {
                    (0..g.len())
                        .min_by(|&i, &j| {
                            let di = (g[i][0] - c[0]).hypot(g[i][1] - c[1]);
                            let dj = (g[j][0] - c[0]).hypot(g[j][1] - c[1]);
                            di.total_cmp(&dj)
                        })
                        .unwrap()
                };
                let (a, b) = (centre(&path[start]), centre(&path[end]));
                let (i, j) = (nearest(a), nearest(b));
                let mut out = vec![a];
                if i < j {
                    out.extend_from_slice(&g[i..=j]);
                }
                out.push(b);
                out
            }
            None => path[start..=end].iter().map(centre).collect(),
        };
        let budget = (REPLAN_ITERATION_FACTOR * self.first_iterations).clamp(REPLAN_ITERATIONS.0, REPLAN_ITERATIONS.1);
        let band_c_max = default_c_max(&sub_problem, p.cost);
        let rrt_path = PlanParams::for_algorithm(Algorithm::RrtPath);
        // Inside the band the band bounds the deformation: no transition test, which would only refuse the
        // squeezes the band allows (T-RRT-Path found 0 of 10 paths where RRT-Path found 6 to 10,
        // docs/planning.md), and sampling around the best path's centres, whatever the first planner.
        let sub_params = PlanParams {
            seed: mix(p.seed ^ mix(round as u64 + 1)),
            max_iterations: budget.min(p.max_iterations),
            c_max: Some(p.c_max.map_or(band_c_max, |c| c.min(band_c_max))),
            time_limit: None,
            refine_rounds: 0,
            ..PlanParams { algorithm: Algorithm::RrtPath, goal_bias: rrt_path.goal_bias, ..p.clone() }
        };
        let banded = Banded { space: self.space, lo, hi };
        let Ok(found) = search(&banded, &sub_problem, Some(&guide), &sub_params, self.deadline) else {
            return Ok(None);
        };
        if found.stop == StopReason::TimeLimit {
            return Err(TimeUp);
        }
        if !found.success {
            return Ok(None);
        }
        let Some(section) = self.flyable(&found.path) else {
            return Ok(None);
        };
        let mut joined = path[..start].to_vec();
        joined.extend_from_slice(&section);
        joined.extend_from_slice(&path[end + 1..]);
        let Some(mut candidate) = self.score(joined) else {
            return Ok(None);
        };
        for _ in 0..POLISH_ROUNDS {
            self.local_round(&mut candidate)?;
        }
        if best.beaten_by(&candidate) {
            *best = candidate;
            return Ok(Some(true));
        }
        Ok(Some(false))
    }
}

/// The refinement of `plan`: `first` (the first search's outcome) with its path refined, `refine_rounds`,
/// `plan_time` and `progress` filled in. Without a path, or without refinement asked for, the path stays; the
/// progress then holds the first solution alone.
pub fn refine<S: ConfigSpace + ?Sized>(
    space: &S,
    problem: &Problem,
    guide: Option<&[[f64; 2]]>,
    params: &PlanParams,
    mut first: PlanOutcome,
) -> PlanOutcome {
    if !first.success {
        return first;
    }
    let clock = Instant::now();
    let mut refiner = Refiner {
        space,
        problem,
        guide,
        params,
        first_iterations: first.iterations,
        rng: Pcg64Mcg::seed_from_u64(mix(params.seed ^ 0x005E_ED0F_AE11_7153)),
        deadline: None,
    };
    let first_time = first.plan_time;
    if !params.refines() {
        if let Some(best) = refiner.score(first.path.clone()) {
            first.progress.push(best.progress(first_time));
        }
        return first;
    }
    // The first path as the trajectories fly it: an edge whose body motion is refused is split (rarely needed:
    // the two motions of a search's edge differ by millimetres); kept as it is if that fails.
    let flown = refiner.flyable(&first.path).unwrap_or_else(|| first.path.clone());
    let Some(mut best) = refiner.score(flown) else {
        return first;
    };
    first.progress.push(best.progress(first_time));
    {
        refiner.deadline = params.time_limit.map(|t| clock + Duration::from_secs_f64((t - first_time).max(0.0)));
        let l = problem.ideal_distance;
        let floor = (uav_distance(&problem.start) - l).abs().max((uav_distance(&problem.goal) - l).abs());
        let mut schedule = Schedule { floor, failed: floor, locals_since_replan: 0, last_local_gained: true };
        let max_rounds = if params.refine_rounds > 0 { params.refine_rounds } else { usize::MAX };
        let mut rounds = 0;
        while rounds < max_rounds && !refiner.time_up() {
            let deviation = best.stats.max_deviation;
            let gained = if schedule.replan_next(deviation) {
                let band = schedule.band(deviation);
                match refiner.replan_round(&mut best, rounds, band) {
                    Ok(found) => {
                        schedule.replanned(band, found.is_some(), best.stats.max_deviation);
                        found == Some(true)
                    }
                    Err(TimeUp) => break,
                }
            } else {
                match refiner.local_round(&mut best) {
                    Ok(gained) => {
                        schedule.local_done(gained);
                        gained
                    }
                    Err(TimeUp) => break,
                }
            };
            rounds += 1;
            if gained {
                first.progress.push(best.progress(first_time + clock.elapsed().as_secs_f64()));
            }
        }
        first.refine_rounds = rounds;
        first.path_cost = path_cost(&best.path, l, params.cost);
        first.plan_time = first_time + clock.elapsed().as_secs_f64();
        first.path = best.path;
    }
    first
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::guide::{guiding_path, GuideOptions};
    use crate::planning::{plan, Algorithm};
    use crate::world::{Formation, World, WorldSpec};

    fn pair(cx: f64, cy: f64, yaw_deg: f64, d: f64) -> Config {
        let (s, c) = yaw_deg.to_radians().sin_cos();
        [cx - 0.5 * d * c, cy - 0.5 * d * s, cx + 0.5 * d * c, cy + 0.5 * d * s]
    }

    /// tests/data/forced-corner.yaml: a 1.7 m corridor turning by 140° between two 8 m rooms, for issue #21's
    /// formation (l 3.0 m in 2.0–3.4 m, UAV radius 0.35 m, object 0.2 m). RRT-Path's first paths close up to
    /// turn; a path at l exists (one end into the corner's tip), which T-RRT-Path often finds.
    fn corner() -> (World, Problem, Vec<[f64; 2]>) {
        let border = vec![
            [0.0, 0.0],
            [8.0, 0.0],
            [8.0, 3.15],
            [22.3354, 3.15],
            [13.6520, 10.4362],
            [15.6768, 12.8493],
            [9.5484, 17.9916],
            [4.4061, 11.8632],
            [10.5344, 6.7209],
            [12.5592, 9.1340],
            [17.6646, 4.85],
            [8.0, 4.85],
            [8.0, 8.0],
            [0.0, 8.0],
        ];
        let formation = Formation {
            ideal_distance: 3.0,
            min_distance: 2.0,
            max_distance: 3.4,
            uav_radius: 0.35,
            object_width: 0.2,
        };
        let world = World::new(WorldSpec { border, obstacles: vec![], formation }).unwrap();
        let problem = Problem::on_world(&world, pair(4.0, 4.0, 0.0, 3.0), pair(10.0414, 12.3562, 140.0, 3.0));
        // The guide the planners get from `dualcarry.plan`, with the default method and resolution.
        let defaults = PlanParams::default();
        let options = GuideOptions { method: defaults.guide, resolution: defaults.guide_resolution };
        let found = guiding_path(&world, [4.0, 4.0], [10.0414, 12.3562], &options).unwrap();
        (world, problem, found.path.expect("the corridor has a guide").points)
    }

    fn refined(world: &World, problem: &Problem, guide: &[[f64; 2]], params: &PlanParams) -> PlanOutcome {
        plan(world, problem, Some(guide), params).unwrap()
    }

    /// The refined path checked independently of the refinement: exact ends, every edge feasible as a straight
    /// 4-D motion and as a straight body motion, one step per UAV; the progress falling in J, never rising in
    /// max |d − l|, its last point the path's own figures.
    fn check(world: &World, problem: &Problem, params: &PlanParams, out: &PlanOutcome) {
        assert!(out.success);
        assert_eq!(out.path[0], problem.start);
        assert_eq!(*out.path.last().unwrap(), problem.goal);
        for w in out.path.windows(2) {
            assert!(world.motion_feasible(&w[0], &w[1]));
            assert!(world.body_motion_feasible(&straight_body_motion(&w[0], &w[1])));
            let moved = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]).max((w[1][2] - w[0][2]).hypot(w[1][3] - w[0][3]));
            assert!(moved <= params.step.max(params.goal_tolerance) + 1e-9, "a UAV moved {moved}");
        }
        for w in out.progress.windows(2) {
            assert!(w[1].objective < w[0].objective && w[1].max_deviation <= w[0].max_deviation, "{w:?}");
            assert!(w[1].time >= w[0].time);
        }
        // The progress reports figures zero up to rounding, as every reported figure.
        let stats = path_statistics(&out.path, problem.ideal_distance, params.cost).unwrap().without_rounding(
            &out.path,
            problem.ideal_distance,
            params.cost,
        );
        let last = out.progress.last().unwrap();
        assert_eq!(
            (last.length, last.integrated_cost, last.max_deviation),
            (stats.length, stats.integrated_cost, stats.max_deviation)
        );
        assert_eq!(last.objective, objective(&stats, params.integrated_cost_weight));
        assert_eq!(out.path_cost, path_cost(&out.path, problem.ideal_distance, params.cost));
    }

    #[test]
    fn refinement_lowers_the_forced_deformation_and_keeps_every_edge_exact() {
        let (world, problem, guide) = corner();
        for algorithm in [Algorithm::TrrtPath, Algorithm::RrtPath] {
            for seed in 1..=3 {
                let params = PlanParams { seed, refine_rounds: 24, ..PlanParams::for_algorithm(algorithm) };
                let out = refined(&world, &problem, &guide, &params);
                check(&world, &problem, &params, &out);
                assert_eq!(out.refine_rounds, 24);
                let (first, last) = (out.progress[0], *out.progress.last().unwrap());
                // T-RRT-Path's path comes tightened (it may pass this corner at l already): cost and length fall,
                // the deformation never rises; RRT-Path's first path deforms, and the refinement lowers that too.
                assert!(last.max_deviation <= first.max_deviation, "{algorithm:?} seed {seed}: {first:?} {last:?}");
                if algorithm == Algorithm::RrtPath {
                    assert!(last.max_deviation < first.max_deviation, "seed {seed}: {first:?} {last:?}");
                }
                // (A first path relaxed to a cost of a few 1e-6, a micron of length under J, may end a little
                // dearer still, for metres of length.)
                let cost_fell = last.integrated_cost < first.integrated_cost.max(1e-4);
                assert!(cost_fell && last.length < first.length, "{algorithm:?} seed {seed}: {first:?} {last:?}");
                assert!(last.objective < first.objective);
                // The first search's own figures are those of the unrefined run.
                let unrefined = refined(&world, &problem, &guide, &PlanParams { refine_rounds: 0, ..params.clone() });
                // The same path (the refined run's first point scores it as flown, an edge the body motion
                // refuses split in two: the same motion, its integral summed over one more piece).
                let (alone, close) = (unrefined.progress[0], |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(1.0));
                assert_eq!(unrefined.progress.len(), 1);
                assert_eq!((alone.time, alone.max_deviation), (unrefined.plan_time, first.max_deviation));
                assert!(close(alone.objective, first.objective) && close(alone.integrated_cost, first.integrated_cost));
                assert!(close(alone.length, first.length), "{alone:?} {first:?}");
                assert_eq!((unrefined.iterations, unrefined.refine_rounds), (out.iterations, 0));
            }
        }
    }

    #[test]
    fn the_round_count_repeats_a_time_limited_run() {
        let (world, problem, guide) = corner();
        let timed = PlanParams { seed: 11, time_limit: Some(0.3), ..PlanParams::for_algorithm(Algorithm::RrtPath) };
        let started = Instant::now();
        let a = refined(&world, &problem, &guide, &timed);
        let wall = started.elapsed().as_secs_f64();
        check(&world, &problem, &timed, &a);
        // The search runs to its own end (a time limit never costs the path): a slow first path ends later.
        let end = 0.3f64.max(a.progress[0].time) + 0.2;
        assert!(a.refine_rounds >= 1 && a.plan_time >= 0.3 && wall < end, "{} {wall}", a.plan_time);
        let counted = PlanParams { time_limit: None, refine_rounds: a.refine_rounds, ..timed.clone() };
        let b = refined(&world, &problem, &guide, &counted);
        assert_eq!(a.path, b.path);
        assert_eq!(a.refine_rounds, b.refine_rounds);
        let objectives = |o: &PlanOutcome| o.progress.iter().map(|p| p.objective).collect::<Vec<_>>();
        assert_eq!(objectives(&a), objectives(&b));
    }

    #[test]
    fn a_band_holds_the_uav_distance_along_the_whole_motion() {
        let (world, _, _) = corner();
        let banded = Banded { space: &world, lo: 2.8, hi: 3.2 };
        assert!(banded.config_feasible(&pair(4.0, 4.0, 0.0, 3.0)));
        assert!(!banded.config_feasible(&pair(4.0, 4.0, 0.0, 2.7)) && world.config_feasible(&pair(4.0, 4.0, 0.0, 2.7)));
        // Turning by 60° in place as a straight 4-D motion brings the UAVs to 3·cos 30° = 2.6 m half way: the
        // world allows it, the band does not; the body motion keeps d = 3 and stays in the band.
        let (a, b) = (pair(4.0, 4.0, -30.0, 3.0), pair(4.0, 4.0, 30.0, 3.0));
        assert!(world.motion_feasible(&a, &b) && !banded.motion_feasible(&a, &b));
        assert!(!banded.motion_feasible_from_feasible(&a, &b));
        assert!(banded.body_motion_feasible(&a, &b));
        assert!(!banded.body_motion_feasible(&a, &pair(4.0, 4.0, 30.0, 3.3)));
    }

    #[test]
    fn densified_motions_move_each_uav_one_step_and_turn_by_max_turn() {
        let (world, problem, _) = corner();
        let params = PlanParams::default();
        let refiner = Refiner {
            space: &world,
            problem: &problem,
            guide: None,
            params: &params,
            first_iterations: 0,
            rng: Pcg64Mcg::seed_from_u64(1),
            deadline: None,
        };
        let mut rng = Pcg64Mcg::seed_from_u64(3);
        for _ in 0..500 {
            let a = pair(
                20.0 * rng.random::<f64>(),
                20.0 * rng.random::<f64>(),
                360.0 * rng.random::<f64>(),
                2.0 + 1.4 * rng.random::<f64>(),
            );
            let b = pair(
                20.0 * rng.random::<f64>(),
                20.0 * rng.random::<f64>(),
                360.0 * rng.random::<f64>(),
                2.0 + 1.4 * rng.random::<f64>(),
            );
            let turn = turn_between(&a, &b) + if rng.random::<f64>() < 0.3 { 2.0 * PI } else { 0.0 };
            let mut pieces = vec![a];
            refiner.densify(&a, &b, turn, &mut pieces);
            assert_eq!(*pieces.last().unwrap(), b);
            let mut turned = 0.0;
            for w in pieces.windows(2) {
                let moved =
                    (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]).max((w[1][2] - w[0][2]).hypot(w[1][3] - w[0][3]));
                assert!(moved <= params.step + 1e-9, "{moved}");
                let t = turn_between(&w[0], &w[1]);
                assert!(t.abs() <= params.max_turn + 1e-9);
                turned += t;
            }
            assert!((turned - turn).abs() < 1e-9, "{turned} {turn}");
        }
    }

    #[test]
    fn bad_refinement_parameters_name_the_field() {
        for (p, name) in [
            (PlanParams { time_limit: Some(f64::NAN), ..PlanParams::default() }, "time_limit"),
            (PlanParams { time_limit: Some(-1.0), ..PlanParams::default() }, "time_limit"),
            (PlanParams { time_limit: Some(f64::INFINITY), ..PlanParams::default() }, "time_limit"),
            (PlanParams { integrated_cost_weight: -1.0, ..PlanParams::default() }, "integrated_cost_weight"),
            (PlanParams { integrated_cost_weight: f64::NAN, ..PlanParams::default() }, "integrated_cost_weight"),
        ] {
            let (world, problem, guide) = corner();
            let err = plan(&world, &problem, Some(&guide), &p).unwrap_err().to_string();
            assert!(err.contains(name), "{err}");
        }
    }
}
