//! How well a path keeps the pair in formation, beside Table 6.1's node sum (issue #10): the largest and the mean
//! |d − l| over the path's nodes, and the configuration cost integrated along the path per metre, which does not
//! depend on how many nodes the path has.
//!
//! Arc length σ: the mean of the two UAVs' travelled distances (on a straight 4-D edge a → b both UAVs move at
//! constant speed, so σ grows linearly with the edge parameter λ and dσ = ½(|Δp₁| + |Δp₂|) dλ). A pure
//! translation by D metres at d = l + e therefore integrates to c(e)·D, and a rotation about the object's centre
//! counts the arc its UAVs fly. Each edge is integrated by 8-point Gauss–Legendre quadrature on pieces no longer
//! than 0.5 m of change of the UAV1 → UAV2 vector (exact when d is linear in λ, as for a pair moving along its own
//! axis; otherwise within ~1e-12 relative of a fine reference, see the tests). `dualcarry.trajectories.smoothing`
//! integrates its shortcuts with [`segment_integrated_cost`] too, so the plan's figures and the smoothing's agree.

use super::params::CostKind;
use super::transition::{config_cost, distance_cost, uav_distance};
use super::Config;
use crate::world::body::{Body, BodyMotion};
use crate::world::curve::{pairwise_sum, uav_speeds, BodyCurve, CLEARANCE_TOLERANCE, GL16_W, GL16_X};
use crate::world::{segment_min_distance, unit_quadratic_roots, BezierMotion, World};
use crate::CoreError;

/// Gauss–Legendre nodes on [0, 1] (from ±0.18343…, ±0.52553…, ±0.79666…, ±0.96028… on [−1, 1]) and weights
/// (summing to 1).
const GL_X: [f64; 8] = [
    0.019_855_071_751_231_856,
    0.101_666_761_293_186_63,
    0.237_233_795_041_835_5,
    0.408_282_678_752_175_1,
    0.591_717_321_247_825,
    0.762_766_204_958_164_5,
    0.898_333_238_706_813_4,
    0.980_144_928_248_768_2,
];
const GL_W: [f64; 8] = [
    0.050_614_268_145_188_13,
    0.111_190_517_226_687_24,
    0.156_853_322_938_943_64,
    0.181_341_891_689_181,
    0.181_341_891_689_181,
    0.156_853_322_938_943_64,
    0.111_190_517_226_687_24,
    0.050_614_268_145_188_13,
];
/// Metres of change of the UAV1 → UAV2 vector per quadrature piece, and the most pieces one edge gets.
const PIECE: f64 = 0.5;
const MAX_PIECES: usize = 256;

/// The figures of one path (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathStatistics {
    /// Table 6.1's path cost: the sum of the node costs.
    pub path_cost: f64,
    /// max |d − l| over the nodes (m).
    pub max_deviation: f64,
    /// mean |d − l| over the nodes (m).
    pub mean_deviation: f64,
    /// Arc length σ: the mean of the two UAVs' path lengths (m).
    pub length: f64,
    /// ∫ c dσ along the path (cost · m).
    pub integrated_cost: f64,
    /// `integrated_cost / length`; for a path that does not move (length 0), its one configuration's cost.
    pub cost_per_metre: f64,
}

#[inline]
fn norm(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}

/// Arc length of the straight edge a → b: the mean of the two UAVs' displacements.
#[inline]
pub fn edge_length(a: &Config, b: &Config) -> f64 {
    0.5 * (norm(b[0] - a[0], b[1] - a[1]) + norm(b[2] - a[2], b[3] - a[3]))
}

