//! Samples of the pair and the kinematic expansion of §3.2.
//!
//! A sample is an *unordered* pair of UAV targets: an object centre, an orientation in [0, π) and a UAV
//! distance uniform in [min_distance, max_distance]. The planner assigns the two targets to the two UAVs by
//! whichever assignment lies nearer to the tree (two nearest-neighbour queries), so a sample never asks the
//! pair to swap ends. The goal sample (goal bias) is the ordered goal configuration itself.

use std::f64::consts::PI;

use rand::RngExt;
use rand_pcg::Pcg64Mcg;

use super::Config;

/// Where the sample's object centre is drawn.
#[derive(Debug, Clone, Copy)]
pub enum Region {
    /// Uniform over the map's bounding box (RRT, T-RRT).
    Bounds([f64; 4]),
    /// Uniform over the disc of this radius around a point (the current guiding-path point).
    Disc { center: [f64; 2], radius: f64 },
}

/// One sample: either the ordered goal, or an unordered pair given as its two assignments.
#[derive(Debug, Clone, Copy)]
pub enum Sample {
    Goal,
    Pair([Config; 2]),
}

/// Draw a pair sample in `region`.
pub fn sample_pair(rng: &mut Pcg64Mcg, region: Region, min_distance: f64, max_distance: f64) -> Sample {
    let center = match region {
        Region::Bounds([x0, y0, x1, y1]) => [x0 + (x1 - x0) * rng.random::<f64>(), y0 + (y1 - y0) * rng.random::<f64>()],
        Region::Disc { center, radius } => {
            // Uniform over the disc: radius ∝ sqrt(u).
            let r = radius * rng.random::<f64>().sqrt();
            let a = 2.0 * PI * rng.random::<f64>();
            [center[0] + r * a.cos(), center[1] + r * a.sin()]
        }
    };
    let yaw = PI * rng.random::<f64>();
    let d = min_distance + (max_distance - min_distance) * rng.random::<f64>();
    let (s, c) = yaw.sin_cos();
    let (hx, hy) = (0.5 * d * c, 0.5 * d * s);
    let a = [center[0] - hx, center[1] - hy, center[0] + hx, center[1] + hy];
    let b = [a[2], a[3], a[0], a[1]];
    Sample::Pair([a, b])
}

/// §3.2 for both UAVs at once: each UAV moves straight toward its own target by at most `step`
/// (reaching it when it is nearer than that).
#[inline]
pub fn steer(from: &Config, target: &Config, step: f64) -> Config {
    let mut out = *from;
    for k in [0, 2] {
        let dx = target[k] - from[k];
        let dy = target[k + 1] - from[k + 1];
        let len = dx.hypot(dy);
        if len <= step {
            out[k] = target[k];
            out[k + 1] = target[k + 1];
        } else {
            let f = step / len;
            out[k] = from[k] + dx * f;
            out[k + 1] = from[k + 1] + dy * f;
        }
    }
    out
}

/// The guiding path resampled at arc-length `spacing` (start and end kept, no point dropped at corners
/// closer than the spacing: every original vertex farther than `spacing` from the last kept point adds points).
pub fn resample_guide(points: &[[f64; 2]], spacing: f64) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    let Some(first) = points.first() else { return out };
    out.push(*first);
    let mut carried = 0.0; // arc length since the last kept point
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let seg = (b[0] - a[0]).hypot(b[1] - a[1]);
        if seg == 0.0 {
            continue;
        }
        let mut s = spacing - carried; // position along this segment of the next kept point
        while s <= seg {
            let f = s / seg;
            out.push([a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f]);
            s += spacing;
        }
        carried = seg - (s - spacing);
    }
    let last = *points.last().unwrap();
    if *out.last().unwrap() != last {
        out.push(last);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn steer_moves_each_uav_at_most_one_step() {
        let from = [0.0, 0.0, 3.0, 0.0];
        let q = steer(&from, &[10.0, 0.0, 3.0, 0.1], 0.25);
        assert!((q[0] - 0.25).abs() < 1e-12 && q[1] == 0.0);
        assert_eq!([q[2], q[3]], [3.0, 0.1], "a target within one step is reached");
    }

    #[test]
    fn pair_samples_lie_in_their_region_with_distances_in_range() {
        let mut rng = Pcg64Mcg::seed_from_u64(3);
        for _ in 0..1000 {
            let Sample::Pair([a, b]) =
                sample_pair(&mut rng, Region::Disc { center: [5.0, 5.0], radius: 1.0 }, 2.0, 3.0)
            else {
                panic!("pair expected")
            };
            let d = (a[2] - a[0]).hypot(a[3] - a[1]);
            assert!((2.0..=3.0).contains(&d));
            let c = [(a[0] + a[2]) / 2.0, (a[1] + a[3]) / 2.0];
            assert!((c[0] - 5.0).hypot(c[1] - 5.0) <= 1.0 + 1e-12);
            assert_eq!([a[0], a[1]], [b[2], b[3]]);
        }
    }

    #[test]
    fn guide_resampling_keeps_ends_and_spacing() {
        let g = resample_guide(&[[0.0, 0.0], [1.0, 0.0], [1.0, 2.05]], 0.5);
        assert_eq!(g[0], [0.0, 0.0]);
        assert_eq!(*g.last().unwrap(), [1.0, 2.05]);
        for w in g.windows(2) {
            let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            assert!(d <= 0.5 + 1e-9, "{d}");
        }
        assert_eq!(g.len(), 8); // 0, .5, 1 | (1,.5) (1,1) (1,1.5) (1,2) end
    }
}
