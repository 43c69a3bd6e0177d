//! The pair's path as one curve in body coordinates (`BodyCurve`): the one owner of the path the trajectories
//! fly (issue #22 item 4). A curve is a chain of quadratic Bézier pieces in `(cx, cy, θ, d)` (`BodyMotion`):
//! straight body motions between the path's nodes and, once blended, a corner blend at each node where the path
//! turns. It holds each piece's span of the path parameter (the longer UAV path along a straight piece, `2ℓ` for
//! a blend of leg ℓ), where the pair must stop, and the exact start and goal configurations.
//!
//! - [`BodyCurve::of_path`] flies each segment of a path of configurations as its straight body motion, checked
//!   by the world; a segment whose body motion is refused although its straight motion in `(x1, y1, x2, y2)` is
//!   feasible (the two differ by the chord of the turn) is halved on that straight motion until every part
//!   passes, so the deviation never exceeds the segment's.
//! - [`BodyCurve::blended`] replaces every corner by a quadratic Bézier in body coordinates, its size chosen per
//!   corner so that the world's exact body-motion check and the deviation bound pass (docs/trajectories.md,
//!   "Corner blending").
//! - Measures: both UAVs' lengths along the curve (16-point Gauss–Legendre per piece), the exact UAV-distance
//!   range, the smallest pair distance to the obstacles along it ([`World::min_pair_distance`]); the cost
//!   integral is `planning::quality`'s (the cost kind is the planner's concept).
//!
//! The quadratures and sums keep the order of the numpy code they replaced (sequential sums over the 16 nodes,
//! numpy's pairwise sum over contiguous rows, [`pairwise_sum`]), so the trajectories exported before and after
//! the move agree to the bit.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashSet};

use super::body::{bodies_of_path, Body, BodyMotion};
use super::{BezierMotion, Config, World};
use crate::CoreError;

/// 16-point Gauss–Legendre nodes on [0, 1] and their weights (summing to 1): numpy's `leggauss(16)` mapped by
/// `(x + 1)/2`, weights halved, written as those doubles.
pub const GL16_X: [f64; 16] = [
    0.005299532504175031,
    0.0277124884633837,
    0.06718439880608412,
    0.1222977958224985,
    0.19106187779867811,
    0.2709916111713863,
    0.35919822461037054,
    0.4524937450811813,
    0.5475062549188188,
    0.6408017753896295,
    0.7290083888286136,
    0.8089381222013219,
    0.8777022041775016,
    0.9328156011939159,
    0.9722875115366163,
    0.994700467495825,
];
pub const GL16_W: [f64; 16] = [
    0.013576229705877088,
    0.031126761969323728,
    0.0475792558412463,
    0.062314485627767036,
    0.07479799440828835,
    0.08457825969750132,
    0.09130170752246182,
    0.09472530522753432,
    0.09472530522753432,
    0.09130170752246182,
    0.08457825969750132,
    0.07479799440828835,
    0.062314485627767036,
    0.0475792558412463,
    0.031126761969323728,
    0.013576229705877088,
];

/// The largest heading change of one straight body motion (rad): headings are unwrapped along a path (each turn
/// taken the short way), so a motion turning by nearly π could flip its direction on a re-read path.
pub const MAX_TURN: f64 = 3.0;
/// Halvings of a segment whose body motion is refused (a part 1/65536 of the segment).
pub const SPLITS: usize = 16;
/// Path-parameter metres: segments shorter than this are kinks dropped before blending (`drop_kinks`).
pub const SHORT: f64 = 0.25;
/// Metres: the smallest pair distance along a curve is found to within this (`World::min_pair_distance`).
pub const CLEARANCE_TOLERANCE: f64 = 1e-5;
/// Pair-distance evaluations one `min_pair_distance` may spend; past it the smallest value seen is returned.
const MAX_CLEARANCE_EVALUATIONS: usize = 2_000_000;

