//! Planner parameters: every tunable of the four planners, declared once with its type, default, allowed range
//! and documentation (docs/planning.md explains the choices). The declaration gives the Rust struct, the
//! Python `PlanParams` (through the binding, which names no field), the command line's `--param` and the
//! type stub's attribute list (tests/test_stub.py checks it).

use crate::choice::choice_enum;
use crate::grid::guide::GuideMethod;
use crate::params::{typed_params, Range};

choice_enum! {
    /// The four planners of thesis chapter 6.
    pub enum Algorithm("algorithm") {
        /// Algorithm 1: uniform samples over the map.
        Rrt = "rrt",
        /// Algorithm 2: samples around the current guiding-path point.
        RrtPath = "rrt-path",
        /// Algorithms 3 and 4: uniform samples, transition test on the distance cost.
        Trrt = "trrt",
        /// Algorithm 5: guided samples and the transition test.
        TrrtPath = "trrt-path",
    }
}

impl Algorithm {
    /// Does this planner follow a guiding path?
    pub fn guided(self) -> bool {
        matches!(self, Algorithm::RrtPath | Algorithm::TrrtPath)
    }

    /// Does this planner run the transition test?
    pub fn uses_transition_test(self) -> bool {
        matches!(self, Algorithm::Trrt | Algorithm::TrrtPath)
    }
}

choice_enum! {
    /// Which transition test the T-RRT planners run.
    pub enum TransitionKind("transition test") {
        /// Algorithm 4 of the thesis exactly as written: a cost threshold `T` that drops to every accepted
        /// uphill cost and grows by `temperature_ratio` on every rejection.
        Thesis = "thesis",
        /// Jaillet, Cortés and Siméon (2008): accept uphill with probability exp(−Δc/(K·T)); T falls by
        /// `temperature_ratio` after an accepted uphill move and rises by it after `max_fails` refusals in a row.
        Jaillet = "jaillet",
        /// Algorithm 4 with one temperature per tree node: a refusal heats only the node that was blocked,
        /// an uphill child starts at its own cost, a level or downhill one inherits its parent's temperature.
        Local = "local",
    }
}

choice_enum! {
    /// Which configuration cost weighs a UAV distance (`transition::distance_cost`).
    pub enum CostKind("cost") {
        /// Equation 6.1: c = ((d − l)·10)⁴, symmetric about the ideal distance l.
        Thesis = "thesis",
        /// Thesis §6.3's "deviation in the direction of another UAV penalized less": eq. 6.1 for d ≥ l,
        /// ((d − l)·5)⁴ (16× less) for d < l.
        Asymmetric = "asymmetric",
    }
}

/// The thesis's temperature increase ratio, 2^0.8 (printed "20,8" in the thesis, its superscript lost).
pub const THESIS_TEMPERATURE_RATIO: f64 = 1.741_101_126_592_248_4; // 2f64.powf(0.8)

