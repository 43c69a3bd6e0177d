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
}
