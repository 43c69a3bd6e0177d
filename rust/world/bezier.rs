//! The pair on a quadratic Bézier curve in configuration space (x1, y1, x2, y2), what the trajectories'
//! corner blends in configuration space are: the derivative of a quadratic Bézier is affine in the curve
//! parameter, so every speed is largest at an end of the curve, and the UAV distance is the norm of a
//! quadratic Bézier, whose extremes are found exactly (`BezierMotion::distance_range`).

use super::spec::{length, lerp, uav_distance, Config};

/// The pair moving along a quadratic Bézier curve in configuration space:
/// `q(t) = (1 − t)²·start + 2t(1 − t)·control + t²·end`, t in [0, 1]. Each UAV's centre then moves on the
/// quadratic Bézier of its own coordinates, and the UAV1→UAV2 vector `r(t)` on the Bézier of the control
/// points' vectors. A straight motion is the curve whose control point is the midpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BezierMotion {
    pub start: Config,
    pub control: Config,
    pub end: Config,
}

/// The UAV1→UAV2 vector of a configuration.
fn relative(q: &Config) -> [f64; 2] {
    [q[2] - q[0], q[3] - q[1]]
}

impl BezierMotion {
    /// The straight motion `a -> b` as a curve.
    pub fn straight(a: &Config, b: &Config) -> BezierMotion {
        BezierMotion { start: *a, control: lerp(a, b, 0.5), end: *b }
    }

    /// The configuration at parameter `t` (de Casteljau).
    pub fn at(&self, t: f64) -> Config {
        lerp(&lerp(&self.start, &self.control, t), &lerp(&self.control, &self.end, t), t)
    }

    /// The part of the curve between parameters `t0` and `t1`, again a quadratic Bézier (blossoming).
    pub fn piece(&self, t0: f64, t1: f64) -> BezierMotion {
        let blossom =
            |u: f64, v: f64| lerp(&lerp(&self.start, &self.control, u), &lerp(&self.control, &self.end, u), v);
        BezierMotion { start: self.at(t0), control: blossom(t0, t1), end: self.at(t1) }
    }

    /// The smallest and the largest UAV distance along the curve, exact up to rounding. `r(t)` is a quadratic
    /// Bézier, so `g(t) = r·r'` (half the derivative of d²) is a cubic; its own derivative is a quadratic
    /// solved in closed form, which splits [0, 1] into at most three pieces on which `g` is monotone, and a
    /// sign change of `g` on a piece is bisected to the last bit. The extremes of d are at the ends or there.
    pub fn distance_range(&self) -> (f64, f64) {
        let (r0, r1, r2) = (relative(&self.start), relative(&self.control), relative(&self.end));
        let dot = |u: [f64; 2], v: [f64; 2]| u[0] * v[0] + u[1] * v[1];
        // r(t) = A t² + B t + C
        let a = [r0[0] - 2.0 * r1[0] + r2[0], r0[1] - 2.0 * r1[1] + r2[1]];
        let b = [2.0 * (r1[0] - r0[0]), 2.0 * (r1[1] - r0[1])];
        let c = r0;
        let g = |t: f64| {
            let r = [(a[0] * t + b[0]) * t + c[0], (a[1] * t + b[1]) * t + c[1]];
            let dr = [2.0 * a[0] * t + b[0], 2.0 * a[1] * t + b[1]];
            dot(r, dr)
        };
        let mut cuts = vec![0.0];
        cuts.extend(unit_quadratic_roots(6.0 * dot(a, a), 6.0 * dot(a, b), dot(b, b) + 2.0 * dot(a, c)));
        cuts.push(1.0);
        let mut candidates = vec![0.0, 1.0];
        for w in cuts.windows(2) {
            let (mut lo, mut hi) = (w[0], w[1]);
            let (g_lo, g_hi) = (g(lo), g(hi));
            if g_lo == 0.0 {
                candidates.push(lo);
            }
            if !(g_lo < 0.0 && g_hi > 0.0 || g_lo > 0.0 && g_hi < 0.0) {
                continue;
            }
            let rising = g_lo < 0.0;
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if (g(mid) < 0.0) == rising {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            candidates.extend([lo, hi]);
        }
        candidates
            .iter()
            .map(|&t| uav_distance(&self.at(t)))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| (lo.min(d), hi.max(d)))
    }

    /// An upper bound on how fast (metres per unit t) any point of the pair moves along the curve, given a
    /// lower bound `d_min` on the UAV distance along it. `q'(t) = 2((1 − t)(control − start) + t(end − control))`
    /// is affine in t, so the norm of each UAV's velocity and of `r'(t)` is convex and largest at an end. A
    /// point of the rectangle is `p1 + u·r + s·n` (u in [0, 1], |s| <= w/2, n the unit normal of r), moving at
    /// `(1 − u)·p1' + u·p2' + s·n'` with `|n'| <= |r'| / |r|`: at most `max |p_i'| + (w/2)·max |r'| / d_min`. The
    /// UAV discs translate with their centres.
    pub fn speed_bound(&self, object_width: f64, d_min: f64) -> f64 {
        let legs = [(self.start, self.control), (self.control, self.end)];
        let mut uav: f64 = 0.0;
        let mut turn: f64 = 0.0;
        for (p, q) in &legs {
            uav = uav.max(2.0 * length(q[0] - p[0], q[1] - p[1])).max(2.0 * length(q[2] - p[2], q[3] - p[3]));
            let (rp, rq) = (relative(p), relative(q));
            turn = turn.max(2.0 * length(rq[0] - rp[0], rq[1] - rp[1]));
        }
        uav + object_width / 2.0 * turn / d_min
    }
}

/// The roots of `a t² + b t + c` strictly inside (0, 1), in increasing order (numerically stable form).
pub(crate) fn unit_quadratic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    let mut roots = Vec::with_capacity(2);
    if a == 0.0 {
        if b != 0.0 {
            roots.push(-c / b);
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let q = -0.5 * (b + b.signum() * disc.sqrt());
            roots.push(q / a);
            if q != 0.0 {
                roots.push(c / q);
            }
        }
    }
    roots.retain(|t| *t > 0.0 && *t < 1.0);
    roots.sort_by(f64::total_cmp);
    roots
}
