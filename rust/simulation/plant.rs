//! The UAV's own side, as far as the trackers see it: the feedback controller below the tracker that follows the
//! tracker's model state (position, velocity and acceleration feed-forward, position-error integral), the
//! thrust it commands with its lagged response and limits, and the wind with gusts around it. Its motion (mass,
//! gravity, drag, the strings to the object, its floor) is `super::mechanics`, stepped by `super::pair`.
//!
//! Per axis, with `c` the command, `p`, `v` the UAV's position and velocity and `w` the air velocity:
//! a_cmd = c.a + kp (c.p − p) + kd (c.v − v) + ki ∫(c.p − p), then limited: the thrust `mass · (a_cmd + g ẑ)`
//! points up (a_cmd,z ≥ −g), tilts at most `max_tilt_deg` from the vertical and stays within
//! `thrust_to_weight · mass · g` (altitude first: the horizontal part gets what the vertical part leaves);
//! da/dt = (a_cmd − a) / response_time (attitude and rotor dynamics). The thrust `mass · (a + g ẑ)`, gravity,
//! the drag `−mass · drag · (v − w)` and the strings move the UAV (`mechanics`). Without a load the UAV flies
//! exactly dv/dt = a − drag·(v − w): the controller's model. Gusts: an Ornstein–Uhlenbeck process per
//! horizontal axis (standard deviation `gust`, correlation time `gust_time`), seeded.

use rand::RngExt;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

use crate::params::{typed_params, Range};
use crate::CoreError;

use super::load::G;

typed_params! {
    /// The UAV's dynamics and its feedback controller; `Default` gives the documented defaults.
    pub struct PlantParams("plant parameter") {
        /// Integration step (s).
        integration_step: f64 = 0.005, Range::closed(1e-4, 0.1);
        /// Time constant of the achieved acceleration: attitude and thrust dynamics (s).
        response_time: f64 = 0.12, Range::above(0.0);
        /// Linear drag per unit mass (1/s).
        drag: f64 = 0.25, Range::at_least(0.0);
        /// Position gain of the controller (1/s²).
        position_gain: f64 = 8.0, Range::above(0.0);
        /// Velocity gain of the controller (1/s).
        velocity_gain: f64 = 5.0, Range::above(0.0);
        /// Gain of the position-error integral (1/s³): with the position and velocity gains the loop's poles sit at
        /// −1, −2, −2 (1/s; the thrust's lag aside), so a load's pull is cancelled within a few seconds.
        integral_gain: f64 = 4.0, Range::at_least(0.0);
        /// The position-error integral is clipped to this per axis (m·s): with the gain, the steady force per unit
        /// mass it can cancel (a load's pull, wind).
        integral_limit: f64 = 5.0, Range::at_least(0.0);
        /// Largest tilt of the thrust from the vertical (degrees).
        max_tilt_deg: f64 = 60.0, Range::half_open(1.0, 90.0);
        /// The UAV's mass with its gripper (kg): what its thrust is tuned for.
        mass: f64 = 3.0, Range::above(0.0);
        /// Largest thrust over the UAV's weight (mass · g).
        thrust_to_weight: f64 = 2.0, Range::above(1.0);
        /// Height of the UAV's centre over its landing gear's feet (m): its lowest altitude over a surface.
        landing_height: f64 = 0.15, Range::at_least(0.0);
    }
}

typed_params! {
    /// Mean horizontal wind and gusts (an Ornstein–Uhlenbeck process per horizontal axis).
    pub struct Wind("wind parameter") {
        /// Mean wind along x (m/s).
        mean_x: f64 = 0.0, Range::closed(-100.0, 100.0);
        /// Mean wind along y (m/s).
        mean_y: f64 = 0.0, Range::closed(-100.0, 100.0);
        /// Standard deviation of the gust velocity per horizontal axis (m/s).
        gust: f64 = 0.0, Range::closed(0.0, 100.0);
        /// Correlation time of the gusts (s).
        gust_time: f64 = 2.0, Range::above(0.0);
    }
}

/// What the tracker commands: its model state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub acceleration: [f64; 3],
}

/// A standard normal draw (Box–Muller; the generator is a named, reproducible one).
fn normal(rng: &mut Pcg64Mcg) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// One UAV's controller, thrust and air.
#[derive(Debug, Clone)]
pub struct Plant {
    pub params: PlantParams,
    wind: Wind,
    rng: Pcg64Mcg,
    /// The acceleration its thrust gives the UAV's nominal mass, gravity aside (the lagged response).
    pub acceleration: [f64; 3],
    integral: [f64; 3],
    gust: [f64; 2],
}