typed_params! {
    /// Everything that steers a planning run. `Default` gives the documented defaults;
    /// [`PlanParams::for_algorithm`] those of one planner.
    pub struct PlanParams("planner parameter") {
        /// The planner: rrt, rrt-path, trrt or trrt-path.
        algorithm: Algorithm = Algorithm::TrrtPath, Range::ANY;
        /// Seed of the run's one random generator (same seed, same path).
        seed: u64 = 1, Range::ANY;
        /// Stop when the tree holds this many nodes (the thesis's limit: 10 000).
        max_nodes: usize = 10_000, Range::closed(2.0, (u32::MAX / 2) as f64);
        /// Stop after this many samples.
        max_iterations: usize = 200_000, Range::at_least(1.0);
        /// Longest move of one UAV in one expansion (m).
        step: f64 = 0.25, Range::above(0.0);
        /// Both UAVs within this of their goal positions ends the search (m); the exact goal is then connected.
        goal_tolerance: f64 = 0.25, Range::above(0.0);
        /// Share of samples that are the goal configuration itself.
        goal_bias: f64 = 0.05, Range::half_open(0.0, 1.0);
        /// Sampled UAV distance: uniform in [l − s·(l − min), l + s·(max − l)], l the ideal distance, s this
        /// spread (0: always the ideal distance, 1: the whole feasible range).
        sample_distance_spread: f64 = 1.0, Range::closed(0.0, 1.0);
        /// Guided planners: the grid search behind the guiding path (astar: shortest; dijkstra: widest).
        guide: GuideMethod = GuideMethod::Dijkstra, Range::ANY;
        /// Guided planners: cell side of the guiding path's grid (m).
        guide_resolution: f64 = 0.35, Range::closed(0.01, 10.0);
        /// Guided planners: samples are drawn within this radius around the current guiding-path point (m).
        guide_radius: f64 = 1.5, Range::above(0.0);
        /// Guided planners: the guiding index advances when a new node's object centre comes this close (m).
        guide_tolerance: f64 = 1.0, Range::above(0.0);
        /// Guided planners: ... and when its yaw (UAV 1 toward UAV 2) is within this of the guiding point's
        /// (rad; inf: no yaw condition).
        guide_yaw_tolerance: f64 = 0.5, Range::at_least(0.0).upper_closed();
        /// Guided planners: the guiding path is resampled at this arc-length spacing (m).
        guide_spacing: f64 = 0.75, Range::above(0.0);
        /// Share of samples oriented lengthwise along the way rather than uniformly: along the guiding path for
        /// the guided planners, toward the goal for RRT and T-RRT; the goal's orientation near the goal.
        aligned_share: f64 = 0.8, Range::closed(0.0, 1.0);
        /// Aligned samples deviate uniformly up to this much from their direction (rad).
        aligned_spread: f64 = 0.26, Range::at_least(0.0);
        /// Unguided planners: share of samples drawn where the map is narrow (an object centre where the pair
        /// at the ideal distance could not spin, `ConfigSpace::narrow_axis`), lying along the narrow place (across
        /// the nearest obstacle's direction, within `aligned_spread`), either end first. Default 0.5 for T-RRT, 0
        /// for RRT (docs/planning.md, "Forced deformation: the T-RRT planners").
        narrow_share: f64 = 0.0, Range::closed(0.0, 1.0);
        /// Unguided planners' narrow samples: a narrow place that runs straight on is kept with this probability
        /// (else redrawn), so corners draw more of them (1: uniform over the narrow places).
        narrow_straight_keep: f64 = 0.25, Range::closed(0.0, 1.0);
        /// T-RRT planners: the transition test (thesis: Algorithm 4; jaillet: Jaillet et al. 2008; local: Algorithm
        /// 4 with one temperature per node). Default thesis for T-RRT-Path, local for T-RRT.
        transition: TransitionKind = TransitionKind::Thesis, Range::ANY;
        /// Initial temperature of the transition test (cost units).
        initial_temperature: f64 = 0.0625, Range::above(0.0);
        /// The temperature never drops below this (cost units): Algorithm 4's `T = c_new` would otherwise let one
        /// near-zero-cost move reset T to about 0 and starve every later uphill move.
        min_temperature: f64 = 0.0625, Range::at_least(0.0);
        /// Temperature change ratio (thesis: 2^0.8).
        temperature_ratio: f64 = THESIS_TEMPERATURE_RATIO, Range::above(1.0);
        /// Nodes dearer than this are refused by the transition test; None: the cost at the distance limits
        /// (the dearer of min and max under `cost`: 4096 for the shipped formation under eq. 6.1).
        c_max: Option<f64> = None, Range::above(0.0);
        /// Jaillet test: cost normalisation K.
        jaillet_k: f64 = 1.0, Range::above(0.0);
        /// Jaillet test: refusals in a row before the temperature rises.
        jaillet_max_fails: u32 = 10, Range::ANY;
        /// The configuration cost every node, path cost and statistic uses (thesis: eq. 6.1, Table 6.1's;
        /// asymmetric: closing in 16× cheaper than stretching, thesis §6.3).
        cost: CostKind = CostKind::Thesis, Range::ANY;
        /// When the map refuses every motion toward a sample, try once more toward the sample's centre slid onto
        /// the node's axis (its heading and distance kept): along a corridor the pair lies in, the way on. Default
        /// on for RRT-Path, T-RRT and T-RRT-Path (on forced-deformation maps samples beyond a corridor's bend
        /// pull its front nodes into the walls: docs/planning.md, "Forced deformation"); off for RRT, whose
        /// Table 6.1 path costs it would raise.
        slide: bool = false, Range::ANY;
        /// Largest turn of the pair's heading in one expansion (rad); the centre moves at most `step` and each
        /// UAV at most `step` whatever the turn.
        max_turn: f64 = 0.1, Range::above(0.0);
        /// When the map refuses the motion at the ideal distance, the UAV distance changes by at most this
        /// (m) from its node's toward the sample's in one expansion, so the pair closes up or stretches only
        /// as far as the map forces it.
        distance_step: f64 = 0.05, Range::above(0.0);
        /// T-RRT planners: after the first path, at most this many tightening rounds, each a search within a
        /// narrower band of UAV distances (bisection on max |d − l|); 0: the first path as it is, relaxed. Since
        /// the squeeze relaxation pivots the pair, 8 rounds (the default before) doubled the time on the forced
        /// maps for no gain there; 2 find the path at l on a bend the first search squeezed through.
        tighten_rounds: usize = 2, Range::closed(0.0, 1000.0);
        /// Tightening stops when the band that failed and the best path's max |d − l| are this close (m).
        tighten_tolerance: f64 = 0.02, Range::above(0.0);
        /// A tightening round gives up after this many times the first search's longest run of samples without
        /// progress (the guiding index moving on, or a node nearer the goal).
        tighten_stall: f64 = 2.0, Range::above(0.0);
        /// T-RRT planners: sweeps of the squeeze relaxation over the final path (0: none).
        relax_sweeps: usize = 3, Range::closed(0.0, 1000.0);
        /// Guided planners: a narrow stretch of the guiding path counts as a bend where it turns by more than
        /// this (rad) within half the ideal distance on either side of a point.
        guide_bend: f64 = 0.5, Range::at_least(0.0);
        /// Guided planners: the guiding index steps back by one when this many samples in a row add no node.
        guide_patience: usize = 1000, Range::at_least(1.0);
        /// Anytime refinement (`refine.rs`): after the first solution, keep improving the path under the
        /// objective J = length + `integrated_cost_weight` · ∫ c dσ until this many seconds after the search
        /// began (s; None: the first solution, unless `refine_rounds` asks for rounds). Never turns a found path
        /// into a failure: the first search runs to its own limits.
        time_limit: Option<f64> = None, Range::above(0.0);
        /// Anytime refinement: at most this many rounds (0: no limit with `time_limit`, no refinement without
        /// it). The plan's stats record the rounds a run completed; the same seed and that many rounds give
        /// the same path, with or without a time limit.
        refine_rounds: usize = 0, Range::ANY;
        /// Anytime refinement: λ of the objective J = length + λ · ∫ c dσ (length in metres, ∫ c dσ the
        /// configuration cost integrated along the path, cost · m): at 1, a metre flown at 0.1 m from l
        /// (c = 1) weighs as much as a metre of path (docs/planning.md, "Anytime refinement").
        integrated_cost_weight: f64 = 1.0, Range::at_least(0.0);
    }
}

