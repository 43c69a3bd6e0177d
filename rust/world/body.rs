//! The pair as a body: the object's centre `(cx, cy)`, its heading `θ` (the direction from UAV1 to UAV2) and
//! the UAV distance `d`. The one place of the formulas between body coordinates and configurations:
//!
//! `p1 = c − (d/2)·u(θ)`, `p2 = c + (d/2)·u(θ)`, with `u = (cos θ, sin θ)`.
//!
//! The trajectories move the pair in body coordinates (`BodyMotion`, a quadratic Bézier curve in
//! `(cx, cy, θ, d)`), so a pair at the ideal distance at both ends of a motion stays exactly at it in between,
//! whatever it turns: a straight motion in `(x1, y1, x2, y2)` between two configurations at distance l that
//! differ in heading brings the UAVs closer (the chord of the turn). Headings along a path are unwrapped
//! (`bodies_of_path`): consecutive headings differ by at most π, so a motion turns the short way.

use super::{uav_distance, Config};

/// Body coordinates of the pair: `cx, cy, θ (rad), d (m)`.
pub type Body = [f64; 4];

/// The configuration `(x1, y1, x2, y2)` of body coordinates `b`.
#[inline]
pub fn config_of(b: &Body) -> Config {
    let (sin, cos) = b[2].sin_cos();
    let half = b[3] / 2.0;
    [b[0] - half * cos, b[1] - half * sin, b[0] + half * cos, b[1] + half * sin]
}

/// Body coordinates of configuration `q`, the heading in (−π, π].
#[inline]
pub fn body_of(q: &Config) -> Body {
    [(q[0] + q[2]) / 2.0, (q[1] + q[3]) / 2.0, (q[3] - q[1]).atan2(q[2] - q[0]), uav_distance(q)]
}

/// Body coordinates of every configuration of a path, the headings unwrapped: each differs from the one
/// before by at most π (by the turn between them, taken the short way).
pub fn bodies_of_path(path: &[Config]) -> Vec<Body> {
    let mut out: Vec<Body> = Vec::with_capacity(path.len());
    for q in path {
        let mut b = body_of(q);
        if let Some(prev) = out.last() {
            let turn = b[2] - prev[2];
            b[2] = prev[2] + (turn - std::f64::consts::TAU * (turn / std::f64::consts::TAU).round());
        }
        out.push(b);
    }
    out
}

fn lerp(a: &Body, b: &Body, t: f64) -> Body {
    std::array::from_fn(|i| a[i] + (b[i] - a[i]) * t)
}

/// The pair moving along a quadratic Bézier curve in body coordinates:
/// `b(t) = (1 − t)²·start + 2t(1 − t)·control + t²·end`, t in [0, 1], each configuration `config_of(b(t))`. A
/// straight motion in body coordinates is the curve whose control point is the midpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyMotion {
    pub start: Body,
    pub control: Body,
    pub end: Body,
}

impl BodyMotion {
    /// The straight motion `a -> b` in body coordinates as a curve: the midpoint `(a + b) / 2` as control point.
    pub fn straight(a: &Body, b: &Body) -> BodyMotion {
        BodyMotion { start: *a, control: std::array::from_fn(|i| (a[i] + b[i]) / 2.0), end: *b }
    }

    /// Body coordinates at parameter `t` (de Casteljau; exactly the ends at 0 and 1).
    pub fn body_at(&self, t: f64) -> Body {
        lerp(&lerp(&self.start, &self.control, t), &lerp(&self.control, &self.end, t), t)
    }

    /// The configuration at parameter `t`.
    pub fn at(&self, t: f64) -> Config {
        config_of(&self.body_at(t))
    }

    /// The part of the curve between parameters `t0` and `t1`, again a quadratic Bézier (blossoming).
    pub fn piece(&self, t0: f64, t1: f64) -> BodyMotion {
        let blossom =
            |u: f64, v: f64| lerp(&lerp(&self.start, &self.control, u), &lerp(&self.control, &self.end, u), v);
        BodyMotion { start: self.body_at(t0), control: blossom(t0, t1), end: self.body_at(t1) }
    }

