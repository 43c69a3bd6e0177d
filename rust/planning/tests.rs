//! Planner tests on a small analytic configuration space (axis-aligned box obstacles, sampled checks).

use super::*;
use std::f64::consts::PI;

/// A rectangle with box obstacles; UAV discs and the object segment (thickened by `half_width`) must stay
/// clear. Checks sample the segment and the motion finely: slow but independent of the collision world.
struct BoxSpace {
    bounds: [f64; 4],
    boxes: Vec<[f64; 4]>,
    radius: f64,
    half_width: f64,
    min_d: f64,
    max_d: f64,
}

impl BoxSpace {
    /// Metres from `p` (inside the bounds) to the bounds' edges or the nearest box.
    fn point_distance(&self, p: [f64; 2]) -> f64 {
        let [x0, y0, x1, y1] = self.bounds;
        let edge = (p[0] - x0).min(x1 - p[0]).min(p[1] - y0).min(y1 - p[1]);
        self.boxes.iter().fold(edge, |m, b| {
            let dx = (b[0] - p[0]).max(0.0).max(p[0] - b[2]);
            let dy = (b[1] - p[1]).max(0.0).max(p[1] - b[3]);
            m.min(dx.hypot(dy))
        })
    }

    fn point_clear(&self, p: [f64; 2], r: f64) -> bool {
        let [x0, y0, x1, y1] = self.bounds;
        if p[0] - r < x0 || p[0] + r > x1 || p[1] - r < y0 || p[1] + r > y1 {
            return false;
        }
        self.boxes.iter().all(|b| {
            let dx = (b[0] - p[0]).max(0.0).max(p[0] - b[2]);
            let dy = (b[1] - p[1]).max(0.0).max(p[1] - b[3]);
            dx * dx + dy * dy > r * r
        })
    }
}

impl ConfigSpace for BoxSpace {
    fn config_feasible(&self, q: &Config) -> bool {
        let d = uav_distance(q);
        if d < self.min_d || d > self.max_d {
            return false;
        }
        if !self.point_clear([q[0], q[1]], self.radius) || !self.point_clear([q[2], q[3]], self.radius) {
            return false;
        }
        let n = (d / 0.05).ceil() as usize;
        (0..=n).all(|i| {
            let t = i as f64 / n as f64;
            self.point_clear([q[0] + (q[2] - q[0]) * t, q[1] + (q[3] - q[1]) * t], self.half_width)
        })
    }

    fn motion_feasible(&self, a: &Config, b: &Config) -> bool {
        let len = (b[0] - a[0]).hypot(b[1] - a[1]).max((b[2] - a[2]).hypot(b[3] - a[3]));
        let n = ((len / 0.02).ceil() as usize).max(1);
        (0..=n).all(|i| {
            let t = i as f64 / n as f64;
            let q = [0, 1, 2, 3].map(|k| a[k] + (b[k] - a[k]) * t);
            self.config_feasible(&q)
        })
    }

    fn body_motion_feasible(&self, a: &Config, b: &Config) -> bool {
        let motion = refine::straight_body_motion(a, b);
        let (lo, hi) = motion.distance_range();
        if lo < self.min_d || hi > self.max_d {
            return false;
        }
        let n = 200;
        (0..=n).all(|i| self.config_feasible(&motion.at(i as f64 / n as f64)))
    }

    fn bounds(&self) -> [f64; 4] {
        self.bounds
    }

    /// A lower bound: the discs' distances exactly, the object's at points 2 cm apart less half that spacing.
    fn pair_clearance(&self, q: &Config) -> Option<f64> {
        let mut room =
            (self.point_distance([q[0], q[1]]) - self.radius).min(self.point_distance([q[2], q[3]]) - self.radius);
        let n = (uav_distance(q) / 0.02).ceil() as usize;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let p = [q[0] + (q[2] - q[0]) * t, q[1] + (q[3] - q[1]) * t];
            room = room.min(self.point_distance(p) - self.half_width - 0.01);
        }
        Some(room.max(0.0))
    }

    fn room_to_spin(&self, centre: [f64; 2], d: f64) -> bool {
        self.point_distance(centre) >= (0.5 * d + self.radius).max((0.5 * d).hypot(self.half_width))
    }
}