impl PlanParams {
    /// Does this run refine its first solution (a time limit, or a number of rounds)?
    pub fn refines(&self) -> bool {
        self.time_limit.is_some() || self.refine_rounds > 0
    }
}

impl PlanParams {
    /// The documented defaults for `algorithm`: the unguided planners (RRT, T-RRT) sample the goal more often
    /// (0.2 instead of 0.05), as nothing else draws them toward it; T-RRT orients 95% of its samples toward the
    /// goal instead of 80%, since with the expansion before issue #10 its transition test made every turn of the
    /// pair an uphill move that had to wait for the temperature (68 against 99 ms median on narrow passage 1; RRT
    /// is slower at 95%); not re-tuned for the body expansion, whose turns keep d = l. T-RRT also draws half its
    /// samples where the map is narrow (`narrow_share` 0.5) and runs the `local` transition test (one temperature
    /// per node), without which it seldom closes up through a forced corner (docs/planning.md, "Forced
    /// deformation: the T-RRT planners").
    pub fn for_algorithm(algorithm: Algorithm) -> PlanParams {
        let goal_bias = if algorithm.guided() { 0.05 } else { 0.2 };
        let aligned_share = if algorithm == Algorithm::Trrt { 0.95 } else { 0.8 };
        let slide = algorithm != Algorithm::Rrt;
        let narrow_share = if algorithm == Algorithm::Trrt { 0.5 } else { 0.0 };
        let transition = if algorithm == Algorithm::Trrt { TransitionKind::Local } else { TransitionKind::Thesis };
        PlanParams { algorithm, goal_bias, aligned_share, slide, narrow_share, transition, ..PlanParams::default() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamValue;
    use crate::CoreError;

    #[test]
    fn defaults_are_valid_and_listed() {
        for a in Algorithm::ALL {
            PlanParams::for_algorithm(*a).validate().unwrap();
        }
        let fields = PlanParams::fields();
        assert_eq!(fields.len(), PlanParams::NAMES.len());
        let step = fields.iter().find(|f| f.name == "step").unwrap();
        assert_eq!((step.type_name, step.allowed.as_str()), ("float", "(0, inf)"));
        assert_eq!(step.default, ParamValue::Float(0.25));
        let algorithm = fields.iter().find(|f| f.name == "algorithm").unwrap();
        assert_eq!(algorithm.choices, vec!["rrt", "rrt-path", "trrt", "trrt-path"]);
        assert!(fields.iter().all(|f| !f.doc.is_empty()));
    }

    #[test]
    fn set_checks_name_type_and_range() {
        let mut p = PlanParams::default();
        p.set("step", &ParamValue::Float(0.5)).unwrap();
        assert_eq!(p.step, 0.5);
        p.set_text("algorithm", "RRT_PATH").unwrap();
        assert_eq!(p.algorithm, Algorithm::RrtPath);
        p.set_text("c_max", "none").unwrap();
        assert_eq!(p.c_max, None);
        p.set_text("guide_yaw_tolerance", "inf").unwrap();
        assert!(matches!(p.set_text("stepp", "1"), Err(CoreError::UnknownParameter { .. })));
        assert!(matches!(p.set("step", &ParamValue::Bool(true)), Err(CoreError::ParameterType { .. })));
        assert!(matches!(p.set_text("max_nodes", "1e4"), Err(CoreError::ParameterType { .. })));
        let err = p.set_text("goal_bias", "1").unwrap_err();
        assert_eq!(err.to_string(), "planner parameter goal_bias = 1 is out of range: allowed [0, 1)");
        let err = p.set_text("max_nodes", "1").unwrap_err();
        assert_eq!(err.to_string(), "planner parameter max_nodes = 1 is out of range: allowed [2, 2147483647]");
        let err = p.set_text("transition", "metropolis").unwrap_err();
        assert_eq!(
            err.to_string(),
            "planner parameter transition = \"metropolis\" is not one of thesis, jaillet, local"
        );
        assert!(p.set_text("step", "nan").is_err());
        assert_eq!(p.step, 0.5, "a refused value leaves the field as it was");
    }

    #[test]
    fn validate_names_the_field() {
        let p = PlanParams { temperature_ratio: 1.0, ..PlanParams::default() };
        assert!(p.validate().unwrap_err().to_string().contains("temperature_ratio"));
        let p = PlanParams { c_max: Some(-1.0), ..PlanParams::default() };
        assert!(p.validate().unwrap_err().to_string().contains("c_max"));
    }

    #[test]
    fn get_and_values_agree() {
        let p = PlanParams::for_algorithm(Algorithm::Rrt);
        for (name, value) in p.values() {
            assert_eq!(p.get(name).unwrap(), value);
        }
        assert_eq!(p.get("algorithm").unwrap(), ParamValue::Text("rrt".into()));
        assert_eq!(p.get("goal_bias").unwrap(), ParamValue::Float(0.2));
    }
}