/// ∫ c dσ along the straight 4-D edge a → b (see the module doc).
pub fn segment_integrated_cost(a: &Config, b: &Config, ideal_distance: f64, kind: CostKind) -> f64 {
    let weight = edge_length(a, b);
    if weight == 0.0 {
        return 0.0;
    }
    let r0 = [a[2] - a[0], a[3] - a[1]];
    let dr = [(b[2] - b[0]) - r0[0], (b[3] - b[1]) - r0[1]];
    let change = norm(dr[0], dr[1]);
    // The asymmetric cost changes branch where d = l; quadrature across that kink (the 4th derivative jumps)
    // would lose digits, so the edge is split there: |r0 + λ·dr|² = l² is a quadratic in λ.
    let mut breaks = [0.0, 1.0, 1.0, 1.0];
    let mut count = 1;
    let qa = change * change;
    let qb = 2.0 * (r0[0] * dr[0] + r0[1] * dr[1]);
    let qc = r0[0] * r0[0] + r0[1] * r0[1] - ideal_distance * ideal_distance;
    let disc = qb * qb - 4.0 * qa * qc;
    if qa > 0.0 && disc > 0.0 {
        let root = disc.sqrt();
        for lam in [(-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)] {
            if lam > 0.0 && lam < 1.0 {
                breaks[count] = lam;
                count += 1;
            }
        }
    }
    breaks[count] = 1.0;
    let mut sum = 0.0;
    for span in breaks[..=count].windows(2) {
        let (lo, hi) = (span[0], span[1]);
        let pieces = ((change * (hi - lo) / PIECE).ceil() as usize).clamp(1, MAX_PIECES);
        let h = (hi - lo) / pieces as f64;
        for piece in 0..pieces {
            let start = lo + piece as f64 * h;
            let mut piece_sum = 0.0;
            for (x, w) in GL_X.iter().zip(GL_W) {
                let lam = start + x * h;
                let d = norm(r0[0] + lam * dr[0], r0[1] + lam * dr[1]);
                piece_sum += w * distance_cost(d, ideal_distance, kind);
            }
            sum += piece_sum * h;
        }
    }
    sum * weight
}

/// The figures of `path` (start to goal, at least one node) for the ideal distance `ideal_distance` under `kind`.
pub fn path_statistics(path: &[Config], ideal_distance: f64, kind: CostKind) -> Result<PathStatistics, CoreError> {
    if path.is_empty() {
        return Err(CoreError::InvalidInput("path statistics need a path of at least one node".into()));
    }
    if !ideal_distance.is_finite() || ideal_distance <= 0.0 {
        return Err(CoreError::InvalidInput(format!(
            "ideal distance must be positive and finite, not {ideal_distance}"
        )));
    }
    if let Some(i) = path.iter().position(|q| !q.iter().all(|v| v.is_finite())) {
        return Err(CoreError::InvalidInput(format!("path node {i} is not finite")));
    }
    let deviations = path.iter().map(|q| (uav_distance(q) - ideal_distance).abs());
    let max_deviation = deviations.clone().fold(0.0, f64::max);
    let mean_deviation = deviations.sum::<f64>() / path.len() as f64;
    let path_cost = path.iter().map(|q| config_cost(q, ideal_distance, kind)).sum();
    let (mut length, mut integrated_cost) = (0.0, 0.0);
    for w in path.windows(2) {
        length += edge_length(&w[0], &w[1]);
        integrated_cost += segment_integrated_cost(&w[0], &w[1], ideal_distance, kind);
    }
    let cost_per_metre =
        if length > 0.0 { integrated_cost / length } else { config_cost(&path[0], ideal_distance, kind) };
    Ok(PathStatistics { path_cost, max_deviation, mean_deviation, length, integrated_cost, cost_per_metre })
}

/// Radians or metres of change of θ and d per quadrature piece of a body motion's integrals, and the most pieces.
const BODY_PIECE: f64 = 0.5;

fn body_pieces(change: f64) -> usize {
    (change / BODY_PIECE).ceil().clamp(1.0, MAX_PIECES as f64) as usize
}