fn pair(cx: f64, cy: f64, yaw_deg: f64, d: f64) -> Config {
    let (s, c) = yaw_deg.to_radians().sin_cos();
    [cx - 0.5 * d * c, cy - 0.5 * d * s, cx + 0.5 * d * c, cy + 0.5 * d * s]
}

fn open_space() -> (BoxSpace, Problem) {
    let space = BoxSpace {
        bounds: [0.0, 0.0, 20.0, 10.0],
        boxes: vec![],
        radius: 0.4,
        half_width: 0.2,
        min_d: 2.2,
        max_d: 3.4,
    };
    let problem = Problem {
        start: pair(3.0, 5.0, 0.0, 3.0),
        goal: pair(17.0, 5.0, 90.0, 3.0),
        ideal_distance: 3.0,
        min_distance: 2.2,
        max_distance: 3.4,
    };
    (space, problem)
}

/// A wall across the map at x = 9..11 with a gap of `gap` metres around y = 5.
fn wall(gap: f64) -> (BoxSpace, Problem, Vec<[f64; 2]>) {
    let (mut space, problem) = open_space();
    space.boxes = vec![[9.0, 0.0, 11.0, 5.0 - gap / 2.0], [9.0, 5.0 + gap / 2.0, 11.0, 10.0]];
    let problem = Problem { goal: pair(17.0, 5.0, 0.0, 3.0), ..problem };
    let guide = vec![[3.0, 5.0], [8.0, 5.0], [12.0, 5.0], [17.0, 5.0]];
    (space, problem, guide)
}

fn params(algorithm: Algorithm, seed: u64) -> PlanParams {
    PlanParams { seed, ..PlanParams::for_algorithm(algorithm) }
}

/// The independent check: ends, node and edge feasibility, step lengths.
fn check_path(space: &BoxSpace, problem: &Problem, out: &PlanOutcome, params: &PlanParams) {
    assert!(out.success, "no path: {:?}", out.stop);
    assert_eq!(out.stop, StopReason::GoalReached);
    assert_eq!(out.path[0], problem.start);
    assert_eq!(*out.path.last().unwrap(), problem.goal);
    for q in &out.path {
        assert!(space.config_feasible(q));
        let d = uav_distance(q);
        assert!(d >= problem.min_distance && d <= problem.max_distance);
    }
    for w in out.path.windows(2) {
        assert!(space.motion_feasible(&w[0], &w[1]));
        for k in [0, 2] {
            let m = (w[1][k] - w[0][k]).hypot(w[1][k + 1] - w[0][k + 1]);
            assert!(m <= params.step.max(params.goal_tolerance) + 1e-9, "UAV moved {m}");
        }
    }
    assert!((out.path_cost - path_cost(&out.path, problem.ideal_distance, params.cost)).abs() < 1e-9);
}

#[test]
fn every_planner_crosses_open_space() {
    let (space, problem) = open_space();
    let guide = [[3.0, 5.0], [17.0, 5.0]];
    for algorithm in [Algorithm::Rrt, Algorithm::RrtPath, Algorithm::Trrt, Algorithm::TrrtPath] {
        let p = params(algorithm, 7);
        let out = plan(&space, &problem, Some(&guide), &p).unwrap();
        check_path(&space, &problem, &out, &p);
        assert_eq!(out.tree_nodes.len(), out.tree_parents.len());
        // Every node but the root and the goal's connecting node came from one iteration (in open space the
        // body expansion wastes none: there may be exactly that many).
        assert!(out.iterations + 2 >= out.tree_nodes.len());
        // Nothing forces a deviation on the way: the body expansion keeps every path node at the ideal distance.
        for q in out.path.iter() {
            assert!((uav_distance(q) - problem.ideal_distance).abs() < 1e-9, "{algorithm:?}: d = {}", uav_distance(q));
        }
        assert!(out.path_cost < 1e-20);
    }
}