impl Plant {
    /// A UAV hovering with no load. `seed` seeds its gusts.
    pub fn new(params: PlantParams, wind: Wind, seed: u64) -> Result<Plant, CoreError> {
        params.validate()?;
        wind.validate()?;
        Ok(Plant {
            params,
            wind,
            rng: Pcg64Mcg::seed_from_u64(seed),
            acceleration: [0.0; 3],
            integral: [0.0; 3],
            gust: [0.0; 2],
        })
    }

    /// The air velocity at the UAV now.
    pub fn air(&self) -> [f64; 3] {
        [self.wind.mean_x + self.gust[0], self.wind.mean_y + self.gust[1], 0.0]
    }

    /// The mean wind (gusts aside).
    pub fn mean_air(&self) -> [f64; 3] {
        [self.wind.mean_x, self.wind.mean_y, 0.0]
    }

    /// The thrust vector now (N).
    pub fn thrust(&self) -> [f64; 3] {
        let m = self.params.mass;
        [m * self.acceleration[0], m * self.acceleration[1], m * (self.acceleration[2] + G)]
    }

    /// The largest thrust (N).
    pub fn max_thrust(&self) -> f64 {
        self.params.thrust_to_weight * self.params.mass * G
    }

    /// Moves the gusts on by `h` seconds.
    pub fn blow(&mut self, h: f64) {
        if self.wind.gust > 0.0 {
            let decay = (-h / self.wind.gust_time).exp();
            let spread = self.wind.gust * (1.0 - decay * decay).sqrt();
            for g in self.gust.iter_mut() {
                *g = *g * decay + spread * normal(&mut self.rng);
            }
        }
    }

    /// The controller's demand for the UAV at `position`, `velocity` following `command`, limited as the thrust
    /// allows; the position-error integral moves on by `h` (not along z while the UAV rests on its floor).
    fn demand(&mut self, command: &Command, position: [f64; 3], velocity: [f64; 3], resting: bool, h: f64) -> [f64; 3] {
        let p = &self.params;
        let mut demand = [0.0; 3];
        for (i, d) in demand.iter_mut().enumerate() {
            let error = command.position[i] - position[i];
            if !(resting && i == 2) {
                self.integral[i] = (self.integral[i] + error * h).clamp(-p.integral_limit, p.integral_limit);
            }
            *d = command.acceleration[i]
                + p.position_gain * error
                + p.velocity_gain * (command.velocity[i] - velocity[i])
                + p.integral_gain * self.integral[i];
        }
        limit_thrust(demand, p.thrust_to_weight, p.max_tilt_deg)
    }

    /// One integration step: the gusts, the controller, the thrust's lagged response. Returns the force on the
    /// UAV besides gravity and its links (N): thrust and drag, for a UAV at `position`, `velocity`.
    pub fn actuate(
        &mut self,
        command: &Command,
        position: [f64; 3],
        velocity: [f64; 3],
        resting: bool,
        h: f64,
    ) -> [f64; 3] {
        self.blow(h);
        let demand = self.demand(command, position, velocity, resting, h);
        for (a, d) in self.acceleration.iter_mut().zip(demand) {
            *a += (d - *a) * h / self.params.response_time;
        }
        if resting {
            self.acceleration[2] = self.acceleration[2].max(0.0);
        }
        let air = self.air();
        let thrust = self.thrust();
        let m = self.params.mass;
        [0, 1, 2].map(|i| thrust[i] - m * self.params.drag * (velocity[i] - air[i]))
    }

    /// Settles the controller on a steady load: its thrust already gives the acceleration `a` (per nominal mass,
    /// gravity aside) and its integral holds it at zero position error (within the integral's limit).
    pub fn settle(&mut self, a: [f64; 3]) {
        let p = &self.params;
        for (integral, a) in self.integral.iter_mut().zip(a) {
            *integral = if p.integral_gain > 0.0 {
                (a / p.integral_gain).clamp(-p.integral_limit, p.integral_limit)
            } else {
                0.0
            };
        }
        self.acceleration = limit_thrust(a, p.thrust_to_weight, p.max_tilt_deg);
    }
}

/// `demand` (acceleration per unit mass, gravity aside) limited so that the thrust `demand + g ẑ` points up, tilts
/// at most `max_tilt_deg` and stays within `thrust_to_weight · g`: the vertical part first, the horizontal part
/// scaled down to what remains.
pub fn limit_thrust(demand: [f64; 3], thrust_to_weight: f64, max_tilt_deg: f64) -> [f64; 3] {
    let top = thrust_to_weight * G;
    let vertical = (demand[2] + G).clamp(0.0, top);
    let horizontal = demand[0].hypot(demand[1]);
    let room = (vertical * max_tilt_deg.to_radians().tan()).min((top * top - vertical * vertical).max(0.0).sqrt());
    let scale = if horizontal > room { room / horizontal } else { 1.0 };
    [demand[0] * scale, demand[1] * scale, vertical - G]
}
