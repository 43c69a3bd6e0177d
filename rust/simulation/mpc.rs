//! The MPC tracker of one UAV, in the manner of the MRS UAV system's MpcTracker (Baca et al., IROS 2018, the
//! thesis's reference \[36\]): the axes x, y, z are decoupled 1-D problems, each a quadratic program solved by
//! OSQP at every control step, warm-started from the previous solution.
//!
//! Model per axis (the 2018 form): states position, velocity, acceleration; input jerk; the exact
//! discretisation of a triple integrator over each step. Horizon: `horizon_steps` steps, the first one the
//! control period, every other one `horizon_step` (0.2 s, the trajectories' dt): 0.05 s + 39 × 0.2 s ≈ 7.85 s
//! ahead at 20 Hz. Reference: the trajectory sampled at the time of each predicted state (position only; the
//! velocity and acceleration references are zero, so their weights act as damping, as in MRS). Box constraints
//! on velocity and acceleration at every predicted state and on the jerk input.
//!
//! The tracker integrates its own model with the first step of each solution: that model state (position,
//! velocity, acceleration) is the command the UAV's feedback controller follows, never the odometry.
//!
//! The QP is sparse (states and inputs both variables, the dynamics as equality rows), written in positions
//! relative to the current model position so that OSQP's relative tolerance does not grow with the map's
//! coordinates. Only `q` and the bounds change between steps: OSQP factors the KKT matrix once.

use osqp::{CscMatrix, Problem, Settings, Status};

use super::trajectory::{TimeScaling, Trajectory};
use crate::params::{typed_params, Range};
use crate::CoreError;

/// States per axis: position, velocity, acceleration.
pub const STATES: usize = 3;

/// Unit of the QP's position variables, m.
const POSITION_SCALE: f64 = 10.0;

/// Box limits of one axis (symmetric).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisLimits {
    pub speed: f64,
    pub acceleration: f64,
    pub jerk: f64,
}

typed_params! {
    /// Everything that defines the tracker; `Default` gives the documented defaults (docs/simulation.md).
    pub struct MpcParams("tracker parameter") {
        /// Seconds between two solves (the rate is its inverse), also the horizon's first step.
        control_period: f64 = 0.05, Range::closed(0.001, 1.0);
        /// Predicted states in the horizon.
        horizon_steps: usize = 40, Range::closed(2.0, 1000.0);
        /// Every horizon step after the first (the trajectories' dt).
        horizon_step: f64 = 0.2, Range::above(0.0);
        /// Weight of the position error at every predicted state.
        position_weight: f64 = 5000.0, Range::above(0.0);
        /// Weight of the predicted velocity (MRS: 0, the velocity is free).
        velocity_weight: f64 = 0.0, Range::at_least(0.0);
        /// Weight of the predicted acceleration (damping).
        acceleration_weight: f64 = 150.0, Range::at_least(0.0);
        /// Weight of the input, the jerk.
        jerk_weight: f64 = 1.0, Range::at_least(0.0);
        /// Speed limit of x and of y, each on its own (m/s; the MRS "slow" set, or the map's flight limit).
        horizontal_speed: f64 = 1.0, Range::above(0.0);
        /// Acceleration limit of x and of y (m/s²).
        horizontal_acceleration: f64 = 1.0, Range::above(0.0);
        /// Jerk limit of x and of y (m/s³).
        horizontal_jerk: f64 = 20.0, Range::above(0.0);
        /// Speed limit of z (m/s).
        vertical_speed: f64 = 1.0, Range::above(0.0);
        /// Acceleration limit of z (m/s²).
        vertical_acceleration: f64 = 1.0, Range::above(0.0);
        /// Jerk limit of z (m/s³).
        vertical_jerk: f64 = 20.0, Range::above(0.0);
        /// The QP's boxes lie this fraction inside the limits.
        limit_margin: f64 = 0.005, Range::half_open(0.0, 0.5);
        /// OSQP's ADMM step, fixed.
        rho: f64 = 0.1, Range::above(0.0);
        /// OSQP's absolute tolerance.
        eps_abs: f64 = 1e-3, Range::above(0.0);
        /// OSQP's relative tolerance.
        eps_rel: f64 = 1e-2, Range::above(0.0);
        /// OSQP's iteration cap.
        max_iterations: u32 = 400, Range::at_least(1.0);
        /// Iterations between OSQP's termination checks.
        check_every: u32 = 5, Range::at_least(1.0);
    }
}

impl MpcParams {
    pub fn horizontal(&self) -> AxisLimits {
        AxisLimits {
            speed: self.horizontal_speed,
            acceleration: self.horizontal_acceleration,
            jerk: self.horizontal_jerk,
        }
    }

