//! The configuration cost (thesis eq. 6.1) and the two transition tests of the T-RRT planners.

use rand::RngExt;
use rand_pcg::Pcg64Mcg;

use super::params::{CostKind, PlanParams, TransitionKind};
use super::Config;

/// Absolute lowest temperature: Algorithm 4 sets `T = c_new` on an accepted uphill move, and T = 0 would be
/// absorbing (0 · ratio = 0). `PlanParams::min_temperature` is the documented, larger floor.
pub const MIN_TEMPERATURE: f64 = 1e-12;

/// Distance between the two UAV centres.
#[inline]
pub fn uav_distance(q: &Config) -> f64 {
    super::sampling::norm(q[2] - q[0], q[3] - q[1])
}

/// The configuration cost of UAV distance `d` under `kind` with `ideal_distance` l: `deviation_cost(d − l, kind)`.
/// The planners (through [`config_cost`]) and Python (`dualcarry._core.distance_cost`) call it.
#[inline]
pub fn distance_cost(d: f64, ideal_distance: f64, kind: CostKind) -> f64 {
    deviation_cost(d - ideal_distance, kind)
}

/// The cost of a UAV distance `deviation` metres from the ideal (signed: positive is farther apart) under `kind`:
/// the one definition of every configuration cost (docs/planning.md, "Cost").
///
/// - `Thesis`: equation 6.1, c = ((d − l)·10)⁴, the same either way.
/// - `Asymmetric`: thesis §6.3's second requirement, "deviation in the direction of another UAV should be
///   penalized less than in the opposite direction": farther apart (d ≥ l) costs eq. 6.1, closer (d < l) costs
///   ((d − l)·5)⁴, 16× less, so closing in by 2e costs what stretching by e does. Stretching past l pulls the
///   object taut against the UAVs' thrust (and past the object's length it cannot be done at all); closing in
///   only slackens it. Both branches and their first three derivatives meet at d = l.
#[inline]
pub fn deviation_cost(deviation: f64, kind: CostKind) -> f64 {
    let e = deviation * cost_scale(deviation >= 0.0, kind);
    let e2 = e * e;
    e2 * e2
}

/// The factor on the deviation inside [`deviation_cost`]'s fourth power, farther apart (`stretched`) or closer.
#[inline]
fn cost_scale(stretched: bool, kind: CostKind) -> f64 {
    match kind {
        CostKind::Thesis => 10.0,
        CostKind::Asymmetric if stretched => 10.0,
        CostKind::Asymmetric => 5.0,
    }
}

/// Is a move from cost `c_near` to `c_new` level (to rounding)? Algorithm 4 counts a level move as uphill: below
/// T it passes and cools T to its cost, above T it is refused and heats T. The T-RRT planners accept a level move
/// without touching T instead (`TransitionTest::accept`), as Jaillet, Cortés and Siméon's T-RRT (the thesis's
/// [32]) accepts every move that does not climb: the pair holding a squeeze the map forces is no climb, and
/// refusing it starved the tree in a forced corner; and every move at d = l elsewhere in the tree (cost 0, below
/// T) cooled T back to its floor, undoing the heating the next squeeze needs, so T-RRT, whose uniform samples
/// mostly grow the rooms, almost never closed up far enough (docs/planning.md, "Forced deformation").
#[inline]
pub fn level(c_near: f64, c_new: f64) -> bool {
    (c_new - c_near).abs() <= 1e-9 * (1.0 + c_near)
}

/// The configuration cost of `q` under `kind`.
#[inline]
pub fn config_cost(q: &Config, ideal_distance: f64, kind: CostKind) -> f64 {
    distance_cost(uav_distance(q), ideal_distance, kind)
}

/// Path cost as in Table 6.1: the sum of the node costs.
pub fn path_cost(path: &[Config], ideal_distance: f64, kind: CostKind) -> f64 {
    path.iter().map(|q| config_cost(q, ideal_distance, kind)).sum()
}