#[test]
fn every_tree_edge_is_feasible() {
    let (space, problem, guide) = wall(1.6);
    let p = params(Algorithm::TrrtPath, 3);
    let out = plan(&space, &problem, Some(&guide), &p).unwrap();
    check_path(&space, &problem, &out, &p);
    for (i, q) in out.tree_nodes.iter().enumerate().skip(1) {
        let parent = &out.tree_nodes[out.tree_parents[i] as usize];
        assert!(space.config_feasible(q));
        assert!(space.motion_feasible(parent, q));
    }
}

#[test]
fn seeded_runs_repeat_exactly() {
    let (space, problem, guide) = wall(1.6);
    for algorithm in [Algorithm::Rrt, Algorithm::TrrtPath] {
        let a = plan(&space, &problem, Some(&guide), &params(algorithm, 11)).unwrap();
        let b = plan(&space, &problem, Some(&guide), &params(algorithm, 11)).unwrap();
        let c = plan(&space, &problem, Some(&guide), &params(algorithm, 12)).unwrap();
        assert_eq!(a.path, b.path);
        assert_eq!(a.tree_nodes, b.tree_nodes);
        assert_eq!(a.iterations, b.iterations);
        assert_ne!(a.tree_nodes, c.tree_nodes);
    }
}

#[test]
fn guided_planners_pass_the_gap_and_trrt_path_is_cheaper() {
    let (space, problem, guide) = wall(1.6);
    let mut rrt_path = Vec::new();
    let mut trrt_path = Vec::new();
    for seed in 0..10 {
        let p = params(Algorithm::RrtPath, seed);
        let out = plan(&space, &problem, Some(&guide), &p).unwrap();
        check_path(&space, &problem, &out, &p);
        rrt_path.push(out.path_cost);
        let p = params(Algorithm::TrrtPath, seed);
        let out = plan(&space, &problem, Some(&guide), &p).unwrap();
        check_path(&space, &problem, &out, &p);
        trrt_path.push(out.path_cost);
    }
    rrt_path.sort_by(f64::total_cmp);
    trrt_path.sort_by(f64::total_cmp);
    assert!(trrt_path[5] * 10.0 < rrt_path[5], "T-RRT-Path {trrt_path:?} vs RRT-Path {rrt_path:?}");
    // The 1.6 m gap is twice as wide as the pair turned in line: nothing forces a deviation, and T-RRT-Path's
    // paths keep the ideal distance but for a few centimetres (eq. 6.1 below 1: |d − l| < 0.1 m everywhere).
    assert!(trrt_path[9] < 1.0, "T-RRT-Path {trrt_path:?}");
}

