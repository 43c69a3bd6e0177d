//! Planner parameters: every tunable of the four planners with its documented default (docs/planning.md).

use crate::CoreError;

/// The four planners of thesis chapter 6.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algorithm {
    /// Algorithm 1: uniform samples over the map.
    Rrt,
    /// Algorithm 2: samples around the current guiding-path point.
    RrtPath,
    /// Algorithms 3 and 4: uniform samples, transition test on the distance cost.
    Trrt,
    /// Algorithm 5: guided samples and the transition test.
    TrrtPath,
}

impl Algorithm {
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Rrt => "rrt",
            Algorithm::RrtPath => "rrt-path",
            Algorithm::Trrt => "trrt",
            Algorithm::TrrtPath => "trrt-path",
        }
    }

    pub fn parse(name: &str) -> Result<Algorithm, CoreError> {
        match name {
            "rrt" => Ok(Algorithm::Rrt),
            "rrt-path" => Ok(Algorithm::RrtPath),
            "trrt" => Ok(Algorithm::Trrt),
            "trrt-path" => Ok(Algorithm::TrrtPath),
            other => Err(CoreError::InvalidInput(format!(
                "unknown algorithm {other:?} (expected rrt, rrt-path, trrt or trrt-path)"
            ))),
        }
    }

    /// Does this planner follow a guiding path?
    pub fn guided(self) -> bool {
        matches!(self, Algorithm::RrtPath | Algorithm::TrrtPath)
    }

    /// Does this planner run the transition test?
    pub fn uses_transition_test(self) -> bool {
        matches!(self, Algorithm::Trrt | Algorithm::TrrtPath)
    }
}

/// Which transition test the T-RRT planners run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TransitionKind {
    /// Algorithm 4 of the thesis exactly as written: a cost threshold `T` that drops to every accepted uphill
    /// cost and grows by `temperature_ratio` on every rejection.
    Thesis,
    /// Jaillet, Cortés and Siméon (2008): accept uphill with probability exp(−Δc/(K·T)); T falls by
    /// `temperature_ratio` after an accepted uphill move and rises by it after `max_fails` refusals in a row.
    Jaillet,
}

impl TransitionKind {
    pub fn name(self) -> &'static str {
        match self {
            TransitionKind::Thesis => "thesis",
            TransitionKind::Jaillet => "jaillet",
        }
    }

    pub fn parse(name: &str) -> Result<TransitionKind, CoreError> {
        match name {
            "thesis" => Ok(TransitionKind::Thesis),
            "jaillet" => Ok(TransitionKind::Jaillet),
            other => {
                Err(CoreError::InvalidInput(format!("unknown transition test {other:?} (expected thesis or jaillet)")))
            }
        }
    }
}

/// The thesis's temperature increase ratio, 2^0.8 (printed "20,8" in the thesis, its superscript lost).
pub const THESIS_TEMPERATURE_RATIO: f64 = 1.741_101_126_592_248_4; // 2f64.powf(0.8)

/// Everything that steers a planning run. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanParams {
    pub algorithm: Algorithm,
    pub seed: u64,
    /// Stop when the tree holds this many nodes (the thesis's limit: 10 000).
    pub max_nodes: usize,
    /// Stop after this many samples.
    pub max_iterations: usize,
    /// Longest move of one UAV in one expansion (m).
    pub step: f64,
    /// Both UAVs within this of their goal positions ends the search (m); the exact goal is then connected.
    pub goal_tolerance: f64,
    /// Share of samples that are the goal configuration itself.
    pub goal_bias: f64,
    /// Sampled UAV distance: uniform in [l − s·(l − min), l + s·(max − l)], l the ideal distance, s this
    /// spread (0: always the ideal distance, 1: the whole feasible range).
    pub sample_distance_spread: f64,
    /// Guided planners: samples are drawn within this radius around the current guiding-path point (m).
    pub guide_radius: f64,
    /// Guided planners: the guiding index advances when a new node's object centre comes this close (m).
    pub guide_tolerance: f64,
    /// Guided planners: ... and when its yaw (UAV 1 toward UAV 2) is within this of the guiding point's (rad).
    pub guide_yaw_tolerance: f64,
    /// Share of samples oriented lengthwise along the way rather than uniformly: along the guiding path for the
    /// guided planners, toward the goal for RRT and T-RRT; the goal's orientation near the goal.
    pub aligned_share: f64,
    /// Aligned samples deviate uniformly up to this much from their direction (rad).
    pub aligned_spread: f64,
    /// Guided planners: the guiding path is resampled at this arc-length spacing (m).
    pub guide_spacing: f64,
    pub transition: TransitionKind,
    /// Initial temperature of the transition test (cost units).
    pub initial_temperature: f64,
    /// The temperature never drops below this (cost units): Algorithm 4's `T = c_new` would otherwise let one
    /// near-zero-cost move reset T to about 0 and starve every later uphill move.
    pub min_temperature: f64,
    /// Temperature change ratio (thesis: 2^0.8).
    pub temperature_ratio: f64,
    /// Nodes dearer than this are refused by the transition test; None: `default_c_max` (a 0.2 m deviation for
    /// the shipped formation).
    pub c_max: Option<f64>,
    /// Jaillet test: cost normalisation K.
    pub jaillet_k: f64,
    /// Jaillet test: refusals in a row before the temperature rises.
    pub jaillet_max_fails: u32,
}