/// numpy's pairwise summation (`add.reduce` over a contiguous or strided row): blocks of 8 accumulators up to
/// 128 values, halves beyond. Used where the core replaced a numpy sum, so that both give the same bits.
pub fn pairwise_sum(a: &[f64]) -> f64 {
    let n = a.len();
    if n < 8 {
        let mut res = 0.0;
        for v in a {
            res += v;
        }
        res
    } else if n <= 128 {
        let mut r: [f64; 8] = std::array::from_fn(|j| a[j]);
        let mut i = 8;
        while i < n - n % 8 {
            for j in 0..8 {
                r[j] += a[i + j];
            }
            i += 8;
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        while i < n {
            res += a[i];
            i += 1;
        }
        res
    } else {
        let mut n2 = n / 2;
        n2 -= n2 % 8;
        pairwise_sum(&a[..n2]) + pairwise_sum(&a[n2..])
    }
}

/// Both UAVs' speeds (metres per unit t) along a body motion at `t`.
#[inline]
pub fn uav_speeds(motion: &BodyMotion, t: f64) -> [f64; 2] {
    let v = motion.derivatives(t)[1];
    [v[0].hypot(v[1]), v[2].hypot(v[3])]
}

/// Path lengths (m) of UAV1 and UAV2 along a body motion: 16-point Gauss–Legendre over the whole piece.
pub fn uav_lengths(motion: &BodyMotion) -> [f64; 2] {
    let mut out = [0.0; 2];
    for (j, (&x, &w)) in GL16_X.iter().zip(&GL16_W).enumerate() {
        let s = uav_speeds(motion, x);
        for i in 0..2 {
            out[i] = if j == 0 { s[i] * w } else { out[i] + s[i] * w };
        }
    }
    out
}

/// Path-parameter span of the straight body motion `a -> b`: the longer UAV path along it.
pub fn straight_span(a: &Body, b: &Body) -> f64 {
    let [l1, l2] = uav_lengths(&BodyMotion::straight(a, b));
    l1.max(l2)
}

/// How the corners of a curve were blended (what `dualcarry` reports as the blending figures). Fields that do not
/// apply to how the curve was made are `None` (a curve of straight motions has no `grown`, ...).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BlendStats {
    pub corners: Option<usize>,
    pub blended: Option<usize>,
    pub shrunk: Option<usize>,
    pub grown: Option<usize>,
    pub raw: Option<usize>,
    pub kinks_dropped: Option<usize>,
    pub segments_split: Option<usize>,
    /// Exact max |d − l| of the straight body motions the curve was blended from (m).
    pub max_deviation_path: Option<f64>,
    /// The deviation bound every blend was held to (with its rounding margin).
    pub max_deviation_bound: Option<f64>,
}

/// How corners are blended: each corner's largest blend is tried, then legs `shrink` times shorter, up to `tries`
/// times; kinks beside segments shorter than `short` are dropped first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlendOptions {
    pub shrink: f64,
    pub tries: usize,
    pub short: f64,
    /// The largest |d − l| a blend may reach; `None`: the path's own (its largest node deviation).
    pub max_deviation: Option<f64>,
}

impl Default for BlendOptions {
    fn default() -> Self {
        BlendOptions { shrink: 0.6, tries: 14, short: SHORT, max_deviation: None }
    }
}

/// The pair's path as a chain of quadratic Béziers in body coordinates (module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyCurve {
    /// The pieces from start to goal.
    pub pieces: Vec<BodyMotion>,
    /// Each piece's span of the path parameter (m).
    pub spans: Vec<f64>,
    /// True where the pair passes the end of the piece at rest (a corner that is not blended).
    pub stops: Vec<bool>,
    /// True for a corner blend, false for a straight body motion.
    pub blends: Vec<bool>,
    /// The exact start and goal configurations (the curve's ends agree with them to rounding).
    pub ends: [Config; 2],
    /// The nodes the curve runs through, as configurations (a node of the given path bit for bit) and in body
    /// coordinates (headings unwrapped); for a blended curve, its corners.
    pub nodes: Vec<Config>,
    pub bodies: Vec<Body>,
    /// How many nodes `of_path` added by halving refused segments.
    pub segments_split: usize,
    /// How the corners were blended (for a curve of straight motions: its corners, all raw).
    pub blending: BlendStats,
}

/// The largest |d − l| at body nodes `bodies` (exact along straight body motions between them: d is linear).
fn node_deviation(bodies: &[Body], ideal: f64) -> f64 {
    bodies.iter().map(|b| (b[3] - ideal).abs()).fold(f64::NEG_INFINITY, f64::max)
}

/// `(b[k + 1] − b[k]) / span` per segment.
fn directions(bodies: &[Body], spans: &[f64]) -> Vec<Body> {
    bodies.windows(2).zip(spans).map(|(w, s)| std::array::from_fn(|i| (w[1][i] - w[0][i]) / s)).collect()
}

/// Whether the path turns at the node between directions `a` and `b`.
fn turns(a: &Body, b: &Body) -> bool {
    !(0..4).all(|i| (b[i] - a[i]).abs() <= 1e-12)
}

fn corner_curve(b: &Body, w_in: &Body, w_out: &Body, leg: f64) -> BodyMotion {
    BodyMotion {
        start: std::array::from_fn(|i| b[i] - leg * w_in[i]),
        control: *b,
        end: std::array::from_fn(|i| b[i] + leg * w_out[i]),
    }
}

impl BodyCurve {
    /// The straight body motions between `nodes` (configurations, at least one) without any check: the pair stops
    /// at every node where the path turns.
    pub fn straight(nodes: &[Config]) -> Result<BodyCurve, CoreError> {
        check_nodes(nodes)?;
        let bodies = bodies_of_path(nodes);
        Ok(Self::unblended(nodes.to_vec(), bodies, [nodes[0], nodes[nodes.len() - 1]], 0))
    }