#[test]
fn the_asymmetric_cost_prices_the_path_and_sets_c_max() {
    // The body expansion keeps d = l wherever the map allows, so only a deviation the problem forces tells the
    // kinds apart: the pair puts its load down closed up, 0.6 m short of the ideal distance.
    let (space, problem, guide) = wall(1.6);
    let problem = Problem { goal: pair(17.0, 5.0, 0.0, 2.4), ..problem };
    let l = problem.ideal_distance;
    for algorithm in [Algorithm::Rrt, Algorithm::RrtPath, Algorithm::Trrt, Algorithm::TrrtPath] {
        let thesis = params(algorithm, 5);
        let asymmetric = PlanParams { cost: CostKind::Asymmetric, ..thesis.clone() };
        let (a, b) = (
            plan(&space, &problem, Some(&guide), &thesis).unwrap(),
            plan(&space, &problem, Some(&guide), &asymmetric).unwrap(),
        );
        check_path(&space, &problem, &a, &thesis);
        check_path(&space, &problem, &b, &asymmetric);
        // The goal's closing in costs 16× less under the asymmetric kind, and each plan prices its path in its own.
        assert!((a.path_cost - path_cost(&a.path, l, CostKind::Thesis)).abs() <= 1e-9 * (1.0 + a.path_cost));
        let goal_costs = [CostKind::Thesis, CostKind::Asymmetric].map(|k| config_cost(&problem.goal, l, k));
        assert!((goal_costs[0] - 1296.0).abs() < 1e-9 && (goal_costs[1] - 81.0).abs() < 1e-9, "{goal_costs:?}");
        assert!(b.path_cost >= goal_costs[1] && b.path_cost < a.path_cost, "{algorithm:?}");
        // Every reported cost is the plan's own kind, and the statistics agree with the planner's node sum.
        let s = path_statistics(&b.path, l, CostKind::Asymmetric).unwrap();
        assert!((s.path_cost - b.path_cost).abs() <= 1e-9 * (1.0 + b.path_cost));
        // c_max is the cost at the dearer distance limit under each kind: 4096 (min, 0.8 m closer) under
        // eq. 6.1, 256 (max, 0.4 m farther; min costs 256 too) under the asymmetric cost.
        assert!((a.c_max - 4096.0).abs() < 1e-9 && (b.c_max - 256.0).abs() < 1e-9, "{} {}", a.c_max, b.c_max);
        assert_eq!(a.c_max, default_c_max(&problem, CostKind::Thesis));
        assert_eq!(b.c_max, default_c_max(&problem, CostKind::Asymmetric));
    }
}

#[test]
fn jaillet_transition_test_plans_too() {
    let (space, problem, guide) = wall(1.6);
    let p = PlanParams { transition: TransitionKind::Jaillet, ..params(Algorithm::TrrtPath, 5) };
    let out = plan(&space, &problem, Some(&guide), &p).unwrap();
    check_path(&space, &problem, &out, &p);
}

#[test]
fn a_closed_wall_stops_at_the_node_limit() {
    let (mut space, problem, guide) = wall(1.6);
    space.boxes = vec![[9.0, 0.0, 11.0, 10.0]];
    let p = PlanParams { max_nodes: 60, ..params(Algorithm::RrtPath, 1) };
    let out = plan(&space, &problem, Some(&guide), &p).unwrap();
    assert!(!out.success);
    assert_eq!(out.stop, StopReason::NodeLimit);
    assert!(out.path.is_empty());
    assert_eq!(out.tree_nodes.len(), 60);
    let p = PlanParams { max_iterations: 50, ..params(Algorithm::Rrt, 1) };
    let out = plan(&space, &problem, Some(&guide), &p).unwrap();
    assert_eq!(out.stop, StopReason::IterationLimit);
    assert_eq!(out.iterations, 50);
}

#[test]
fn start_at_goal_and_bad_input() {
    let (space, problem) = open_space();
    let at_goal = Problem { goal: problem.start, ..problem };
    let out = plan(&space, &at_goal, None, &params(Algorithm::Rrt, 1)).unwrap();
    assert!(out.success);
    assert_eq!(out.path, vec![problem.start]);
    assert!(plan(&space, &problem, None, &params(Algorithm::RrtPath, 1)).is_err(), "guided without a guide");
    let bad = Problem { start: pair(0.0, 0.0, 0.0, 3.0), ..problem };
    assert!(plan(&space, &bad, None, &params(Algorithm::Rrt, 1)).is_err(), "infeasible start");
    let p = PlanParams { step: -1.0, ..params(Algorithm::Rrt, 1) };
    assert!(plan(&space, &problem, None, &p).is_err());
}

