//! Continuous checks of the pair's motions.
//!
//! Motion is checked by conservative advancement: at a configuration whose parts are `δ` away from every
//! obstacle, no point of the pair can reach an obstacle before it has moved `δ`, and along a straight
//! motion in (x1, y1, x2, y2) no point of the pair moves faster than `V` (see `motion_speed_bound`). So the
//! motion is advanced by `δ / V`, and a collision can never fall between two checks.
//!
//! Curved motions (`BezierMotion` in configuration space, `body::BodyMotion` in body coordinates) are checked
//! the same way, each with its exact UAV-distance range and its own speed bound.

use super::spec::{length, lerp, Config};
use super::{BezierMotion, World};

/// Below this clearance a motion counts as touching an obstacle (metres).
pub const CONTACT_TOLERANCE: f64 = 1e-9;
/// A motion that needs more conservative-advancement steps than this is reported infeasible (it grazes an
/// obstacle so closely that it could not be flown anyway); a safe answer, never a wrong "feasible".
pub const MAX_ADVANCEMENT_STEPS: usize = 100_000;
/// A motion that would take more advancement steps than this at its start's clearance is probed first
/// (`World::probe_finds_contact`).
const PROBE_ABOVE_STEPS: f64 = 4.0;
/// At most this many probes along one motion (t = 1/2, 1/4, 3/4, … down to sixteenths).
const MAX_PROBES: usize = 15;

impl World {
    /// Whether every configuration on the straight segment `a -> b` is feasible, checked continuously
    /// (conservative advancement, see the module documentation).
    pub fn motion_feasible(&self, a: &Config, b: &Config) -> bool {
        self.config_feasible(a) && self.motion_feasible_from_feasible(a, b)
    }

    /// `motion_feasible` for a start `a` already known to be feasible (a planner's tree node): the same
    /// answer without checking `a` again. Given an infeasible `a` the answer may be wrong.
    pub fn motion_feasible_from_feasible(&self, a: &Config, b: &Config) -> bool {
        if !self.config_feasible(b) {
            return false;
        }
        let Some(speed) = self.motion_speed_bound(a, b) else {
            return false;
        };
        self.advance(|t| lerp(a, b, t), speed)
    }

    /// Whether every configuration on the curved motion `motion` is feasible, checked continuously: both ends,
    /// the UAV distance along the whole curve (exact extremes), and conservative advancement with the curve's
    /// speed bound (see `BezierMotion::speed_bound`).
    pub fn bezier_motion_feasible(&self, motion: &BezierMotion) -> bool {
        if !(self.config_feasible(&motion.start) && self.config_feasible(&motion.end)) {
            return false;
        }
        if !motion.control.iter().all(|v| v.is_finite()) {
            return false;
        }
        let (d_min, d_max) = motion.distance_range();
        if !(d_min >= self.formation.min_distance && d_max <= self.formation.max_distance) {
            return false;
        }
        self.advance(|t| motion.at(t), motion.speed_bound(self.formation.object_width, d_min))
    }

    /// Whether every configuration on the motion `motion` in body coordinates (`body::BodyMotion`: centre,
    /// heading and UAV distance along a quadratic Bézier) is feasible, checked continuously like
    /// `bezier_motion_feasible`: both ends, the exact UAV distance range, conservative advancement with the
    /// motion's speed bound.
    pub fn body_motion_feasible(&self, motion: &super::body::BodyMotion) -> bool {
        let ends = [motion.start, motion.control, motion.end];
        if !ends.iter().flatten().all(|v| v.is_finite()) {
            return false;
        }
        if !(self.config_feasible(&motion.at(0.0)) && self.config_feasible(&motion.at(1.0))) {
            return false;
        }
        let (d_min, d_max) = motion.distance_range();
        if !(d_min >= self.formation.min_distance && d_max <= self.formation.max_distance) {
            return false;
        }
        self.advance(|t| motion.at(t), motion.speed_bound(self.formation.object_width, d_max))
    }