    pub fn vertical(&self) -> AxisLimits {
        AxisLimits { speed: self.vertical_speed, acceleration: self.vertical_acceleration, jerk: self.vertical_jerk }
    }

    /// Time of each predicted state after now: the control period, then every `horizon_step`.
    pub fn offsets(&self) -> Vec<f64> {
        (0..self.horizon_steps).map(|k| self.control_period + self.horizon_step * k as f64).collect()
    }
}

/// Exact discretisation of the triple integrator over `h`: x⁺ = A x + B·jerk.
fn discretise(h: f64) -> ([[f64; STATES]; STATES], [f64; STATES]) {
    ([[1.0, h, h * h / 2.0], [0.0, 1.0, h], [0.0, 0.0, 1.0]], [h * h * h / 6.0, h * h / 2.0, h])
}

fn propagate(a: &[[f64; STATES]; STATES], b: &[f64; STATES], x: [f64; STATES], u: f64) -> [f64; STATES] {
    let mut out = [0.0; STATES];
    for i in 0..STATES {
        out[i] = a[i].iter().zip(x.iter()).map(|(aij, xj)| aij * xj).sum::<f64>() + b[i] * u;
    }
    out
}

/// Column-compressed matrix from (row, column, value) triplets.
fn csc(nrows: usize, ncols: usize, mut entries: Vec<(usize, usize, f64)>) -> CscMatrix<'static> {
    entries.retain(|e| e.2 != 0.0);
    entries.sort_by_key(|e| (e.1, e.0));
    let mut indptr = vec![0usize; ncols + 1];
    for e in &entries {
        indptr[e.1 + 1] += 1;
    }
    for j in 0..ncols {
        indptr[j + 1] += indptr[j];
    }
    CscMatrix {
        nrows,
        ncols,
        indptr: indptr.into(),
        indices: entries.iter().map(|e| e.0).collect::<Vec<_>>().into(),
        data: entries.iter().map(|e| e.2).collect::<Vec<_>>().into(),
    }
}

/// How one solve went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisOutcome {
    pub solved: bool,
    pub iterations: u32,
}

/// The QP of one axis. Variables: the predicted states x_1..x_N, then the inputs u_0..u_{N-1}.
struct AxisMpc {
    problem: Problem,
    steps: usize,
    first: ([[f64; STATES]; STATES], [f64; STATES]),
    limits: AxisLimits,
    /// Fraction of a long step that the control period is: how far the warm start is shifted.
    shift: f64,
    q: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    warm: Vec<f64>,
    warm_valid: bool,
    /// The last good solution (positions relative to its origin), if any.
    plan: Vec<f64>,
    has_plan: bool,
    /// Seconds since `plan` was computed: failed steps follow its inputs.
    plan_age: f64,
    params_control: f64,
    params_step: f64,
}

impl AxisMpc {
    fn new(p: &MpcParams, lim: AxisLimits) -> Result<AxisMpc, CoreError> {
        let n = p.horizon_steps;
        let nv = n * STATES + n;
        // Variables are scaled to O(1) (positions in units of POSITION_SCALE, jerk in units of its limit): OSQP's
        // relative tolerance is taken against the largest entry, so unscaled positions of several metres would
        // let the speed and acceleration rows drift by centimetres per second.
        let sx = [POSITION_SCALE, 1.0, 1.0];
        let su = lim.jerk;
        // The minimiser does not change with the cost's scale; the position diagonal becomes 2.
        let scale = 1.0 / (p.position_weight * POSITION_SCALE * POSITION_SCALE);
        let w = [p.position_weight, p.velocity_weight, p.acceleration_weight];
        let mut pm = Vec::new();
        for k in 0..n {
            for i in 0..STATES {
                pm.push((k * STATES + i, k * STATES + i, 2.0 * w[i] * sx[i] * sx[i] * scale));
            }
            pm.push((n * STATES + k, n * STATES + k, 2.0 * p.jerk_weight * su * su * scale));
        }
        let rows = n * STATES + 2 * n + n;
        let mut am = Vec::new();
        let inner = 1.0 - p.limit_margin;
        let mut lower = vec![0.0; rows];
        let mut upper = vec![0.0; rows];
        for k in 0..n {
            let (a, b) = discretise(if k == 0 { p.control_period } else { p.horizon_step });
            for i in 0..STATES {
                let row = k * STATES + i;
                am.push((row, k * STATES + i, 1.0));
                if k > 0 {
                    for (j, aij) in a[i].iter().enumerate() {
                        am.push((row, (k - 1) * STATES + j, -aij * sx[j] / sx[i]));
                    }
                }
                am.push((row, n * STATES + k, -b[i] * su / sx[i]));
            }
            let base = n * STATES;
            am.push((base + 2 * k, k * STATES + 1, 1.0));
            am.push((base + 2 * k + 1, k * STATES + 2, 1.0));
            am.push((base + 2 * n + k, n * STATES + k, 1.0));
            lower[base + 2 * k] = -lim.speed * inner;
            upper[base + 2 * k] = lim.speed * inner;
            lower[base + 2 * k + 1] = -lim.acceleration * inner;
            upper[base + 2 * k + 1] = lim.acceleration * inner;
            lower[base + 2 * n + k] = -inner;
            upper[base + 2 * n + k] = inner;
        }
        let settings = Settings::default()
            .verbose(false)
            .polish(false)
            .warm_start(true)
            // A timing-driven rho adaptation would make the iterations, and so the results, depend on the load.
            .adaptive_rho(false)
            .rho(p.rho)
            .eps_abs(p.eps_abs)
            .eps_rel(p.eps_rel)
            .max_iter(p.max_iterations)
            .check_termination(Some(p.check_every));
        let q = vec![0.0; nv];
        let problem = Problem::new(csc(nv, nv, pm), &q, csc(rows, nv, am), &lower, &upper, &settings)
            .map_err(|e| CoreError::InvalidInput(format!("the tracker's QP cannot be set up: {e:?}")))?;
        Ok(AxisMpc {
            problem,
            steps: n,
            first: discretise(p.control_period),
            limits: lim,
            shift: p.control_period / p.horizon_step,
            q,
            lower,
            upper,
            warm: vec![0.0; nv],
            warm_valid: false,
            plan: vec![0.0; nv],
            has_plan: false,
            plan_age: 0.0,
            params_control: p.control_period,
            params_step: p.horizon_step,
        })
    }