/// narrow-passage-1.yaml built by hand: a 40 × 20 m map, a 2 m thick wall at x = 19..21 with a 2 m gap.
#[test]
fn trrt_path_crosses_narrow_passage_1_on_the_collision_world() {
    use crate::world::{Formation, Obstacle, World, WorldSpec};
    let rect = |x0: f64, y0: f64, x1: f64, y1: f64| Obstacle::Polygon(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]);
    let world = World::new(WorldSpec {
        border: vec![[0.0, 0.0], [40.0, 0.0], [40.0, 20.0], [0.0, 20.0]],
        obstacles: vec![rect(19.0, 0.0, 21.0, 9.0), rect(19.0, 11.0, 21.0, 20.0)],
        formation: Formation {
            ideal_distance: 3.0,
            min_distance: 2.2,
            max_distance: 3.4,
            uav_radius: 0.5,
            object_width: 0.4,
        },
    })
    .unwrap();
    let problem = Problem::on_world(&world, pair(6.0, 10.0, 90.0, 3.0), pair(34.0, 10.0, 90.0, 3.0));
    let guide = [[6.0, 10.0], [15.0, 10.0], [25.0, 10.0], [34.0, 10.0]];
    for seed in 0..5 {
        let p = params(Algorithm::TrrtPath, seed);
        let out = plan(&world, &problem, Some(&guide), &p).unwrap();
        assert!(out.success, "seed {seed}: {:?}", out.stop);
        assert_eq!(out.path[0], problem.start);
        assert_eq!(*out.path.last().unwrap(), problem.goal);
        for w in out.path.windows(2) {
            assert!(world.motion_feasible(&w[0], &w[1]));
        }
        for (i, q) in out.tree_nodes.iter().enumerate().skip(1) {
            assert!(world.motion_feasible(&out.tree_nodes[out.tree_parents[i] as usize], q));
        }
        // It went through the gap: some node has its object centre inside the wall's x range.
        assert!(out.path.iter().any(|q| (19.0..=21.0).contains(&centre(q)[0])));
    }
}

/// A corridor `width` wide from one room to another with a right-angle elbow (outer corner at (14, 3 − w/2)),
/// built exactly: the pair at its ideal distance (3 m) cannot turn the elbow when `width` is 1.5 m (the ladder
/// chord of a 90° corner, 2·(w − r − h·cos 45°)/sin 45°, is 2.71 m), so every path closes up by ~0.3 m or more.
fn elbow(width: f64) -> (crate::world::World, Problem, Vec<[f64; 2]>) {
    use crate::world::{Formation, World, WorldSpec};
    let (lo, hi) = (3.0 - width / 2.0, 3.0 + width / 2.0);
    let x = 14.0 - width; // the vertical leg's left wall
    let border = vec![
        [0.0, 0.0],
        [7.0, 0.0],
        [7.0, lo],
        [14.0, lo],
        [14.0, 13.0],
        [20.0, 13.0],
        [20.0, 20.0],
        [10.0, 20.0],
        [10.0, 13.0],
        [x, 13.0],
        [x, hi],
        [7.0, hi],
        [7.0, 7.0],
        [0.0, 7.0],
    ];
    let world = World::new(WorldSpec {
        border,
        obstacles: vec![],
        formation: Formation {
            ideal_distance: 3.0,
            min_distance: 2.2,
            max_distance: 3.4,
            uav_radius: 0.4,
            object_width: 0.4,
        },
    })
    .unwrap();
    let problem = Problem::on_world(&world, pair(3.5, 3.0, 0.0, 3.0), pair(15.0, 16.5, 0.0, 3.0));
    let guide = vec![[3.5, 3.0], [14.0 - width / 2.0, 3.0], [14.0 - width / 2.0, 14.0], [15.0, 16.5]];
    (world, problem, guide)
}

/// Ends, feasibility of every node and motion in the exact world, one step per UAV per motion.
fn check_world_path(world: &crate::world::World, problem: &Problem, out: &PlanOutcome, params: &PlanParams) {
    assert!(out.success, "no path: {:?}", out.stop);
    assert_eq!(out.path[0], problem.start);
    assert_eq!(*out.path.last().unwrap(), problem.goal);
    for w in out.path.windows(2) {
        assert!(world.motion_feasible(&w[0], &w[1]));
        assert!(sampling::longest_uav_move(&w[0], &w[1]) <= params.step.max(params.goal_tolerance) + 1e-9);
    }
    assert!(
        (out.path_cost - path_cost(&out.path, problem.ideal_distance, params.cost)).abs()
            <= 1e-9 * (1.0 + out.path_cost)
    );
}