    /// Conservative advancement along `at(t)`, t from 0 to 1, for a motion on which no point of the pair moves
    /// faster than `speed` metres per unit t: at a configuration whose parts are `δ` away from everything, no
    /// point can reach an obstacle within the next `δ / speed` of t. The end `at(1)` is checked by the caller.
    fn advance(&self, at: impl Fn(f64) -> Config, speed: f64) -> bool {
        if speed == 0.0 {
            return true;
        }
        // With a margin the pair must stay `margin(q)` away, and the margin itself changes by at most `slope` per
        // metre the pair moves (`world::margin`): the step shrinks by `1 + slope`. `gap` is the clearance beyond
        // the margin (the clearance itself without one).
        let with_margin = !self.margin.is_zero();
        let step_speed = speed * (1.0 + self.margin.slope());
        let gap = |q: Config| {
            let mu = if with_margin { self.margin.at(&q) } else { 0.0 };
            self.pair_clearance(&q, mu) - mu
        };
        let mut clearance = gap(at(0.0));
        if clearance <= CONTACT_TOLERANCE {
            return false;
        }
        if self.probe_finds_contact(&at, &gap, step_speed / clearance) {
            return false;
        }
        let mut t = 0.0;
        for _ in 0..MAX_ADVANCEMENT_STEPS {
            t += clearance / step_speed;
            if t >= 1.0 {
                return true;
            }
            clearance = gap(at(t));
            if clearance <= CONTACT_TOLERANCE {
                return false;
            }
        }
        false
    }

    /// Whether one of a few configurations spread along a motion (t = 1/2, 1/4, 3/4, 1/8, …) touches an
    /// obstacle: a quick "infeasible" for a long motion that cuts through one, which conservative advancement
    /// would only reach after many ever shorter steps as it closes in on the contact. `steps` is the number of
    /// advancement steps the motion would take at its start's clearance; below `PROBE_ABOVE_STEPS` nothing is
    /// probed (a planner's short steps). The answer never changes: a configuration at clearance 0 is one that
    /// advancement cannot step past (every point inside a step has a positive clearance), so it would end in
    /// "infeasible" too. `gap` is the clearance beyond the world's margin (`advance`), so with a margin a probe
    /// inside it ends the check as surely.
    fn probe_finds_contact(&self, at: &impl Fn(f64) -> Config, gap: &impl Fn(Config) -> f64, steps: f64) -> bool {
        if steps <= PROBE_ABOVE_STEPS {
            return false;
        }
        let probes = (steps as usize).min(MAX_PROBES);
        let mut done = 0;
        let mut denominator = 2usize;
        while done < probes {
            for numerator in (1..denominator).step_by(2) {
                if done == probes {
                    break;
                }
                if gap(at(numerator as f64 / denominator as f64)) <= 0.0 {
                    return true;
                }
                done += 1;
            }
            denominator *= 2;
        }
        false
    }

    /// An upper bound on how fast (metres per unit of the motion parameter) any point of the pair moves
    /// along `a -> b`, or `None` when the UAV distance leaves its bounds in between. The distance is the
    /// norm of an affine function of t, so it is convex: its maximum is at an end (checked by the caller)
    /// and its minimum is found in closed form. A point of the rectangle is `p1 + u·v + s·n`, u in [0, 1],
    /// |s| <= w/2, moving at most `max(|Δp1|, |Δp2|) + (w/2)·|Δv| / d_min`; the discs move with their
    /// centres.
    pub(super) fn motion_speed_bound(&self, a: &Config, b: &Config) -> Option<f64> {
        let dp1 = length(b[0] - a[0], b[1] - a[1]);
        let dp2 = length(b[2] - a[2], b[3] - a[3]);
        let (d_min, turn) = segment_min_distance_and_turn(a, b);
        if d_min < self.formation.min_distance {
            return None;
        }
        Some(dp1.max(dp2) + self.formation.object_width / 2.0 * turn / d_min)
    }
}

/// The smallest UAV distance anywhere on the straight motion `a -> b`, exactly: the UAV1→UAV2 vector is affine
/// in the motion parameter, `v0 + t·Δv`, so its norm is convex with its minimum at
/// `t = clamp(−(v0·Δv)/|Δv|², 0, 1)`. The largest is at an end. (`dualcarry._core.segment_distance_range` gives
/// both to Python.)
pub fn segment_min_distance(a: &Config, b: &Config) -> f64 {
    segment_min_distance_and_turn(a, b).0
}

/// [`segment_min_distance`] and `|Δv|`, how much the UAV1→UAV2 vector changes along the motion.
#[inline]
fn segment_min_distance_and_turn(a: &Config, b: &Config) -> (f64, f64) {
    let v0 = [a[2] - a[0], a[3] - a[1]];
    let dv = [(b[2] - b[0]) - v0[0], (b[3] - b[1]) - v0[1]];
    let dv2 = dv[0] * dv[0] + dv[1] * dv[1];
    let t_min = if dv2 > 0.0 { (-(v0[0] * dv[0] + v0[1] * dv[1]) / dv2).clamp(0.0, 1.0) } else { 0.0 };
    (length(v0[0] + t_min * dv[0], v0[1] + t_min * dv[1]), dv2.sqrt())
}