/// The transition test with its state (the temperature and, for Jaillet's test, the refusal count).
#[derive(Debug, Clone)]
pub struct TransitionTest {
    kind: TransitionKind,
    temperature: f64,
    floor: f64,
    ratio: f64,
    c_max: f64,
    k: f64,
    max_fails: u32,
    fails: u32,
    /// The local test's temperature of every tree node (index = node), the root's first.
    node_temperature: Vec<f64>,
}

impl TransitionTest {
    /// The test for a tree that starts with `nodes` nodes (the root alone, or the part of the tree a tightening
    /// round keeps): the local test gives each of them the initial temperature.
    pub fn new(params: &PlanParams, c_max: f64, nodes: usize) -> TransitionTest {
        TransitionTest {
            kind: params.transition,
            temperature: params.initial_temperature,
            floor: params.min_temperature.max(MIN_TEMPERATURE),
            ratio: params.temperature_ratio,
            c_max,
            k: params.jaillet_k,
            max_fails: params.jaillet_max_fails,
            fails: 0,
            node_temperature: if params.transition == TransitionKind::Local {
                vec![params.initial_temperature; nodes.max(1)]
            } else {
                Vec::new()
            },
        }
    }

    /// The temperature (the local test: the hottest node's).
    pub fn temperature(&self) -> f64 {
        match self.kind {
            TransitionKind::Local => self.node_temperature.iter().copied().fold(self.floor, f64::max),
            _ => self.temperature,
        }
    }

    /// May a node of cost `c_new` join the tree as a child of node `near`, of cost `c_near`?
    pub fn accept(&mut self, near: usize, c_near: f64, c_new: f64, rng: &mut Pcg64Mcg) -> bool {
        match self.kind {
            TransitionKind::Thesis => self.thesis(c_near, c_new),
            TransitionKind::Jaillet => self.jaillet(c_near, c_new, rng),
            TransitionKind::Local => self.local(near, c_near, c_new),
        }
    }

    /// Node `child` (cost `c_child`) joined the tree under `parent` (cost `c_parent`) after `accept` said yes.
    pub fn added(&mut self, child: usize, parent: usize, c_parent: f64, c_child: f64) {
        if self.kind == TransitionKind::Local {
            debug_assert_eq!(child, self.node_temperature.len());
            // An uphill child starts as cold as its own cost (Algorithm 4's T = c_new, for this node alone);
            // a level or downhill one inherits its parent's temperature.
            let t = self.node_temperature[parent];
            self.node_temperature.push(if c_child <= c_parent { t } else { c_child.max(self.floor) });
        }
    }

    /// Algorithm 4 with one temperature per node: a refusal heats only the node that was blocked, so the
    /// refusals where the map forces a deviation do not heat the rest of the tree, and cheap moves elsewhere
    /// do not cool the blocked node again.
    fn local(&mut self, near: usize, c_near: f64, c_new: f64) -> bool {
        if c_new > self.c_max {
            return false;
        }
        let t = self.node_temperature[near];
        if c_new < c_near || c_new < t || level(c_near, c_new) {
            return true;
        }
        self.node_temperature[near] = t * self.ratio;
        false
    }

    /// Algorithm 4, line by line, but for a level move (`level`), which passes without touching T.
    fn thesis(&mut self, c_near: f64, c_new: f64) -> bool {
        if c_new > self.c_max {
            return false;
        }
        if c_new < c_near {
            return true;
        }
        if level(c_near, c_new) {
            return true;
        }
        if c_new < self.temperature {
            self.temperature = c_new.max(self.floor);
            true
        } else {
            self.temperature *= self.ratio;
            false
        }
    }