impl Default for PlanParams {
    fn default() -> Self {
        PlanParams {
            algorithm: Algorithm::TrrtPath,
            seed: 1,
            max_nodes: 10_000,
            max_iterations: 200_000,
            step: 0.25,
            goal_tolerance: 0.25,
            goal_bias: 0.05,
            sample_distance_spread: 1.0,
            guide_radius: 1.5,
            guide_tolerance: 1.0,
            guide_yaw_tolerance: 0.5,
            guide_spacing: 0.75,
            aligned_share: 0.8,
            aligned_spread: 0.26,
            transition: TransitionKind::Thesis,
            initial_temperature: 0.0625,
            min_temperature: 0.0625,
            temperature_ratio: THESIS_TEMPERATURE_RATIO,
            c_max: None,
            jaillet_k: 1.0,
            jaillet_max_fails: 10,
        }
    }
}

impl PlanParams {
    /// The documented defaults for `algorithm`: the unguided planners (RRT, T-RRT) sample the goal more often
    /// (0.2 instead of 0.05), as nothing else draws them toward it; T-RRT orients 95% of its samples toward the
    /// goal instead of 80%, since its transition test makes every turn of the pair an uphill move that has to
    /// wait for the temperature (68 against 99 ms median on narrow passage 1; RRT is slower at 95%).
    pub fn for_algorithm(algorithm: Algorithm) -> PlanParams {
        let goal_bias = if algorithm.guided() { 0.05 } else { 0.2 };
        let aligned_share = if algorithm == Algorithm::Trrt { 0.95 } else { 0.8 };
        PlanParams { algorithm, goal_bias, aligned_share, ..PlanParams::default() }
    }

    /// Reject parameters no run could work with, naming the parameter.
    pub fn validate(&self) -> Result<(), CoreError> {
        let positive = [
            ("step", self.step),
            ("goal_tolerance", self.goal_tolerance),
            ("guide_radius", self.guide_radius),
            ("guide_tolerance", self.guide_tolerance),
            ("guide_spacing", self.guide_spacing),
            ("initial_temperature", self.initial_temperature),
            ("jaillet_k", self.jaillet_k),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(CoreError::InvalidInput(format!("{name} must be a positive number, not {value}")));
            }
        }
        if !(self.min_temperature.is_finite() && self.min_temperature >= 0.0) {
            return Err(CoreError::InvalidInput(format!(
                "min_temperature must be a non-negative number, not {}",
                self.min_temperature
            )));
        }
        if !(self.temperature_ratio.is_finite() && self.temperature_ratio > 1.0) {
            return Err(CoreError::InvalidInput(format!(
                "temperature_ratio must be greater than 1, not {}",
                self.temperature_ratio
            )));
        }
        if !(0.0..1.0).contains(&self.goal_bias) {
            return Err(CoreError::InvalidInput(format!("goal_bias must lie in [0, 1), not {}", self.goal_bias)));
        }
        if !(0.0..=1.0).contains(&self.aligned_share) {
            return Err(CoreError::InvalidInput(format!(
                "aligned_share must lie in [0, 1], not {}",
                self.aligned_share
            )));
        }
        if self.guide_yaw_tolerance.is_nan() || self.guide_yaw_tolerance < 0.0 {
            return Err(CoreError::InvalidInput(format!(
                "guide_yaw_tolerance must be a non-negative number, not {}",
                self.guide_yaw_tolerance
            )));
        }
        if !(self.aligned_spread.is_finite() && self.aligned_spread >= 0.0) {
            return Err(CoreError::InvalidInput(format!(
                "aligned_spread must be a non-negative number, not {}",
                self.aligned_spread
            )));
        }
        if !(0.0..=1.0).contains(&self.sample_distance_spread) {
            return Err(CoreError::InvalidInput(format!(
                "sample_distance_spread must lie in [0, 1], not {}",
                self.sample_distance_spread
            )));
        }
        if self.max_nodes < 2 {
            return Err(CoreError::InvalidInput(format!("max_nodes must be at least 2, not {}", self.max_nodes)));
        }
        if self.max_nodes > u32::MAX as usize / 2 {
            return Err(CoreError::InvalidInput(format!("max_nodes {} is too large", self.max_nodes)));
        }
        if self.max_iterations < 1 {
            return Err(CoreError::InvalidInput("max_iterations must be at least 1".into()));
        }
        if let Some(c) = self.c_max {
            if !(c.is_finite() && c > 0.0) {
                return Err(CoreError::InvalidInput(format!("c_max must be a positive number, not {c}")));
            }
        }
        Ok(())
    }
}