/// Both UAVs' path lengths and the cost integral over one body motion whose control polygon changes d and θ by
/// `change`, `d(t)` given: 16-point Gauss–Legendre on pieces of at most 0.5 of that change. An asymmetric cost has a
/// kink where d = l (its fourth derivative jumps), so its integral is split at `kinks` (parameters where d crosses
/// l); eq. 6.1 is a polynomial in d and is not (the unsplit sums keep the order of the numpy code this replaced).
fn body_integrals(
    motion: &BodyMotion,
    change: f64,
    d: impl Fn(f64) -> f64,
    kinks: &[f64],
    ideal_distance: f64,
    kind: CostKind,
) -> ([f64; 2], f64) {
    let (mut lengths, mut cost) = ([0.0; 2], 0.0);
    let mut piece_sums = |pieces: usize, t_of: &dyn Fn(usize, f64) -> f64, weight: f64| {
        for p in 0..pieces {
            let mut piece = [0.0; 2];
            let mut terms = [0.0; 16];
            for (j, (x, w)) in GL16_X.iter().zip(GL16_W).enumerate() {
                let t = t_of(p, *x);
                let s = uav_speeds(motion, t);
                let w = w / weight;
                for i in 0..2 {
                    piece[i] = if j == 0 { s[i] * w } else { piece[i] + s[i] * w };
                }
                terms[j] = distance_cost(d(t), ideal_distance, kind) * ((s[0] + s[1]) / 2.0) * w;
            }
            lengths[0] += piece[0];
            lengths[1] += piece[1];
            cost += pairwise_sum(&terms);
        }
    };
    let split: Vec<f64> = if kind == CostKind::Thesis { vec![] } else { kinks.to_vec() };
    if split.is_empty() {
        let pieces = body_pieces(change);
        let per = pieces as f64;
        piece_sums(pieces, &|p, x| (p as f64 + x) / per, per);
    } else {
        let mut breaks = vec![0.0];
        breaks.extend(split);
        breaks.push(1.0);
        for span in breaks.windows(2) {
            let (lo, hi) = (span[0], span[1]);
            let pieces = body_pieces(change * (hi - lo));
            let h = (hi - lo) / pieces as f64;
            piece_sums(pieces, &|p, x| lo + (p as f64 + x) * h, 1.0 / h);
        }
    }
    (lengths, cost)
}

/// The parameters in (0, 1) where the quadratic Bézier `d0, d1, d2` crosses `ideal_distance`, in order.
fn crossings(d0: f64, d1: f64, d2: f64, ideal_distance: f64) -> Vec<f64> {
    let (a, b, c) = (d0 - 2.0 * d1 + d2, 2.0 * (d1 - d0), d0 - ideal_distance);
    // A leading coefficient at rounding level is a straight motion in d: its root is the line's.
    let a = if a.abs() < 1e-15 * (d0.abs() + d1.abs() + d2.abs()) { 0.0 } else { a };
    let mut roots = unit_quadratic_roots(a, b, c);
    roots.dedup(); // a touching (double) root splits the integral once
    roots
}

/// Along the straight body motion `a -> b` (centre, heading and UAV distance interpolated linearly): both UAVs'
/// path lengths (m) and the configuration cost under `kind` integrated over σ, the mean of the two UAVs' travel
/// (cost · m). 16-point Gauss–Legendre on pieces of at most 0.5 m of change of d and 0.5 rad of change of θ (d
/// is linear along the motion, the UAV speeds smooth in t).
pub fn straight_body_integrals(a: &Body, b: &Body, ideal_distance: f64, kind: CostKind) -> ([f64; 2], f64) {
    let change = (b[3] - a[3]).abs().max((b[2] - a[2]).abs());
    let motion = BodyMotion::straight(a, b);
    let kinks: Vec<f64> = if (a[3] - ideal_distance) * (b[3] - ideal_distance) < 0.0 {
        vec![(ideal_distance - a[3]) / (b[3] - a[3])]
    } else {
        vec![]
    };
    body_integrals(&motion, change, |t| a[3] + t * (b[3] - a[3]), &kinks, ideal_distance, kind)
}