    /// The straight body motions between `bodies`, the pair at rest where the path turns; its blending figures
    /// count those corners as raw (none for a curve of one node).
    fn unblended(nodes: Vec<Config>, bodies: Vec<Body>, ends: [Config; 2], segments_split: usize) -> Self {
        if bodies.len() < 2 {
            let b = bodies[0];
            return BodyCurve {
                pieces: vec![BodyMotion::straight(&b, &b)],
                spans: vec![0.0],
                stops: vec![false],
                blends: vec![false],
                ends,
                nodes,
                bodies,
                segments_split,
                blending: BlendStats::default(),
            };
        }
        let pieces: Vec<BodyMotion> = bodies.windows(2).map(|w| BodyMotion::straight(&w[0], &w[1])).collect();
        let spans: Vec<f64> = bodies.windows(2).map(|w| straight_span(&w[0], &w[1])).collect();
        let w = directions(&bodies, &spans);
        let mut stops = vec![false; spans.len()];
        for k in 0..spans.len() - 1 {
            stops[k] = turns(&w[k], &w[k + 1]);
        }
        let corners = stops.iter().filter(|s| **s).count();
        let blending = BlendStats {
            corners: Some(corners),
            blended: Some(0),
            shrunk: Some(0),
            raw: Some(corners),
            ..BlendStats::default()
        };
        let blends = vec![false; spans.len()];
        BodyCurve { pieces, spans, stops, blends, ends, nodes, bodies, segments_split, blending }
    }

    /// The path `nodes` (configurations, no node repeating the one before) flown as straight body motions, each
    /// checked by `world` (module documentation): a segment refused as a body motion is halved on its straight
    /// motion, up to `splits` times. The given nodes are kept bit for bit. `CoreError::Infeasible` for a segment
    /// that turns by more than [`MAX_TURN`] or that is feasible neither as a body motion nor as a straight motion.
    pub fn of_path(world: &World, nodes: &[Config], splits: usize) -> Result<BodyCurve, CoreError> {
        check_nodes(nodes)?;
        let ends = [nodes[0], nodes[nodes.len() - 1]];
        let mut nodes = nodes.to_vec();
        let mut bodies = bodies_of_path(&nodes);
        let given = nodes.len();
        if nodes.len() >= 2 {
            if let Some(k) = bodies.windows(2).position(|w| (w[1][2] - w[0][2]).abs() > MAX_TURN) {
                let turn = (bodies[k + 1][2] - bodies[k][2]).abs();
                return Err(CoreError::Infeasible(format!(
                    "path segment {k} turns the pair by {turn:.2} rad, more than {MAX_TURN:.1} in one motion"
                )));
            }
            let check = |b: &[Body], k: usize| world.body_motion_feasible(&BodyMotion::straight(&b[k], &b[k + 1]));
            let mut good: Vec<bool> = (0..nodes.len() - 1).map(|k| check(&bodies, k)).collect();
            if let Some(k) = (0..good.len()).find(|&k| !good[k] && !world.motion_feasible(&nodes[k], &nodes[k + 1])) {
                return Err(CoreError::Infeasible(format!("path segment {k} is not a feasible motion")));
            }
            let mut rounds = 0;
            while good.iter().any(|g| !g) {
                if rounds == splits {
                    return Err(CoreError::Infeasible(format!(
                        "a path segment's body motion stays infeasible after {splits} halvings"
                    )));
                }
                rounds += 1;
                // halve every refused part on its straight motion (a part of a feasible straight motion is feasible)
                let (mut q, mut g) = (Vec::with_capacity(nodes.len() * 2), Vec::with_capacity(good.len() * 2));
                for (w, &ok) in nodes.windows(2).zip(&good) {
                    q.push(w[0]);
                    g.push(ok);
                    if !ok {
                        q.push(std::array::from_fn(|i| (w[0][i] + w[1][i]) / 2.0));
                        g.push(false);
                    }
                }
                q.push(nodes[nodes.len() - 1]);
                (nodes, good) = (q, g);
                bodies = bodies_of_path(&nodes);
                for (k, ok) in good.iter_mut().enumerate() {
                    if !*ok {
                        *ok = check(&bodies, k);
                    }
                }
            }
        }
        let split = nodes.len() - given;
        Ok(Self::unblended(nodes, bodies, ends, split))
    }

