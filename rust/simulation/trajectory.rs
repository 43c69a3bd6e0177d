//! A tracker's trajectory: setpoints `x y z` every `dt` seconds, sampled by linear interpolation and held at
//! its ends (before the first setpoint the reference is the first one, after the last the last one, as the
//! MRS trajectory tracking holds the end).

use crate::CoreError;

/// How fast a tracker's trajectory time runs from now on (the setpoint handshake's time scaling, docs/simulation.md
/// "Time scaling"): `rate` trajectory seconds per second now, growing by 1 / `ramp` per second up to 1 (`ramp` 0:
/// the rate stays where it is). The tracker samples its horizon at the trajectory times this predicts, so that its
/// reference starts from rest as the trajectory time will, instead of the trajectory flown at full rate ahead of a
/// slow time (which swings a hanging load as if the pair started at once).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeScaling {
    rate: f64,
    ramp: f64,
}

impl TimeScaling {
    /// The trajectory flown as planned: one trajectory second per second.
    pub const PLANNED: TimeScaling = TimeScaling { rate: 1.0, ramp: 0.0 };

    /// `rate` within 0..=1, `ramp` a non-negative number of seconds.
    pub fn new(rate: f64, ramp: f64) -> Result<TimeScaling, CoreError> {
        if !(0.0..=1.0).contains(&rate) {
            return Err(CoreError::InvalidInput(format!("the trajectory time's rate must be within 0..1, got {rate}")));
        }
        if !(ramp.is_finite() && ramp >= 0.0) {
            return Err(CoreError::InvalidInput(format!("the time scaling's ramp must be >= 0 s, got {ramp}")));
        }
        Ok(TimeScaling { rate, ramp })
    }

    /// Trajectory time gone by `after` seconds from now: the integral of the rate, linear up to 1, then 1.
    pub fn advance(&self, after: f64) -> f64 {
        if self.ramp <= 0.0 || self.rate >= 1.0 {
            return self.rate * after;
        }
        let slope = 1.0 / self.ramp;
        let full = (1.0 - self.rate) * self.ramp; // seconds until the rate reaches 1
        if after <= full {
            self.rate * after + 0.5 * slope * after * after
        } else {
            self.rate * full + 0.5 * slope * full * full + (after - full)
        }
    }
}

#[derive(Debug, Clone)]
pub struct Trajectory {
    dt: f64,
    points: Vec<[f64; 3]>,
}

impl Trajectory {
    /// At least one setpoint, all finite, `dt > 0`.
    pub fn new(dt: f64, points: Vec<[f64; 3]>) -> Result<Trajectory, CoreError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(CoreError::InvalidInput(format!("trajectory dt must be positive, got {dt}")));
        }
        if points.is_empty() {
            return Err(CoreError::InvalidInput("a trajectory needs at least one setpoint".into()));
        }
        if let Some(i) = points.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
            return Err(CoreError::InvalidInput(format!("trajectory setpoint {i} is not finite")));
        }
        Ok(Trajectory { dt, points })
    }

    /// A trajectory that holds one point (hover).
    pub fn hold(dt: f64, point: [f64; 3]) -> Result<Trajectory, CoreError> {
        Trajectory::new(dt, vec![point])
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Time of the last setpoint.
    pub fn duration(&self) -> f64 {
        (self.points.len() - 1) as f64 * self.dt
    }

    pub fn point(&self, index: usize) -> [f64; 3] {
        self.points[index.min(self.points.len() - 1)]
    }

    /// The reference at trajectory time `tau` (seconds from the first setpoint).
    pub fn sample(&self, tau: f64) -> [f64; 3] {
        let last = self.points.len() - 1;
        let s = tau / self.dt;
        if s <= 0.0 || last == 0 {
            return self.points[0];
        }
        if s >= last as f64 {
            return self.points[last];
        }
        let i = s.floor() as usize;
        let f = s - i as f64;
        let (a, b) = (self.points[i], self.points[i + 1]);
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])]
    }
}