/// [`straight_body_integrals`] for any body motion (a corner blend): pieces by the control polygon's change of d
/// and θ, d along the curve.
pub fn body_motion_integrals(motion: &BodyMotion, ideal_distance: f64, kind: CostKind) -> ([f64; 2], f64) {
    let (s, c, e) = (&motion.start, &motion.control, &motion.end);
    let change = ((c[3] - s[3]).abs() + (e[3] - c[3]).abs()).max((c[2] - s[2]).abs() + (e[2] - c[2]).abs());
    let kinks = crossings(s[3], c[3], e[3], ideal_distance);
    body_integrals(motion, change, |t| motion.body_at(t)[3], &kinks, ideal_distance, kind)
}

/// ∫ c dσ along a body curve: each straight piece by [`straight_body_integrals`], each blend by
/// [`body_motion_integrals`], summed in numpy's pairwise order.
pub fn curve_integrated_cost(curve: &BodyCurve, ideal_distance: f64, kind: CostKind) -> f64 {
    let costs: Vec<f64> = curve
        .pieces
        .iter()
        .zip(&curve.blends)
        .map(|(m, &blend)| {
            if blend {
                body_motion_integrals(m, ideal_distance, kind).1
            } else {
                straight_body_integrals(&m.start, &m.end, ideal_distance, kind).1
            }
        })
        .collect();
    pairwise_sum(&costs)
}

/// The relative size of a rounding error: a figure no larger than what a deviation of `ROUNDING` times the
/// problem's scale (the ideal distance, or the largest coordinate when that is larger) would give is zero up to
/// rounding and is reported as 0. Floating-point positions of a 1 km map carry errors of ~1e-13 m; a deviation a
/// user could measure is a micrometre (1e-6 m, a cost of 1e-20 per metre under eq. 6.1, against ~1e-40 here).
pub const ROUNDING: f64 = 1e-12;

/// What is zero up to rounding for one problem ([`ROUNDING`]): lengths up to `length`, costs up to `cost` per
/// metre (or per node).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoundingLimits {
    pub length: f64,
    pub cost: f64,
}

/// The rounding limits of a problem with ideal distance `ideal_distance` and coordinates up to `scale` metres.
pub fn rounding_limits(ideal_distance: f64, scale: f64, kind: CostKind) -> RoundingLimits {
    let length = ROUNDING * ideal_distance.max(scale);
    let cost = distance_cost(ideal_distance + length, ideal_distance, kind).max(distance_cost(
        ideal_distance - length,
        ideal_distance,
        kind,
    ));
    RoundingLimits { length, cost }
}

/// `value`, or 0 when it is no larger than `limit` in magnitude (zero up to rounding).
#[inline]
pub fn zero_if_rounding(value: f64, limit: f64) -> f64 {
    if value.abs() <= limit {
        0.0
    } else {
        value
    }
}

/// The largest coordinate magnitude of `configs` (the scale of their rounding errors).
pub fn coordinate_scale(configs: &[Config]) -> f64 {
    configs.iter().flatten().fold(0.0, |m: f64, v| m.max(v.abs()))
}

/// The figures of one path the pair flies (docs/planning.md, "Path figures"), each zero up to rounding reported
/// as 0: the largest |d − l| anywhere on it (m), the configuration cost integrated over σ along it (cost · m),
/// its arc length σ (the mean of the two UAVs' path lengths, m) and the smallest pair distance to the obstacles
/// along it (m, to within `curve::CLEARANCE_TOLERANCE`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    pub max_deviation: f64,
    pub integrated_cost: f64,
    pub path_length: f64,
    pub min_clearance: f64,
}

impl Figures {
    fn without_rounding(self, limits: RoundingLimits) -> Figures {
        Figures {
            max_deviation: zero_if_rounding(self.max_deviation, limits.length),
            integrated_cost: zero_if_rounding(self.integrated_cost, limits.cost * self.path_length),
            path_length: zero_if_rounding(self.path_length, limits.length),
            min_clearance: zero_if_rounding(self.min_clearance, limits.length),
        }
    }
}