#[test]
fn tightening_and_relaxation_never_deform_more_than_the_first_path() {
    let (world, problem, guide) = elbow(1.5);
    let l = problem.ideal_distance;
    let mut gained = 0;
    for seed in 0..4 {
        // (Tightening is off by default: the relaxation alone, and both.)
        let rounds = if seed % 2 == 0 { 0 } else { 8 };
        let p = PlanParams { tighten_rounds: rounds, ..params(Algorithm::TrrtPath, seed) };
        let out = plan(&world, &problem, Some(&guide), &p).unwrap();
        check_world_path(&world, &problem, &out, &p);
        let first = out.first_deviation.unwrap();
        let last = path_deviation(&out.path, l);
        assert!(first > 0.25, "seed {seed}: the elbow forces a squeeze, the first path has {first}");
        assert!(last <= first + 1e-12, "seed {seed}: {last} after {first}");
        // A round that failed says no search found a path in its band, not that none exists: the relaxation
        // may end below the floor, never the floor above the first path.
        assert!(out.tightening_floor <= first, "seed {seed}: floor {} above {first}", out.tightening_floor);
        gained += (last < first - 0.01) as usize;
        // Without tightening and relaxation the same seed gives the first path itself.
        let bare = PlanParams { tighten_rounds: 0, relax_sweeps: 0, ..p.clone() };
        let alone = plan(&world, &problem, Some(&guide), &bare).unwrap();
        assert!((path_deviation(&alone.path, l) - first).abs() < 1e-12 && alone.tightening_rounds == 0);
    }
    assert!(gained >= 2, "tightening and relaxation lowered the deformation on {gained} of 4 seeds");
}

#[test]
fn the_local_test_tightens_too() {
    // A tightening round grows the part of the tree within its band: the local test keeps a temperature for each
    // of those nodes (it indexed past its one root temperature before).
    let (world, problem, guide) = elbow(1.5);
    for seed in 0..2 {
        let p =
            PlanParams { transition: TransitionKind::Local, tighten_rounds: 8, ..params(Algorithm::TrrtPath, seed) };
        let out = plan(&world, &problem, Some(&guide), &p).unwrap();
        check_world_path(&world, &problem, &out, &p);
        assert!(out.tightening_rounds > 0, "seed {seed}: the elbow's squeeze is tightened");
        assert!(path_deviation(&out.path, problem.ideal_distance) <= out.first_deviation.unwrap() + 1e-12);
    }
}

#[test]
fn narrow_places_lie_along_corridors_and_corners_draw_more_samples() {
    // The elbow of 1.5 m: a 7 m room, a leg along +x (y 2.25–3.75, x 7–14), a leg along +y (x 12.5–14).
    let (world, problem, _) = elbow(1.5);
    let l = problem.ideal_distance;
    let axis_gap = |a: f64, b: f64| {
        let g = (a - b).rem_euclid(PI);
        g.min(PI - g)
    };
    let along = world.narrow_axis([9.0, 3.2], l).expect("the +x leg is narrow");
    assert!(axis_gap(along, 0.0) < 1e-9, "{along}");
    let up = world.narrow_axis([13.1, 8.0], l).expect("the +y leg is narrow");
    assert!(axis_gap(up, 0.5 * PI) < 1e-9, "{up}");
    assert_eq!(world.narrow_axis([3.5, 3.5], l), None, "the room's middle: the pair can spin");
    assert_eq!(world.narrow_axis([1.0, 3.5], l), None, "by the room's wall, with room across");
    assert_eq!(world.narrow_axis([9.0, 1.0], l), None, "outside the border");
    // Corners draw more of the narrow samples than their share of the narrow places.
    let bounds = world.bounds();
    let (lo, hi) = (problem.min_distance, problem.max_distance);
    let corner_share = |keep: f64| {
        let mut rng = Pcg64Mcg::seed_from_u64(3);
        let (mut corner, mut all) = (0, 0);
        for _ in 0..4000 {
            if let Some(Sample::Unordered([a, _])) =
                sampling::narrow_sample(&world, &mut rng, bounds, l, lo, hi, 0.26, 0.5, keep)
            {
                let c = centre(&a);
                assert!(world.narrow_axis(c, l).is_some(), "{c:?}");
                all += 1;
                corner += (norm(c[0] - 13.25, c[1] - 3.0) < 2.0) as usize;
            }
        }
        corner as f64 / all as f64
    };
    let (uniform, biased) = (corner_share(1.0), corner_share(0.25));
    assert!(biased > 1.5 * uniform, "corner share {biased} against {uniform} uniform over the narrow places");
}