    /// This curve (straight body motions between its nodes, as `of_path` makes it) with every corner blended on
    /// `world` (module documentation); `ideal` is the formation's ideal distance.
    pub fn blended(&self, world: &World, ideal: f64, options: &BlendOptions) -> BodyCurve {
        let flown = node_deviation(&self.bodies, ideal);
        let mut bound = options.max_deviation.unwrap_or(flown);
        let splits = self.segments_split;
        let polyline = |nodes: Vec<Config>, bodies: Vec<Body>, kinks: usize| {
            let mut out = Self::unblended(nodes, bodies, self.ends, splits);
            out.blending.kinks_dropped = Some(kinks);
            out.blending.segments_split = Some(splits);
            out.blending.max_deviation_path = Some(flown);
            out
        };
        if self.bodies.len() < 3 {
            return polyline(self.nodes.clone(), self.bodies.clone(), 0);
        }
        let before = self.bodies.len();
        let (nodes, b) = drop_kinks(world, &self.nodes, &self.bodies, ideal, bound, options.short);
        if b.len() < 3 {
            return polyline(nodes, b.clone(), before - b.len());
        }
        // the blend's own distance range is computed by another (exact) formula: a relative and an absolute rounding
        // margin (a path at d = l has a bound of a few 1e-15 m from the rounding of its nodes' distances)
        bound = bound * (1.0 + 1e-12) + 1e-12;
        let seg: Vec<f64> = b.windows(2).map(|w| straight_span(&w[0], &w[1])).collect();
        let w = directions(&b, &seg);
        let turning: Vec<bool> = (0..seg.len() - 1).map(|k| turns(&w[k], &w[k + 1])).collect(); // node k + 1
        let corners: Vec<usize> = (0..turning.len()).filter(|&k| turning[k]).map(|k| k + 1).collect();
        let mut share = vec![0.5; seg.len()];
        share[0] = 1.0;
        let last = share.len() - 1;
        share[last] = 1.0;
        if seg.len() == 2 {
            share.fill(1.0);
        }
        let accepted = |node: usize, leg: f64| {
            let curve = corner_curve(&b[node], &w[node - 1], &w[node], leg);
            let (lo, hi) = curve.distance_range();
            (hi - ideal).max(ideal - lo) <= bound && world.body_motion_feasible(&curve)
        };
        let mut legs = vec![0.0; b.len()]; // per node; 0 at start and goal
                                           // round 1: every corner at its largest blend, shrinking the ones that fail
        let first: Vec<f64> = corners.iter().map(|&k| (seg[k - 1] * share[k - 1]).min(seg[k] * share[k])).collect();
        for (&k, &largest) in corners.iter().zip(&first) {
            let mut leg = largest;
            for _ in 0..options.tries {
                if accepted(k, leg) {
                    legs[k] = leg;
                    break;
                }
                leg *= options.shrink;
            }
        }
        // round 2: a corner that got its whole share, beside one that took less, grows into the rest of the shared
        // segments; even nodes first, then odd ones, so that two growing blends never claim the same segment
        let mut grown = 0;
        for parity in [0, 1] {
            let growing: Vec<(usize, f64)> = corners
                .iter()
                .zip(&first)
                .filter(|(&k, &f)| k % 2 == parity && legs[k] >= f * (1.0 - 1e-12))
                .map(|(&k, _)| (k, (seg[k - 1] - legs[k - 1]).min(seg[k] - legs[k + 1])))
                .filter(|&(k, room)| room > legs[k] * (1.0 + 1e-6))
                .collect();
            for (k, room) in growing {
                if accepted(k, room) {
                    legs[k] = room;
                    grown += 1;
                }
            }
        }
        // pieces in order: line, blend, line, blend, ..., line
        let (mut pieces, mut spans, mut stops, mut blends) = (vec![], vec![], vec![], vec![]);
        let end_node = b.len() - 1;
        for k in 0..seg.len() {
            let start: Body = if k > 0 { std::array::from_fn(|i| b[k][i] + legs[k] * w[k][i]) } else { b[0] };
            let end: Body = if k + 1 < end_node {
                std::array::from_fn(|i| b[k + 1][i] - legs[k + 1] * w[k][i])
            } else {
                b[end_node]
            };
            let span =
                seg[k] - (if k > 0 { legs[k] } else { 0.0 }) - (if k + 1 < end_node { legs[k + 1] } else { 0.0 });
            if span > 1e-12 * seg[k].max(1.0) {
                pieces.push(BodyMotion::straight(&start, &end));
                spans.push(span);
                stops.push(false);
                blends.push(false);
            }
            let node = k + 1;
            if node < end_node {
                if legs[node] > 0.0 {
                    pieces.push(corner_curve(&b[node], &w[node - 1], &w[node], legs[node]));
                    spans.push(2.0 * legs[node]);
                    stops.push(false);
                    blends.push(true);
                } else if turning[node - 1] {
                    if let Some(s) = stops.last_mut() {
                        *s = true;
                    }
                }
            }
        }
        let raw = corners.iter().filter(|&&k| legs[k] == 0.0).count();
        let shrunk = corners.iter().zip(&first).filter(|(&k, &f)| legs[k] > 0.0 && legs[k] < f * (1.0 - 1e-12)).count();
        let stats = BlendStats {
            corners: Some(corners.len()),
            blended: Some(corners.len() - raw),
            shrunk: Some(shrunk),
            grown: Some(grown),
            raw: Some(raw),
            kinks_dropped: Some(before - b.len()),
            segments_split: Some(splits),
            max_deviation_path: Some(flown),
            max_deviation_bound: Some(bound),
        };
        BodyCurve {
            pieces,
            spans,
            stops,
            blends,
            ends: self.ends,
            nodes,
            bodies: b,
            segments_split: splits,
            blending: stats,
        }
    }

    /// Both UAVs' path lengths (m) along the curve (16-point Gauss–Legendre per piece, summed in numpy's order).
    pub fn uav_lengths(&self) -> [f64; 2] {
        let per: Vec<[f64; 2]> = self.pieces.iter().map(uav_lengths).collect();
        let one = |i: usize| pairwise_sum(&per.iter().map(|l| l[i]).collect::<Vec<_>>());
        [one(0), one(1)]
    }

    /// The arc length σ of the curve: the mean of the two UAVs' path lengths (m).
    pub fn length(&self) -> f64 {
        let [a, b] = self.uav_lengths();
        0.5 * (a + b)
    }