/// The figures of a body curve: the raw path (`BodyCurve::of_path`, each planner edge as its straight body motion)
/// or the smoothed, blended one.
pub fn curve_figures(world: &World, curve: &BodyCurve, ideal_distance: f64, kind: CostKind) -> Figures {
    let raw = Figures {
        max_deviation: curve.max_deviation(ideal_distance),
        integrated_cost: curve_integrated_cost(curve, ideal_distance, kind),
        path_length: curve.length(),
        min_clearance: world.min_pair_distance(&curve.pieces, CLEARANCE_TOLERANCE),
    };
    raw.without_rounding(rounding_limits(ideal_distance, coordinate_scale(&curve.nodes), kind))
}

/// The figures of sampled configurations `samples` (at least one) and the straight motions between them, what a
/// tracker interpolates: the flown trajectory. Along each straight motion d is exact (`segment_min_distance`), the
/// cost is [`segment_integrated_cost`] and σ [`edge_length`].
pub fn polyline_figures(world: &World, samples: &[Config], ideal_distance: f64, kind: CostKind) -> Figures {
    let motions: Vec<BezierMotion> = if samples.len() < 2 {
        vec![BezierMotion::straight(&samples[0], &samples[0])]
    } else {
        samples.windows(2).map(|w| BezierMotion::straight(&w[0], &w[1])).collect()
    };
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut length, mut cost) = (0.0, 0.0);
    for m in &motions {
        lo = lo.min(segment_min_distance(&m.start, &m.end));
        hi = hi.max(uav_distance(&m.start)).max(uav_distance(&m.end));
        length += edge_length(&m.start, &m.end);
        cost += segment_integrated_cost(&m.start, &m.end, ideal_distance, kind);
    }
    let raw = Figures {
        max_deviation: (hi - ideal_distance).max(ideal_distance - lo),
        integrated_cost: cost,
        path_length: length,
        min_clearance: world.min_pair_distance(&motions, CLEARANCE_TOLERANCE),
    };
    raw.without_rounding(rounding_limits(ideal_distance, coordinate_scale(samples), kind))
}