#[test]
fn trrt_closes_up_through_the_elbow_and_sliding_helps() {
    // Uniform samples beyond the elbow pull the corridor's front nodes into the walls; sliding toward them along
    // the pair's axis, and level moves that leave T heated for the squeeze, take T-RRT through. Sliding's gain is
    // measured with uniform samples and Algorithm 4's one temperature (T-RRT's defaults before its narrow samples
    // and local test, which cross this elbow with or without sliding).
    let (world, problem, _) = elbow(1.5);
    let (mut with, mut without, mut defaults) = (0, 0, 0);
    for seed in 0..6 {
        let d = params(Algorithm::Trrt, seed);
        assert!(d.slide, "T-RRT slides by default");
        let out = plan(&world, &problem, None, &d).unwrap();
        if out.success {
            check_world_path(&world, &problem, &out, &d);
            defaults += 1;
        }
        let p = PlanParams { narrow_share: 0.0, transition: TransitionKind::Thesis, ..d };
        let out = plan(&world, &problem, None, &p).unwrap();
        if out.success {
            check_world_path(&world, &problem, &out, &p);
            assert!(out.first_deviation.unwrap() > 0.25, "seed {seed}: the elbow forces a squeeze");
            with += 1;
        }
        let bare = PlanParams { slide: false, ..p };
        without += plan(&world, &problem, None, &bare).unwrap().success as usize;
    }
    assert!(with >= 5 && with > without, "T-RRT crossed the elbow on {with} of 6 seeds, {without} without sliding");
    assert_eq!(defaults, 6, "T-RRT with its defaults crossed the elbow on {defaults} of 6 seeds");
}

#[test]
fn cost_blind_planners_are_neither_tightened_nor_relaxed() {
    let (world, problem, guide) = elbow(1.5);
    let p = params(Algorithm::RrtPath, 1);
    let out = plan(&world, &problem, Some(&guide), &p).unwrap();
    check_world_path(&world, &problem, &out, &p);
    assert_eq!((out.tightening_rounds, out.relaxed_moves), (0, 0));
    assert_eq!(out.first_deviation, Some(path_deviation(&out.path, problem.ideal_distance)));
}

#[test]
fn trrt_planners_reach_a_start_and_a_goal_closed_up() {
    // The load picked up and put down 0.6 m closed up (eq. 6.1: cost 1296 at both ends).
    let (space, problem, guide) = wall(1.6);
    let problem = Problem { start: pair(3.0, 5.0, 0.0, 2.4), goal: pair(17.0, 5.0, 0.0, 2.4), ..problem };
    for algorithm in [Algorithm::Trrt, Algorithm::TrrtPath] {
        for seed in 0..3 {
            let p = params(algorithm, seed);
            let out = plan(&space, &problem, Some(&guide), &p).unwrap();
            check_path(&space, &problem, &out, &p);
            // No path deviates less than its ends; tightening never asks a round for less.
            assert!(out.tightening_floor >= 0.6 - 1e-9, "{algorithm:?} seed {seed}: {}", out.tightening_floor);
        }
    }
    // A goal stretched to the limit (3.4 m, 0.4 m over l).
    let stretched = Problem { goal: pair(17.0, 5.0, 0.0, 3.4), ..problem };
    let p = params(Algorithm::TrrtPath, 1);
    let out = plan(&space, &stretched, Some(&guide), &p).unwrap();
    check_path(&space, &stretched, &out, &p);
}