    /// Jaillet et al.'s Metropolis test with adaptive temperature.
    fn jaillet(&mut self, c_near: f64, c_new: f64, rng: &mut Pcg64Mcg) -> bool {
        if c_new > self.c_max {
            return false;
        }
        if c_new <= c_near {
            return true;
        }
        let p = (-(c_new - c_near) / (self.k * self.temperature)).exp();
        if rng.random::<f64>() < p {
            self.temperature = (self.temperature / self.ratio).max(self.floor);
            self.fails = 0;
            true
        } else {
            if self.fails >= self.max_fails {
                self.temperature *= self.ratio;
                self.fails = 0;
            } else {
                self.fails += 1;
            }
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::params::THESIS_TEMPERATURE_RATIO;
    use rand::SeedableRng;

    #[test]
    fn cost_is_equation_6_1() {
        let t = CostKind::Thesis;
        let q = [0.0, 0.0, 3.1, 0.0];
        assert!((config_cost(&q, 3.0, t) - 1.0).abs() < 1e-9);
        let q = [0.0, 0.0, 0.0, 2.8];
        assert!((config_cost(&q, 3.0, t) - 16.0).abs() < 1e-9);
        assert_eq!(config_cost(&[0.0, 0.0, 3.0, 0.0], 3.0, t), 0.0);
        assert!((path_cost(&[[0.0, 0.0, 3.1, 0.0], [0.0, 0.0, 2.8, 0.0]], 3.0, t) - 17.0).abs() < 1e-9);
    }

    #[test]
    fn asymmetric_cost_is_cheaper_closer() {
        let a = CostKind::Asymmetric;
        // Farther apart: equation 6.1 unchanged.
        assert!((config_cost(&[0.0, 0.0, 3.1, 0.0], 3.0, a) - 1.0).abs() < 1e-9);
        assert!((deviation_cost(0.2, a) - 16.0).abs() < 1e-9);
        // Closer: ((d − l)·5)⁴, 16× cheaper; a 0.2 m closing costs what a 0.1 m stretch does.
        assert!((config_cost(&[0.0, 0.0, 0.0, 2.8], 3.0, a) - 1.0).abs() < 1e-9);
        assert!((deviation_cost(-0.1, a) - 0.0625).abs() < 1e-12);
        assert!((deviation_cost(-0.1, CostKind::Thesis) / deviation_cost(-0.1, a) - 16.0).abs() < 1e-9);
        assert_eq!(deviation_cost(0.0, a), 0.0);
        assert!((path_cost(&[[0.0, 0.0, 3.1, 0.0], [0.0, 0.0, 2.8, 0.0]], 3.0, a) - 2.0).abs() < 1e-9);
        // Monotone away from l on both sides.
        let mut last = 0.0;
        for i in 1..100 {
            let e = i as f64 * 0.01;
            let (far, near) = (deviation_cost(e, a), deviation_cost(-e, a));
            assert!(far > near && near > last);
            last = near;
        }
    }

    #[test]
    fn thesis_test_follows_algorithm_4() {
        let params = PlanParams { initial_temperature: 1.0, min_temperature: 0.0, ..PlanParams::default() };
        let mut t = TransitionTest::new(&params, 100.0, 1);
        let mut rng = Pcg64Mcg::seed_from_u64(0);
        assert!(!t.accept(0, 0.0, 101.0, &mut rng), "above c_max");
        assert_eq!(t.temperature(), 1.0, "c_max refusal leaves T alone");
        assert!(t.accept(0, 5.0, 4.0, &mut rng), "downhill");
        assert_eq!(t.temperature(), 1.0);
        assert!(t.accept(0, 0.1, 0.5, &mut rng), "uphill below T");
        assert_eq!(t.temperature(), 0.5, "T drops to the accepted cost");
        assert!(!t.accept(0, 0.1, 0.6, &mut rng), "uphill above T");
        assert!((t.temperature() - 0.5 * THESIS_TEMPERATURE_RATIO).abs() < 1e-15);
        assert!((2f64.powf(0.8) - THESIS_TEMPERATURE_RATIO).abs() < 1e-15);
        // A level move (to rounding) above T passes and leaves T alone: holding a forced squeeze is no climb.
        let before = t.temperature();
        assert!(t.accept(0, 81.0, 81.0 * (1.0 + 1e-12), &mut rng), "level");
        assert_eq!(t.temperature(), before);
        assert!(!t.accept(0, 81.0, 81.0 * (1.0 + 1e-6), &mut rng), "a real climb is uphill");
        // Below T too a level move leaves T alone (Algorithm 4 cooled T to its cost: every move at d = l
        // elsewhere in the tree undid the heating a forced squeeze needs); an uphill one cools it.
        let hot = t.temperature();
        assert!(hot > 0.2 && t.accept(0, 0.2, 0.2, &mut rng));
        assert_eq!(t.temperature(), hot);
        assert!(t.accept(0, 0.1, 0.2, &mut rng));
        assert_eq!(t.temperature(), 0.2);
        // A tiny climb cools T to its cost (the floor, MIN_TEMPERATURE here, lies below any climb that is not level).
        assert!(t.accept(0, 0.0, 2e-9, &mut rng));
        assert_eq!(t.temperature(), 2e-9);
        assert!(t.accept(0, 0.0, 0.0, &mut rng), "zero-cost moves stay acceptable");
        assert!(!t.accept(0, 0.0, 1e-6, &mut rng));
        assert!(t.temperature() > 2e-9);
    }

    #[test]
    fn jaillet_test_adapts() {
        let params = PlanParams {
            transition: TransitionKind::Jaillet,
            initial_temperature: 1e-6,
            min_temperature: 0.0,
            jaillet_max_fails: 2,
            ..PlanParams::default()
        };
        let mut t = TransitionTest::new(&params, 100.0, 1);
        let mut rng = Pcg64Mcg::seed_from_u64(0);
        assert!(t.accept(0, 2.0, 1.0, &mut rng));
        assert!(!t.accept(0, 0.0, 101.0, &mut rng));
        // Very cold: uphill refused; the temperature rises after max_fails + 1 refusals.
        for _ in 0..3 {
            assert!(!t.accept(0, 0.0, 1.0, &mut rng));
        }
        assert!(t.temperature() > 1e-6);
    }

    #[test]
    fn local_test_heats_only_the_blocked_node() {
        let params = PlanParams {
            transition: TransitionKind::Local,
            initial_temperature: 1.0,
            min_temperature: 0.5,
            ..PlanParams::default()
        };
        let mut t = TransitionTest::new(&params, 100.0, 1);
        let mut rng = Pcg64Mcg::seed_from_u64(0);
        assert!(t.accept(0, 0.0, 0.0, &mut rng), "level move below T");
        t.added(1, 0, 0.0, 0.0);
        assert!(!t.accept(0, 0.0, 101.0, &mut rng), "above c_max");
        assert!(!t.accept(1, 0.0, 2.0, &mut rng), "uphill above node 1's T");
        assert!((t.node_temperature[1] - THESIS_TEMPERATURE_RATIO).abs() < 1e-15);
        assert_eq!(t.node_temperature[0], 1.0, "node 0 stays as it was");
        assert!(!t.accept(1, 0.0, 2.0, &mut rng));
        assert!(t.accept(1, 0.0, 2.0, &mut rng), "node 1 heated past 2 after two refusals");
        t.added(2, 1, 0.0, 2.0);
        assert_eq!(t.node_temperature[2], 2.0, "an uphill child starts at its own cost");
        assert!(t.accept(2, 2.0, 1.0, &mut rng), "downhill");
        t.added(3, 2, 2.0, 1.0);
        assert_eq!(t.node_temperature[3], 2.0, "a downhill child inherits its parent's temperature");
        t.added(4, 0, 0.0, 0.1);
        assert_eq!(t.node_temperature[4], 0.5, "the floor");
        assert!(!t.accept(0, 0.0, 1.5, &mut rng), "node 0 is still cold");
    }
}