impl PathStatistics {
    /// These statistics of `path` with every figure that is zero up to rounding ([`ROUNDING`]) as 0.
    pub fn without_rounding(self, path: &[Config], ideal_distance: f64, kind: CostKind) -> PathStatistics {
        let limits = rounding_limits(ideal_distance, coordinate_scale(path), kind);
        PathStatistics {
            path_cost: zero_if_rounding(self.path_cost, limits.cost * path.len() as f64),
            max_deviation: zero_if_rounding(self.max_deviation, limits.length),
            mean_deviation: zero_if_rounding(self.mean_deviation, limits.length),
            length: zero_if_rounding(self.length, limits.length),
            integrated_cost: zero_if_rounding(self.integrated_cost, limits.cost * self.length),
            cost_per_metre: zero_if_rounding(self.cost_per_metre, limits.cost),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: CostKind = CostKind::Thesis;
    const A: CostKind = CostKind::Asymmetric;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
    }

    /// A pair side by side along x translating in y by `step` per node.
    fn translation(d: f64, nodes: usize, step: f64) -> Vec<Config> {
        (0..nodes).map(|i| [0.0, i as f64 * step, d, i as f64 * step]).collect()
    }

    #[test]
    fn straight_pair_at_the_ideal_distance_costs_nothing() {
        let s = path_statistics(&translation(3.0, 9, 0.25), 3.0, T).unwrap();
        assert_eq!((s.path_cost, s.max_deviation, s.mean_deviation), (0.0, 0.0, 0.0));
        assert_eq!((s.integrated_cost, s.cost_per_metre), (0.0, 0.0));
        assert!(close(s.length, 2.0, 1e-12));
    }

    #[test]
    fn constant_deviation_gives_the_formula() {
        // d = 3.1 for l = 3: c = (0.1·10)⁴ = 1 at every node, 2 m travelled.
        let s = path_statistics(&translation(3.1, 9, 0.25), 3.0, T).unwrap();
        assert!(close(s.path_cost, 9.0, 1e-12));
        assert!(close(s.max_deviation, 0.1, 1e-12) && close(s.mean_deviation, 0.1, 1e-12));
        assert!(close(s.length, 2.0, 1e-12));
        assert!(close(s.integrated_cost, 2.0, 1e-12));
        assert!(close(s.cost_per_metre, 1.0, 1e-12));
        // d = 2.9, asymmetric: closer, c = (0.1·5)⁴ = 0.0625.
        let s = path_statistics(&translation(2.9, 9, 0.25), 3.0, A).unwrap();
        assert!(close(s.path_cost, 9.0 * 0.0625, 1e-12));
        assert!(close(s.cost_per_metre, 0.0625, 1e-12));
        assert!(close(s.integrated_cost, 0.125, 1e-12));
    }

    #[test]
    fn a_stretching_edge_integrates_exactly() {
        // UAV1 still, UAV2 moves 0.2 m away along the pair's axis: d = 3 + 0.2λ, c = 16λ⁴,
        // σ = (0 + 0.2)/2 = 0.1 m, ∫ c dσ = 0.1 · 16/5 = 0.32, per metre 3.2.
        let path = [[0.0, 0.0, 3.0, 0.0], [0.0, 0.0, 3.2, 0.0]];
        let s = path_statistics(&path, 3.0, T).unwrap();
        assert!(close(s.path_cost, 16.0, 1e-12));
        assert!(close(s.max_deviation, 0.2, 1e-12) && close(s.mean_deviation, 0.1, 1e-12));
        assert!(close(s.length, 0.1, 1e-12));
        assert!(close(s.integrated_cost, 0.32, 1e-12), "{}", s.integrated_cost);
        assert!(close(s.cost_per_metre, 3.2, 1e-12));
        // Closing in instead, asymmetric: c = (0.2λ·5)⁴ = λ⁴, ∫ = 0.1/5 = 0.02.
        let path = [[0.0, 0.0, 3.0, 0.0], [0.0, 0.0, 2.8, 0.0]];
        let s = path_statistics(&path, 3.0, A).unwrap();
        assert!(close(s.integrated_cost, 0.02, 1e-12), "{}", s.integrated_cost);
        assert!(close(s.path_cost, 1.0, 1e-12));
    }

    #[test]
    fn per_metre_ignores_the_node_count() {
        // A turning, stretching path; every edge split in 5 gives the same integral and length, 5× the nodes.
        let coarse: Vec<Config> = (0..6)
            .map(|i| {
                let t = i as f64;
                let (yaw, d) = (0.3 * t, 3.0 + 0.04 * (t - 2.5));
                let c = [t * 0.5, 0.2 * t];
                let h = [0.5 * d * yaw.cos(), 0.5 * d * yaw.sin()];
                [c[0] - h[0], c[1] - h[1], c[0] + h[0], c[1] + h[1]]
            })
            .collect();
        let mut fine = vec![coarse[0]];
        for w in coarse.windows(2) {
            for k in 1..=5 {
                let t = k as f64 / 5.0;
                fine.push(std::array::from_fn(|j| w[0][j] + (w[1][j] - w[0][j]) * t));
            }
        }
        for kind in [T, A] {
            let (c, f) = (path_statistics(&coarse, 3.0, kind).unwrap(), path_statistics(&fine, 3.0, kind).unwrap());
            assert!(close(c.length, f.length, 1e-12));
            assert!(
                close(c.integrated_cost, f.integrated_cost, 1e-9),
                "{} vs {}",
                c.integrated_cost,
                f.integrated_cost
            );
            assert!(close(c.cost_per_metre, c.integrated_cost / c.length, 1e-15));
            assert!(
                f.path_cost > 1.5 * c.path_cost,
                "{kind:?}: the node sum grows with the nodes: {} {}",
                c.path_cost,
                f.path_cost
            );
            // Against a fine midpoint rule on the same path.
            let mut reference = 0.0;
            for w in coarse.windows(2) {
                let m = 20_000;
                for k in 0..m {
                    let t = (k as f64 + 0.5) / m as f64;
                    let q: Config = std::array::from_fn(|j| w[0][j] + (w[1][j] - w[0][j]) * t);
                    reference += config_cost(&q, 3.0, kind) * edge_length(&w[0], &w[1]) / m as f64;
                }
            }
            assert!(close(c.integrated_cost, reference, 1e-9), "{kind:?}: {} vs {reference}", c.integrated_cost);
        }
    }

    #[test]
    fn degenerate_paths() {
        let s = path_statistics(&[[0.0, 0.0, 3.1, 0.0]], 3.0, T).unwrap();
        assert_eq!((s.length, s.integrated_cost), (0.0, 0.0));
        assert!(close(s.cost_per_metre, 1.0, 1e-12) && close(s.path_cost, 1.0, 1e-12));
        assert!(path_statistics(&[], 3.0, T).is_err());
        assert!(path_statistics(&[[0.0, f64::NAN, 3.0, 0.0]], 3.0, T).unwrap_err().to_string().contains("node 0"));
        assert!(path_statistics(&[[0.0, 0.0, 3.0, 0.0]], 0.0, T).is_err());
    }

    mod along_the_body {
        use super::*;
        use crate::world::body::config_of;
        use crate::world::curve::{BlendOptions, SPLITS};
        use crate::world::{Formation, Obstacle, WorldSpec};

        fn world() -> World {
            let formation = Formation {
                ideal_distance: 3.0,
                min_distance: 2.2,
                max_distance: 3.4,
                uav_radius: 0.5,
                object_width: 0.4,
            };
            let border = vec![[0.0, 0.0], [40.0, 0.0], [40.0, 20.0], [0.0, 20.0]];
            let obstacles = vec![Obstacle::Polygon(vec![[18.0, 0.0], [22.0, 0.0], [22.0, 6.0], [18.0, 6.0]])];
            World::new(WorldSpec { border, obstacles, formation }).unwrap()
        }

        #[test]
        fn a_translation_at_constant_deviation_gives_the_formula() {
            // d = 3.1 for l = 3 over 10 m: c = 1 per metre (thesis), 0.0625 closed up by 0.1 (asymmetric)
            let (lengths, cost) = straight_body_integrals(&[5.0, 10.0, 0.2, 3.1], &[13.0, 16.0, 0.2, 3.1], 3.0, T);
            assert!(close(lengths[0], 10.0, 1e-12) && close(lengths[1], 10.0, 1e-12));
            assert!(close(cost, 10.0, 1e-12), "{cost}");
            let (_, cost) = straight_body_integrals(&[5.0, 10.0, 0.2, 2.9], &[13.0, 16.0, 0.2, 2.9], 3.0, A);
            assert!(close(cost, 0.625, 1e-12), "{cost}");
        }

        #[test]
        fn a_turn_at_the_ideal_distance_costs_nothing_where_its_chord_does() {
            let (a, b) = ([10.0, 10.0, 0.0, 3.0], [11.0, 10.0, 0.8, 3.0]);
            let (_, body) = straight_body_integrals(&a, &b, 3.0, T);
            assert_eq!(body, 0.0, "d = l all along the body motion");
            let chord = segment_integrated_cost(&config_of(&a), &config_of(&b), 3.0, T);
            assert!(chord > 1e-6, "the straight 4-D chord of the same turn closes the pair up: {chord}");
        }

        #[test]
        fn integrals_of_a_stretching_turn_match_a_fine_midpoint_rule() {
            let motions = [
                BodyMotion::straight(&[10.0, 10.0, 0.0, 2.9], &[14.0, 11.0, 1.4, 3.2]),
                BodyMotion {
                    start: [10.0, 10.0, 0.0, 2.9],
                    control: [12.0, 13.0, 0.9, 3.3],
                    end: [16.0, 12.0, 1.6, 2.7],
                },
            ];
            for kind in [T, A] {
                for m in &motions {
                    let (lengths, cost) = body_motion_integrals(m, 3.0, kind);
                    let n = 200_000;
                    let (mut l1, mut l2, mut c) = (0.0, 0.0, 0.0);
                    for i in 0..n {
                        let t = (i as f64 + 0.5) / n as f64;
                        let [s1, s2] = uav_speeds(m, t);
                        l1 += s1 / n as f64;
                        l2 += s2 / n as f64;
                        c += distance_cost(m.body_at(t)[3], 3.0, kind) * (s1 + s2) / 2.0 / n as f64;
                    }
                    assert!(close(lengths[0], l1, 1e-9) && close(lengths[1], l2, 1e-9), "{lengths:?} {l1} {l2}");
                    assert!(close(cost, c, 1e-8), "{kind:?}: {cost} vs {c}");
                }
                // the straight one by both formulas
                let s = &motions[0];
                let (a, b) =
                    (straight_body_integrals(&s.start, &s.end, 3.0, kind), body_motion_integrals(s, 3.0, kind));
                assert!(close(a.1, b.1, 1e-12) && close(a.0[0], b.0[0], 1e-12));
            }
        }

        #[test]
        fn figures_of_a_path_at_the_ideal_distance_are_zero_and_its_samples_chords_are_not() {
            let w = world();
            let nodes: Vec<Config> =
                [[5.0, 10.0, 0.0, 3.0], [15.0, 10.0, 0.5, 3.0], [30.0, 12.0, 1.2, 3.0]].iter().map(config_of).collect();
            let raw = BodyCurve::of_path(&w, &nodes, SPLITS).unwrap();
            let f = curve_figures(&w, &raw, 3.0, T);
            assert_eq!((f.max_deviation, f.integrated_cost), (0.0, 0.0), "zero up to rounding is 0: {f:?}");
            assert!(close(f.path_length, raw.length(), 1e-15));
            // the pair's distance to the box (its top at y = 6) along the path, by dense sampling
            let sampled = raw
                .pieces
                .iter()
                .flat_map(|m| (0..=2000).map(move |i| m.at(i as f64 / 2000.0)))
                .map(|q| w.pair_distance(&q))
                .fold(f64::INFINITY, f64::min);
            assert!(f.min_clearance <= sampled + 1e-12 && f.min_clearance >= sampled - 1e-3, "{f:?} {sampled}");
            let blended = raw.blended(&w, 3.0, &BlendOptions::default());
            assert_eq!(curve_figures(&w, &blended, 3.0, T).max_deviation, 0.0);
            // samples along the curve every 0.2 m of path parameter: the chords between them dip below l
            let samples: Vec<Config> =
                (0..=(blended.span() / 0.2) as usize).map(|i| blended.sample(i as f64 * 0.2)).collect();
            let flown = polyline_figures(&w, &samples, 3.0, T);
            assert!(flown.max_deviation > 1e-6 && flown.max_deviation < 1e-3, "{flown:?}");
            assert!(flown.integrated_cost > 0.0);
            let chord_dip = samples.windows(2).map(|s| 3.0 - segment_min_distance(&s[0], &s[1])).fold(0.0, f64::max);
            assert!(close(flown.max_deviation, chord_dip, 1e-9));
        }

        #[test]
        fn zero_up_to_rounding() {
            let limits = rounding_limits(3.0, 40.0, T);
            assert_eq!(limits.length, 4e-11);
            assert!(limits.cost < 1e-35 && limits.cost > 0.0);
            assert_eq!(zero_if_rounding(3e-11, limits.length), 0.0);
            assert_eq!(zero_if_rounding(1e-9, limits.length), 1e-9);
            assert_eq!(zero_if_rounding(-3e-11, limits.length), 0.0);
            // a micrometre's deviation is a figure, not rounding
            assert!(distance_cost(3.0 + 1e-6, 3.0, T) > 1e6 * limits.cost);
            let path = [[0.0, 0.0, 3.0 + 1e-15, 0.0], [0.0, 1.0, 3.0, 1.0]];
            let s = path_statistics(&path, 3.0, T).unwrap();
            assert!(s.max_deviation > 0.0 && s.path_cost > 0.0);
            let r = s.without_rounding(&path, 3.0, T);
            assert_eq!((r.max_deviation, r.mean_deviation, r.path_cost, r.integrated_cost), (0.0, 0.0, 0.0, 0.0));
            assert_eq!(r.length, s.length);
        }
    }
}