    /// One solve from model state `x0` towards `reference` (one position per predicted state); returns the
    /// model state after the control period and how the solve went. A solve that does not reach OSQP's
    /// "solved" status is not used: the model follows the last good plan's input instead.
    fn step(&mut self, x0: [f64; STATES], reference: &[f64]) -> ([f64; STATES], AxisOutcome) {
        let n = self.steps;
        let origin = x0[0];
        let rel = [0.0, x0[1], x0[2]];
        for (k, r) in reference.iter().enumerate() {
            self.q[k * STATES] = -2.0 * (r - origin) / POSITION_SCALE;
        }
        let (a0, b0) = self.first;
        let mut b = propagate(&a0, &b0, rel, 0.0);
        b[0] /= POSITION_SCALE;
        self.lower[..STATES].copy_from_slice(&b);
        self.upper[..STATES].copy_from_slice(&b);
        self.problem.update_lin_cost(&self.q);
        self.problem.update_bounds(&self.lower, &self.upper);
        if self.warm_valid {
            self.problem.warm_start_x(&self.warm);
        }
        let status = self.problem.solve();
        let iterations = status.iter();
        if let Status::Solved(solution) = status {
            let z = solution.x();
            self.plan.copy_from_slice(z);
            self.has_plan = true;
            self.plan_age = 0.0;
            // The model moves by the first input, exactly integrated; the input is clipped to what keeps the
            // next state inside the limits, so OSQP's stopping tolerance never shows in the model state.
            let u = self.admissible(rel, self.plan[n * STATES] * self.limits.jerk);
            let rel_next = propagate(&a0, &b0, rel, u);
            self.prepare_warm_start(rel_next[0] / POSITION_SCALE);
            self.warm_valid = true;
            return ([origin + rel_next[0], rel_next[1], rel_next[2]], AxisOutcome { solved: true, iterations });
        }
        // Follow the last good plan: the input of the interval the model is in now.
        let u = if self.has_plan {
            self.plan_age += self.params_control;
            let k = if self.plan_age < self.params_control {
                0
            } else {
                1 + ((self.plan_age - self.params_control) / self.params_step) as usize
            };
            self.plan[n * STATES + k.min(n - 1)] * self.limits.jerk
        } else {
            0.0
        };
        let u = self.admissible(rel, u);
        self.warm_valid = false;
        let rel_next = propagate(&a0, &b0, rel, u);
        ([origin + rel_next[0], rel_next[1], rel_next[2]], AxisOutcome { solved: false, iterations })
    }

    /// `u` clipped to the inputs that keep the state after the control period within the speed and
    /// acceleration limits and to the jerk limit. From a state inside the limits such inputs exist whenever the
    /// previous plan was feasible; should the range be empty, the jerk limit wins and the speed comes next.
    fn admissible(&self, x: [f64; STATES], u: f64) -> f64 {
        let h = self.params_control;
        let (v0, a0) = (x[1], x[2]);
        let (mut lo, mut hi) = (-self.limits.jerk, self.limits.jerk);
        let speed =
            ((-self.limits.speed - v0 - h * a0) / (h * h / 2.0), (self.limits.speed - v0 - h * a0) / (h * h / 2.0));
        let accel = ((-self.limits.acceleration - a0) / h, (self.limits.acceleration - a0) / h);
        for (a, b) in [speed, accel] {
            let (nlo, nhi) = (lo.max(a), hi.min(b));
            if nlo <= nhi {
                lo = nlo;
                hi = nhi;
            }
        }
        u.clamp(lo, hi)
    }