    /// `b'(t)` (affine in t) and `b''` (constant).
    fn body_derivatives(&self, t: f64) -> (Body, Body) {
        let (p0, p1, p2) = (&self.start, &self.control, &self.end);
        let first = std::array::from_fn(|i| 2.0 * ((1.0 - t) * (p1[i] - p0[i]) + t * (p2[i] - p1[i])));
        let second = std::array::from_fn(|i| 2.0 * (p2[i] - 2.0 * p1[i] + p0[i]));
        (first, second)
    }

    /// The configuration at `t` and its first and second derivatives with respect to t. With
    /// `w = d·u(θ)` (the UAV1→UAV2 vector), `u' = θ'·n`, `n' = −θ'·u` (`n = (−sin θ, cos θ)`):
    /// `w' = d'·u + d·θ'·n`, `w'' = (d'' − d·θ'²)·u + (2d'·θ' + d·θ'')·n`, and `p_{1,2} = c ∓ w/2`.
    pub fn derivatives(&self, t: f64) -> [Config; 3] {
        let b = self.body_at(t);
        let (db, ddb) = self.body_derivatives(t);
        let (sin, cos) = b[2].sin_cos();
        let (u, n) = ([cos, sin], [-sin, cos]);
        let (d, dd, ddd) = (b[3], db[3], ddb[3]);
        let (th, thh) = (db[2], ddb[2]);
        let w1: [f64; 2] = std::array::from_fn(|i| dd * u[i] + d * th * n[i]);
        let w2: [f64; 2] = std::array::from_fn(|i| (ddd - d * th * th) * u[i] + (2.0 * dd * th + d * thh) * n[i]);
        let pair =
            |c: [f64; 2], w: [f64; 2]| [c[0] - w[0] / 2.0, c[1] - w[1] / 2.0, c[0] + w[0] / 2.0, c[1] + w[1] / 2.0];
        [config_of(&b), pair([db[0], db[1]], w1), pair([ddb[0], ddb[1]], w2)]
    }

    /// The smallest and the largest UAV distance along the curve, exact: `d(t)` is a quadratic Bézier in one
    /// dimension, so its extremes are at the ends or at the one stationary point.
    pub fn distance_range(&self) -> (f64, f64) {
        let (d0, d1, d2) = (self.start[3], self.control[3], self.end[3]);
        let (mut lo, mut hi) = (d0.min(d2), d0.max(d2));
        let curvature = d0 - 2.0 * d1 + d2;
        if curvature != 0.0 {
            let t = (d0 - d1) / curvature;
            if t > 0.0 && t < 1.0 {
                let d = self.body_at(t)[3];
                lo = lo.min(d);
                hi = hi.max(d);
            }
        }
        (lo, hi)
    }

    /// An upper bound on how fast (metres per unit t) any point of the pair moves along the curve, given the
    /// largest UAV distance `d_max` along it. A point of the object rectangle is `c + α(d/2)·u + σ·n`
    /// (|α| <= 1, |σ| <= w/2), moving at `c' + α(d'/2)·u + θ'·(α(d/2)·n − σ·u)`: at most
    /// `|c'| + |d'|/2 + |θ'|·√((d/2)² + (w/2)²)`; a UAV disc translates with its centre `c ∓ (d/2)·u`, slower.
    /// `b'` is affine in t, so `|c'|`, `|θ'|` and `|d'|` are largest at an end.
    pub fn speed_bound(&self, object_width: f64, d_max: f64) -> f64 {
        let ends = [self.body_derivatives(0.0).0, self.body_derivatives(1.0).0];
        let centre = ends.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
        let turn = ends.iter().map(|v| v[2].abs()).fold(0.0, f64::max);
        let stretch = ends.iter().map(|v| v[3].abs()).fold(0.0, f64::max);
        centre + stretch / 2.0 + turn * (d_max / 2.0).hypot(object_width / 2.0)
    }
}