#[test]
fn the_guides_heading_condition_asks_what_each_stretch_allows() {
    // The elbow of 1.5 m: an open room, a narrow straight leg along +x, a right-angle bend, a narrow leg along +y.
    let (world, problem, guide) = elbow(1.5);
    let p = params(Algorithm::TrrtPath, 1);
    let course = Course::new(&world, &problem, resample_guide(&guide, p.guide_spacing), &p);
    let l = problem.ideal_distance;
    let deg = |a: f64| a.to_degrees().rem_euclid(360.0);
    let at = |i: usize, heading: f64, d: f64| {
        let g = course.points[i];
        pair(g[0], g[1], heading, d)
    };
    let (mut directed, mut axis, mut bend) = (0, 0, 0);
    for i in 0..course.points.len() - 1 {
        let yaw = deg(course.yaws[i]);
        let ahead = course.passed(i, &at(i, yaw, 2.4), &p);
        let reversed = course.passed(i, &at(i, yaw + 180.0, 2.4), &p);
        assert!(ahead, "point {i} ({:?}): the guide's own heading always passes", course.kinds[i]);
        // Crosswise to the guide (and, at a bend, to its way out too) never passes.
        let exit = match course.kinds[i] {
            HeadingKind::Bend { exit } => Some(deg(exit)),
            _ => None,
        };
        let gap = |a: f64, b: f64| {
            let d = (a - b).rem_euclid(180.0);
            d.min(180.0 - d)
        };
        let across = [90.0, 45.0, 135.0]
            .map(|o| yaw + o)
            .into_iter()
            .find(|&h| exit.is_none_or(|e| gap(h, e) > p.guide_yaw_tolerance.to_degrees() + 5.0))
            .expect("a heading across both");
        assert!(!course.passed(i, &at(i, across, 2.4), &p), "point {i} ({:?}): crosswise", course.kinds[i]);
        match course.kinds[i] {
            // In the room the pair can spin: it must face the guide's way (UAV 2 ahead).
            HeadingKind::Directed => {
                directed += 1;
                assert!(!reversed, "point {i}: the room asks for the guide's way round");
            }
            // In a narrow straight leg it cannot turn round: either end first.
            HeadingKind::Axis => {
                axis += 1;
                assert!(reversed, "point {i}: a narrow leg takes either end first");
            }
            // At the bend: the guide's way through it, or lying along the way out, either end first.
            HeadingKind::Bend { exit } => {
                bend += 1;
                let e = deg(exit);
                assert!(course.passed(i, &at(i, e, 2.4), &p) && course.passed(i, &at(i, e + 180.0, 2.4), &p));
            }
        }
        // A node far from the point never moves the index on, whatever its heading.
        let g = course.points[i];
        let off = pair(g[0] + 2.0 * p.guide_tolerance, g[1], yaw, l);
        assert!(!course.passed(i, &off, &p));
    }
    assert!(directed > 0 && axis > 0 && bend > 0, "{directed} directed, {axis} axis, {bend} bend points");
    // The heading condition is what holds the index back: with it switched off a crosswise pair passes.
    let free = PlanParams { guide_yaw_tolerance: f64::INFINITY, ..p.clone() };
    let i = course.kinds.iter().position(|k| *k == HeadingKind::Axis).unwrap();
    assert!(course.passed(i, &at(i, deg(course.yaws[i]) + 90.0, 2.4), &free));
}