    /// The smallest and the largest UAV distance anywhere on the curve, exactly (each piece's exact range).
    pub fn distance_range(&self) -> (f64, f64) {
        self.pieces
            .iter()
            .map(BodyMotion::distance_range)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, r| (a.0.min(r.0), a.1.max(r.1)))
    }

    /// The largest |d − l| anywhere on the curve, exactly.
    pub fn max_deviation(&self, ideal: f64) -> f64 {
        let (lo, hi) = self.distance_range();
        (hi - ideal).max(ideal - lo)
    }

    /// The path parameter's whole span (m).
    pub fn span(&self) -> f64 {
        self.spans.iter().sum()
    }

    /// The configuration at parameter `t` in [0, 1] of piece `piece`.
    pub fn at(&self, piece: usize, t: f64) -> Config {
        self.pieces[piece].at(t)
    }

    /// The configuration at path parameter `s` (0 at the start, `span()` at the goal; clamped), the exact ends at
    /// both.
    pub fn sample(&self, s: f64) -> Config {
        if s <= 0.0 {
            return self.ends[0];
        }
        let mut rest = s;
        for (k, span) in self.spans.iter().enumerate() {
            if rest <= *span && *span > 0.0 {
                return self.pieces[k].at(rest / span);
            }
            rest -= span;
        }
        self.ends[1]
    }

    /// The configuration at `t` of piece `piece` and its first and second derivatives with respect to the path
    /// parameter (the piece's own derivatives over its span and its span squared).
    pub fn derivatives(&self, piece: usize, t: f64) -> [Config; 3] {
        let [q, d1, d2] = self.pieces[piece].derivatives(t);
        let span = self.spans[piece];
        [q, d1.map(|v| v / span), d2.map(|v| v / (span * span))]
    }

    /// The path between positions `(piece, t)` `from` and `to` (from before to), as quadratic Bézier parts of the
    /// pieces it touches (by blossoming; a part that ends at a piece's end ends there exactly).
    pub fn between(&self, from: (usize, f64), to: (usize, f64)) -> Vec<BodyMotion> {
        let mut parts = vec![];
        for p in from.0..=to.0 {
            let t0 = if p == from.0 { from.1 } else { 0.0 };
            let t1 = if p == to.0 { to.1 } else { 1.0 };
            if t1 > t0 {
                parts.push(sub_piece(&self.pieces[p], t0, t1));
            }
        }
        parts
    }
}

fn check_nodes(nodes: &[Config]) -> Result<(), CoreError> {
    if nodes.is_empty() {
        return Err(CoreError::InvalidInput("a body curve needs a path of at least one node".into()));
    }
    if let Some(i) = nodes.iter().position(|q| !q.iter().all(|v| v.is_finite())) {
        return Err(CoreError::InvalidInput(format!("path node {i} is not finite")));
    }
    Ok(())
}

/// de Casteljau at `t`, exactly the end at 1 (as the numpy code this replaced).
fn bezier_at(m: &BodyMotion, t: f64) -> Body {
    if t == 1.0 {
        return m.end;
    }
    m.body_at(t)
}

/// The part `t0 .. t1` of `m`, again a quadratic Bézier (blossoming).
fn sub_piece(m: &BodyMotion, t0: f64, t1: f64) -> BodyMotion {
    let first: Body = std::array::from_fn(|i| m.start[i] + (m.control[i] - m.start[i]) * t0);
    let second: Body = std::array::from_fn(|i| m.control[i] + (m.end[i] - m.control[i]) * t0);
    let control = std::array::from_fn(|i| first[i] + (second[i] - first[i]) * t1);
    BodyMotion { start: bezier_at(m, t0), control, end: bezier_at(m, t1) }
}

/// Remove the body nodes beside segments shorter than `short` (path-parameter metres) where the straight body
/// motion between the node's neighbours is feasible, keeps `max |d − l| <= bound` and turns by at most
/// [`MAX_TURN`]: shortcutting leaves such kinks (a few millimetres long, turning sharply), and a blend can be no
/// longer than the segments beside its corner. Shortest first; no two neighbouring nodes in one round.
fn drop_kinks(
    world: &World,
    nodes: &[Config],
    bodies: &[Body],
    ideal: f64,
    bound: f64,
    short: f64,
) -> (Vec<Config>, Vec<Body>) {
    let (mut q, mut b) = (nodes.to_vec(), bodies.to_vec());
    let mut refused: HashSet<[u64; 12]> = HashSet::new(); // node triples (before, node, after) tried and kept
    let key = |b: &[Body], k: usize| -> [u64; 12] { std::array::from_fn(|i| b[k - 1 + i / 4][i % 4].to_bits()) };
    for _ in 0..50 {
        if b.len() < 3 {
            break;
        }
        let seg: Vec<f64> = b.windows(2).map(|w| straight_span(&w[0], &w[1])).collect();
        let near: Vec<f64> = seg.windows(2).map(|s| s[0].min(s[1])).collect(); // per interior node 1 .. K-2
        let mut order: Vec<usize> = (0..near.len()).filter(|&i| near[i] < short).collect();
        order.sort_by(|&i, &j| near[i].partial_cmp(&near[j]).unwrap_or(Ordering::Equal));
        let mut picked: Vec<usize> = vec![];
        for k in order.into_iter().map(|i| i + 1) {
            if !refused.contains(&key(&b, k)) && picked.iter().all(|&j| k.abs_diff(j) > 1) {
                picked.push(k);
            }
        }
        if picked.is_empty() {
            break;
        }
        let mut drop = vec![false; b.len()];
        for &k in &picked {
            let motion = BodyMotion::straight(&b[k - 1], &b[k + 1]);
            let (lo, hi) = motion.distance_range();
            let ok = (hi - ideal).max(ideal - lo) <= bound
                && (b[k + 1][2] - b[k - 1][2]).abs() <= MAX_TURN
                && world.body_motion_feasible(&motion);
            if ok {
                drop[k] = true;
            } else {
                refused.insert(key(&b, k));
            }
        }
        let keep = |v: &mut Vec<_>| {
            let mut i = 0;
            v.retain(|_| {
                i += 1;
                !drop[i - 1]
            });
        };
        keep(&mut q);
        keep(&mut b);
    }
    (q, b)
}