    /// The next problem predicts from one control period later: each of its states lies `shift` of a long step
    /// after the same-numbered state of this plan, in positions relative to the next origin `p0` (scaled).
    fn prepare_warm_start(&mut self, p0: f64) {
        let n = self.steps;
        let f = self.shift;
        for k in 0..n {
            let next = (k + 1).min(n - 1);
            for i in 0..STATES {
                let a = self.plan[k * STATES + i];
                let b = self.plan[next * STATES + i];
                self.warm[k * STATES + i] = a + f * (b - a) - if i == 0 { p0 } else { 0.0 };
            }
            let a = self.plan[n * STATES + k];
            let b = self.plan[n * STATES + next];
            self.warm[n * STATES + k] = a + f * (b - a);
        }
    }
}

/// Counters over a tracker's life.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrackerStats {
    pub solves: u64,
    pub failures: u64,
    pub iterations: u64,
    pub max_iterations: u32,
}

/// The MPC tracker of one UAV: three axis QPs and the model state they integrate.
pub struct Tracker {
    params: MpcParams,
    axes: [AxisMpc; 3],
    /// Model state per axis: position, velocity, acceleration.
    state: [[f64; STATES]; 3],
    offsets: Vec<f64>,
    samples: Vec<[f64; 3]>,
    reference: Vec<f64>,
    pub stats: TrackerStats,
}

/// How one control step went (all three axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    pub solved: bool,
    pub iterations: u32,
}

impl Tracker {
    /// A tracker whose model hovers at `position`.
    pub fn new(params: MpcParams, position: [f64; 3]) -> Result<Tracker, CoreError> {
        params.validate()?;
        let axes = [
            AxisMpc::new(&params, params.horizontal())?,
            AxisMpc::new(&params, params.horizontal())?,
            AxisMpc::new(&params, params.vertical())?,
        ];
        let offsets = params.offsets();
        let n = params.horizon_steps;
        Ok(Tracker {
            params,
            axes,
            state: [[position[0], 0.0, 0.0], [position[1], 0.0, 0.0], [position[2], 0.0, 0.0]],
            offsets,
            samples: vec![[0.0; 3]; n],
            reference: vec![0.0; n],
            stats: TrackerStats::default(),
        })
    }

    pub fn params(&self) -> &MpcParams {
        &self.params
    }

    /// Solves the three axes towards `trajectory` sampled from trajectory time `tau` on, and moves the model
    /// one control period on.
    pub fn step(&mut self, trajectory: &Trajectory, tau: f64) -> StepOutcome {
        self.step_with(trajectory, tau, false)
    }

    /// As `step`; with `hold` every predicted state's reference is the setpoint at `tau` (hover there).
    pub fn step_with(&mut self, trajectory: &Trajectory, tau: f64, hold: bool) -> StepOutcome {
        self.step_scaled(trajectory, tau, hold, TimeScaling::PLANNED)
    }

    /// As `step_with`, the trajectory time running as `scaling` predicts: each predicted state's reference is the
    /// trajectory at the time it will have reached then (`TimeScaling::advance`).
    pub fn step_scaled(&mut self, trajectory: &Trajectory, tau: f64, hold: bool, scaling: TimeScaling) -> StepOutcome {
        let mut outcome = StepOutcome { solved: true, iterations: 0 };
        for (s, o) in self.samples.iter_mut().zip(self.offsets.iter()) {
            *s = trajectory.sample(if hold { tau } else { tau + scaling.advance(*o) });
        }
        for axis in 0..3 {
            for (r, s) in self.reference.iter_mut().zip(self.samples.iter()) {
                *r = s[axis];
            }
            let (next, out) = self.axes[axis].step(self.state[axis], &self.reference);
            self.state[axis] = next;
            outcome.solved &= out.solved;
            outcome.iterations += out.iterations;
            self.stats.solves += 1;
            self.stats.iterations += u64::from(out.iterations);
            self.stats.max_iterations = self.stats.max_iterations.max(out.iterations);
            if !out.solved {
                self.stats.failures += 1;
            }
        }
        outcome
    }

    pub fn position(&self) -> [f64; 3] {
        [self.state[0][0], self.state[1][0], self.state[2][0]]
    }

    pub fn velocity(&self) -> [f64; 3] {
        [self.state[0][1], self.state[1][1], self.state[2][1]]
    }

    pub fn acceleration(&self) -> [f64; 3] {
        [self.state[0][2], self.state[1][2], self.state[2][2]]
    }
}