/// A motion of the pair whose configurations `config_at(t)`, t in [0, 1], move no point of the pair faster than
/// `point_speed_bound` metres per unit t (what `World::min_pair_distance` needs).
pub trait PairMotion {
    fn config_at(&self, t: f64) -> Config;
    fn point_speed_bound(&self, object_width: f64) -> f64;
}

impl PairMotion for BodyMotion {
    fn config_at(&self, t: f64) -> Config {
        self.at(t)
    }
    fn point_speed_bound(&self, object_width: f64) -> f64 {
        self.speed_bound(object_width, self.distance_range().1)
    }
}

impl PairMotion for BezierMotion {
    fn config_at(&self, t: f64) -> Config {
        self.at(t)
    }
    fn point_speed_bound(&self, object_width: f64) -> f64 {
        self.speed_bound(object_width, self.distance_range().0)
    }
}

/// An interval of one motion waiting to be refined, ordered by its lower bound (smallest first in the heap).
struct Interval {
    bound: f64,
    motion: usize,
    t0: f64,
    t1: f64,
    f0: f64,
    f1: f64,
}

impl PartialEq for Interval {
    fn eq(&self, other: &Self) -> bool {
        self.bound.total_cmp(&other.bound) == Ordering::Equal
    }
}
impl Eq for Interval {}
impl PartialOrd for Interval {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Interval {
    fn cmp(&self, other: &Self) -> Ordering {
        other.bound.total_cmp(&self.bound) // reversed: BinaryHeap pops the largest
    }
}

/// A lower bound on the pair distance over a piece of motion whose ends are `f0` and `f1` from the obstacles and
/// along which no point moves farther than `travel`: the distance changes no faster than the pair moves, so it
/// cannot fall below `(f0 + f1 − travel) / 2`, nor below 0 (a distance). The floor at 0 is what ends the search
/// once a contact is seen: without it every piece of a motion that lies in contact would be halved down to the
/// tolerance (up to millions of evaluations on a path whose straight lines between samples cut a corner).
fn interval_bound(f0: f64, f1: f64, travel: f64) -> f64 {
    (0.5 * (f0 + f1 - travel)).max(0.0)
}

impl World {
    /// The smallest pair distance (`World::pair_distance`: both UAV discs and the object rectangle to the nearest
    /// obstacle or border edge) anywhere along `motions`, to within `tolerance` metres: the returned value is one
    /// the pair reaches, and none along the motions is lower by more than `tolerance`. Branch and bound on the
    /// motion parameter: the distance changes no faster than the fastest point of the pair moves, so on an
    /// interval with end values f0, f1 and speed bound V it is at least `(f0 + f1 − V·Δt) / 2` and at least 0; the interval with
    /// the lowest such bound is halved until no bound is below the best value found minus `tolerance`.
    pub fn min_pair_distance<M: PairMotion>(&self, motions: &[M], tolerance: f64) -> f64 {
        let width = self.formation.object_width;
        let speeds: Vec<f64> = motions.iter().map(|m| m.point_speed_bound(width)).collect();
        let mut best = f64::INFINITY;
        let mut heap = BinaryHeap::new();
        let mut evaluations = 0;
        for (k, m) in motions.iter().enumerate() {
            let (f0, f1) = (self.pair_distance(&m.config_at(0.0)), self.pair_distance(&m.config_at(1.0)));
            evaluations += 2;
            best = best.min(f0).min(f1);
            let bound = interval_bound(f0, f1, speeds[k]);
            heap.push(Interval { bound, motion: k, t0: 0.0, t1: 1.0, f0, f1 });
        }
        while let Some(iv) = heap.pop() {
            if iv.bound >= best - tolerance || evaluations >= MAX_CLEARANCE_EVALUATIONS {
                break;
            }
            let mid = 0.5 * (iv.t0 + iv.t1);
            if mid <= iv.t0 || mid >= iv.t1 {
                continue;
            }
            let fm = self.pair_distance(&motions[iv.motion].config_at(mid));
            evaluations += 1;
            best = best.min(fm);
            let v = speeds[iv.motion];
            for (t0, t1, f0, f1) in [(iv.t0, mid, iv.f0, fm), (mid, iv.t1, fm, iv.f1)] {
                let bound = interval_bound(f0, f1, v * (t1 - t0));
                if bound < best - tolerance {
                    heap.push(Interval { bound, motion: iv.motion, t0, t1, f0, f1 });
                }
            }
        }
        best
    }

    /// Each piece of `curve`, checked continuously (`body_motion_feasible`).
    pub fn curve_feasible(&self, curve: &BodyCurve) -> Vec<bool> {
        curve.pieces.iter().map(|m| self.body_motion_feasible(m)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::body::config_of;
    use crate::world::{uav_distance, Formation, Obstacle, WorldSpec};
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64Mcg;

    const FORMATION: Formation =
        Formation { ideal_distance: 3.0, min_distance: 2.2, max_distance: 3.4, uav_radius: 0.5, object_width: 0.4 };

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
        vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
    }

    /// A 40 × 20 m room with a pillar and a box.
    fn room() -> World {
        let obstacles =
            vec![Obstacle::Circle { center: [20.0, 14.0], radius: 1.0 }, Obstacle::Polygon(rect(26.0, 2.0, 30.0, 6.0))];
        World::new(WorldSpec { border: rect(0.0, 0.0, 40.0, 20.0), obstacles, formation: FORMATION }).unwrap()
    }

    /// A turning, stretching path through the room: centre, heading and distance per node.
    fn path() -> Vec<Config> {
        [
            [5.0, 10.0, 0.0, 3.0],
            [12.0, 9.0, 0.6, 3.0],
            [18.0, 9.5, 1.2, 2.8],
            [24.0, 10.0, 0.4, 3.1],
            [34.0, 12.0, 0.0, 3.0],
        ]
        .iter()
        .map(config_of)
        .collect()
    }

    #[test]
    fn pairwise_sum_is_numpys() {
        // numpy 2.4: np.array(a).sum() is 314.22879400000005, a sequential sum 314.2287940000003
        let a = [
            0.000346,
            82.161814,
            0.00033,
            -0.013032,
            0.905356,
            0.446375,
            -0.000537,
            581.118104,
            36.45724,
            294.132497,
            2.8e-05,
            54.671299,
            -0.073645,
            -0.16291,
            -482.119313,
            0.005988,
            3.972211,
            -0.002925,
            -0.078191,
            -257.192241,
        ];
        assert_eq!(pairwise_sum(&a), 314.22879400000005);
        assert_eq!(a.iter().fold(0.0, |s, v| s + v), 314.2287940000003);
        assert_eq!(pairwise_sum(&a[..5]), 83.05481400000001);
        assert_eq!(pairwise_sum(&[]), 0.0);
    }

    #[test]
    fn the_quadrature_integrates_polynomials_of_degree_31() {
        let sum: f64 = GL16_W.iter().sum();
        assert!((sum - 1.0).abs() < 1e-15);
        let moment: f64 = GL16_X.iter().zip(&GL16_W).map(|(x, w)| w * x.powi(31)).sum();
        assert!((moment - 1.0 / 32.0).abs() < 1e-15, "{moment}");
    }

    #[test]
    fn lengths_of_a_translation_and_of_a_turn_in_place() {
        // translation by (3, 4): both UAVs 5 m
        let (a, b) = ([10.0, 10.0, 0.3, 3.0], [13.0, 14.0, 0.3, 3.0]);
        let [l1, l2] = uav_lengths(&BodyMotion::straight(&a, &b));
        assert!((l1 - 5.0).abs() < 1e-12 && (l2 - 5.0).abs() < 1e-12);
        // a turn by 1 rad about the centre: each UAV flies the arc (d/2)·1
        let turn = BodyMotion::straight(&a, &[10.0, 10.0, 1.3, 3.0]);
        let [t1, t2] = uav_lengths(&turn);
        assert!((t1 - 1.5).abs() < 1e-12 && (t2 - 1.5).abs() < 1e-12, "{t1} {t2}");
        assert!((straight_span(&a, &b) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn of_path_keeps_the_nodes_and_the_distance_range_is_exact() {
        let w = room();
        let nodes = path();
        let c = BodyCurve::of_path(&w, &nodes, SPLITS).unwrap();
        assert_eq!(c.nodes, nodes, "the given nodes bit for bit");
        assert_eq!(c.segments_split, 0);
        assert_eq!(c.pieces.len(), 4);
        assert!(c.stops[..3].iter().all(|s| *s) && !c.stops[3], "an unblended curve stops where it turns");
        let (lo, hi) = c.distance_range();
        assert!((lo - 2.8).abs() < 1e-12 && (hi - 3.1).abs() < 1e-12, "{lo} {hi}");
        assert!((c.max_deviation(3.0) - 0.2).abs() < 1e-12);
        // the same range by dense sampling, never beyond the exact one
        for (k, m) in c.pieces.iter().enumerate() {
            for i in 0..=200 {
                let d = uav_distance(&m.at(i as f64 / 200.0));
                assert!(d >= lo - 1e-12 && d <= hi + 1e-12, "piece {k}");
            }
        }
        // sampling at the path parameter: the ends exactly, a node at its cumulative span
        assert_eq!(c.sample(0.0), nodes[0]);
        assert_eq!(c.sample(c.span() + 1.0), nodes[4]);
        let at_node = c.sample(c.spans[0] + c.spans[1]);
        assert!((0..4).all(|i| (at_node[i] - nodes[2][i]).abs() < 1e-9), "{at_node:?}");
    }

    #[test]
    fn of_path_refuses_a_segment_that_cannot_be_flown() {
        let w = room();
        let through_the_pillar = [config_of(&[14.0, 14.0, 0.0, 3.0]), config_of(&[26.0, 14.0, 0.0, 3.0])];
        let err = BodyCurve::of_path(&w, &through_the_pillar, SPLITS).unwrap_err();
        assert_eq!(err, CoreError::Infeasible("path segment 0 is not a feasible motion".into()));
        let spin = [config_of(&[10.0, 10.0, 0.0, 3.0]), config_of(&[10.0, 10.0, 3.1, 3.0])];
        assert!(BodyCurve::of_path(&w, &spin, SPLITS).unwrap_err().to_string().contains("turns the pair by 3.10 rad"));
        assert!(BodyCurve::of_path(&w, &[], SPLITS).is_err());
    }

    #[test]
    fn blends_stay_feasible_continuous_and_within_the_nodes_distance_range() {
        let w = room();
        let c = BodyCurve::of_path(&w, &path(), SPLITS).unwrap().blended(&w, 3.0, &BlendOptions::default());
        let s = c.blending;
        assert_eq!((s.corners, s.raw), (Some(3), Some(0)), "{s:?}");
        assert_eq!(c.blends.iter().filter(|b| **b).count(), 3);
        assert!(w.curve_feasible(&c).iter().all(|ok| *ok));
        let (lo, hi) = c.distance_range();
        assert!(lo >= 2.8 - 1e-12 && hi <= 3.1 + 1e-12, "{lo} {hi}");
        // C¹ in both UAVs' positions across every junction (derivatives with respect to the path parameter)
        for k in 0..c.pieces.len() - 1 {
            let (end, start) = (c.derivatives(k, 1.0), c.derivatives(k + 1, 0.0));
            for i in 0..4 {
                assert!((end[0][i] - start[0][i]).abs() < 1e-9, "position at junction {k}");
                assert!((end[1][i] - start[1][i]).abs() < 1e-9, "velocity at junction {k}: {end:?} {start:?}");
            }
        }
        assert!(c.length() < BodyCurve::straight(&path()).unwrap().length(), "blends cut the corners");
    }

    #[test]
    fn the_smallest_pair_distance_is_found_to_its_tolerance() {
        let w = room();
        let mut rng = Pcg64Mcg::seed_from_u64(31);
        let curve = BodyCurve::of_path(&w, &path(), SPLITS).unwrap().blended(&w, 3.0, &BlendOptions::default());
        let mut motions = curve.pieces.clone();
        // and random straight and curved motions in the open room
        while motions.len() < 60 {
            let b = |rng: &mut Pcg64Mcg| -> Body {
                [rng.random_range(4.0..36.0), rng.random_range(3.0..17.0), rng.random_range(-2.0..2.0), 3.0]
            };
            let (a, e, off) = (b(&mut rng), b(&mut rng), b(&mut rng));
            let m = BodyMotion { start: a, control: std::array::from_fn(|i| (a[i] + e[i] + off[i]) / 3.0), end: e };
            if w.body_motion_feasible(&m) {
                motions.push(m);
            }
        }
        for m in &motions {
            let found = w.min_pair_distance(std::slice::from_ref(m), CLEARANCE_TOLERANCE);
            let sampled = (0..=4000).map(|i| w.pair_distance(&m.at(i as f64 / 4000.0))).fold(f64::INFINITY, f64::min);
            // a value the pair reaches (at most the sampled minimum's neighbourhood), never above it by more than
            // the tolerance, and the sampled one never below it by more than the tolerance
            assert!(found <= sampled + 1e-12, "{found} > sampled {sampled}");
            assert!(sampled >= found - CLEARANCE_TOLERANCE - 1e-9);
            assert!(found >= sampled - 5e-4, "dense sampling within 0.5 mm of the minimum: {found} vs {sampled}");
        }
        // over several motions: the smallest of theirs
        let all = w.min_pair_distance(&motions, CLEARANCE_TOLERANCE);
        let each = motions.iter().map(|m| w.min_pair_distance(std::slice::from_ref(m), CLEARANCE_TOLERANCE));
        assert!((all - each.fold(f64::INFINITY, f64::min)).abs() <= CLEARANCE_TOLERANCE);
    }

    #[test]
    fn parts_between_positions_follow_the_curve() {
        let w = room();
        let c = BodyCurve::of_path(&w, &path(), SPLITS).unwrap().blended(&w, 3.0, &BlendOptions::default());
        let parts = c.between((0, 0.5), (2, 0.25));
        assert_eq!(parts.len(), 3);
        assert_eq!(parts[0].start, c.pieces[0].body_at(0.5));
        assert_eq!(parts[0].end, c.pieces[0].end, "a part ending at its piece's end ends there exactly");
        for u in [0.0, 0.3, 0.7, 1.0] {
            let (p, q) = (parts[2].at(u), c.pieces[2].at(0.25 * u));
            assert!((0..4).all(|i| (p[i] - q[i]).abs() < 1e-12));
        }
        assert!(c.between((1, 0.5), (1, 0.5)).is_empty());
    }
}
