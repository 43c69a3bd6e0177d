use super::*;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

const FORMATION: Formation =
    Formation { ideal_distance: 3.0, min_distance: 2.2, max_distance: 3.4, uav_radius: 0.5, object_width: 0.4 };

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

fn world(obstacles: Vec<Obstacle>) -> World {
    World::new(WorldSpec { border: rect(0.0, 0.0, 40.0, 20.0), obstacles, formation: FORMATION }).unwrap()
}

/// A U-shaped obstacle opening upwards: its notch is x in [12, 18], y in [4, 10].
fn u_shape() -> Obstacle {
    Obstacle::Polygon(vec![
        [10.0, 2.0],
        [20.0, 2.0],
        [20.0, 10.0],
        [18.0, 10.0],
        [18.0, 4.0],
        [12.0, 4.0],
        [12.0, 10.0],
        [10.0, 10.0],
    ])
}

fn horizontal(cx: f64, cy: f64, d: f64) -> Config {
    [cx - d / 2.0, cy, cx + d / 2.0, cy]
}

#[test]
fn uav_disc_entering_a_concave_notch() {
    let w = world(vec![u_shape()]);
    assert!(w.piece_count(0) >= 3, "a U needs at least three convex pieces");
    // Pair vertical inside the notch, centred: discs 2.5 m from both walls, fine.
    assert!(w.config_feasible(&[15.0, 5.0, 15.0, 8.0]));
    assert_eq!(w.explain(&[15.0, 5.0, 15.0, 8.0]), None);
    // Shifted 2.6 m to the right: UAV discs (r 0.5) reach x = 18.1 > 18, the notch's right wall.
    let q = [17.6, 5.0, 17.6, 8.0];
    assert!(!w.config_feasible(&q));
    assert_eq!(w.explain(&q), Some(Infeasibility::Collision { part: Part::Uav1, obstacle: 0 }));
    // Lowered so that UAV1 touches the notch's floor at y = 4 (centre 4.4, radius 0.5).
    assert!(!w.config_feasible(&[15.0, 4.4, 15.0, 7.4]));
    assert!(w.config_feasible(&[15.0, 4.6, 15.0, 7.6]));
}

#[test]
fn object_crossing_a_thin_wall_while_both_uavs_are_free() {
    let w = world(vec![Obstacle::Polygon(rect(19.95, 5.0, 20.05, 15.0))]);
    let q = horizontal(20.0, 10.0, 3.0);
    assert!(!w.config_feasible(&q));
    assert_eq!(w.explain(&q), Some(Infeasibility::Collision { part: Part::Object, obstacle: 0 }));
    // The discs alone are clear of the wall: 1.5 m - 0.5 m - 0.05 m away.
    assert!(w.clearance([q[0], q[1]]) > 0.9 && w.clearance([q[2], q[3]]) > 0.9);
    assert!(w.config_feasible(&horizontal(10.0, 10.0, 3.0)));
}

#[test]
fn motion_through_a_pole_is_caught_although_both_ends_are_free() {
    let w = world(vec![Obstacle::Circle { center: [20.0, 10.0], radius: 0.05 }]);
    let a = [14.0, 8.5, 17.0, 8.5];
    let b = [23.0, 11.5, 26.0, 11.5];
    assert!(w.config_feasible(&a) && w.config_feasible(&b));
    assert!(!w.motion_feasible(&a, &b), "the object sweeps over the pole at t = 0.5");
    let c = [23.0, 8.5, 26.0, 8.5];
    assert!(w.motion_feasible(&a, &c), "a motion that passes 1.5 m below the pole is free");
}

#[test]
fn distance_bounds_are_inclusive() {
    let w = world(vec![]);
    for d in [2.2, 3.0, 3.4] {
        assert!(w.config_feasible(&horizontal(20.0, 10.0, d)), "d = {d}");
    }
    assert!(
        matches!(w.explain(&horizontal(20.0, 10.0, 2.1)), Some(Infeasibility::TooClose { distance }) if (distance - 2.1).abs() < 1e-9)
    );
    assert!(matches!(w.explain(&horizontal(20.0, 10.0, 3.5)), Some(Infeasibility::TooFar { .. })));
    // Rotating in place by 180° through linear interpolation brings the UAVs together: not a feasible motion.
    let a = horizontal(20.0, 10.0, 3.0);
    let b = [a[2], a[3], a[0], a[1]];
    assert!(!w.motion_feasible(&a, &b));
}

#[test]
fn configurations_outside_or_across_the_border() {
    let w = world(vec![]);
    assert!(!w.config_feasible(&horizontal(45.0, 10.0, 3.0)));
    assert_eq!(w.explain(&horizontal(45.0, 10.0, 3.0)), Some(Infeasibility::OutsideBorder { part: Part::Uav1 }));
    let across = horizontal(20.0, 19.7, 3.0);
    assert!(!w.config_feasible(&across));
    assert!(matches!(w.explain(&across), Some(Infeasibility::OutsideBorder { .. })));
    assert!(w.config_feasible(&horizontal(20.0, 19.4, 3.0)));
}

#[test]
fn clearance_of_points() {
    let w = world(vec![Obstacle::Circle { center: [10.0, 10.0], radius: 1.0 }]);
    assert!((w.clearance([13.0, 10.0]) - 2.0).abs() < 1e-12);
    assert!((w.clearance([1.0, 15.0]) - 1.0).abs() < 1e-12, "nearest is the border");
    assert_eq!(w.clearance([10.2, 10.0]), 0.0);
    assert_eq!(w.clearance([-1.0, 10.0]), 0.0);
}

#[test]
fn obstacles_wholly_outside_the_border_are_reported() {
    let w = world(vec![
        Obstacle::Polygon(rect(50.0, 5.0, 52.0, 7.0)),
        Obstacle::Polygon(rect(38.0, 5.0, 42.0, 7.0)),
        Obstacle::Circle { center: [-5.0, 5.0], radius: 1.0 },
        Obstacle::Circle { center: [5.0, 5.0], radius: 1.0 },
    ]);
    assert_eq!(w.obstacles_outside_border(), &[0, 2]);
}

#[test]
fn bad_geometry_is_an_error_not_a_panic() {
    let bow = Obstacle::Polygon(vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]);
    let err = World::new(WorldSpec { border: rect(0.0, 0.0, 10.0, 10.0), obstacles: vec![bow], formation: FORMATION });
    assert!(matches!(err, Err(CoreError::InvalidInput(m)) if m.contains("self-intersecting")));
    let two = World::new(WorldSpec { border: vec![[0.0, 0.0], [1.0, 0.0]], obstacles: vec![], formation: FORMATION });
    assert!(two.is_err());
    let bad = Formation { min_distance: 3.1, ..FORMATION };
    assert!(World::new(WorldSpec { border: rect(0.0, 0.0, 10.0, 10.0), obstacles: vec![], formation: bad }).is_err());
}

/// A random star-shaped (so simple, usually concave) polygon around `centre`.
fn random_star(rng: &mut Pcg64Mcg, centre: [f64; 2], n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|i| {
            let angle = std::f64::consts::TAU * (i as f64 + rng.random_range(0.0..0.8)) / n as f64;
            let r = rng.random_range(1.0..5.0);
            [centre[0] + r * angle.cos(), centre[1] + r * angle.sin()]
        })
        .collect()
}

#[test]
fn points_inside_a_polygon_are_exactly_those_inside_its_convex_pieces() {
    let mut rng = Pcg64Mcg::seed_from_u64(7);
    for _ in 0..60 {
        let n = rng.random_range(3..14);
        let poly = random_star(&mut rng, [20.0, 10.0], n);
        let ring: Vec<Point2<f64>> = poly.iter().map(|p| Point2::new(p[0], p[1])).collect();
        let w = world(vec![Obstacle::Polygon(poly.clone())]);
        for _ in 0..400 {
            let p = [rng.random_range(14.0..26.0), rng.random_range(4.0..16.0)];
            assert_eq!(
                point_in_poly2d(&Point2::new(p[0], p[1]), &ring),
                w.inside_obstacle(0, p),
                "polygon {poly:?}, point {p:?}"
            );
        }
    }
}

/// A pole, a thin wall and the U: every kind of feature a check could miss.
fn cluttered() -> World {
    world(vec![
        u_shape(),
        Obstacle::Circle { center: [28.0, 12.0], radius: 0.3 },
        Obstacle::Polygon(rect(30.0, 3.0, 30.2, 9.0)),
    ])
}

/// A pair centred uniformly in the box, in a uniform direction, at a uniform distance in `d`.
fn random_pair(
    rng: &mut Pcg64Mcg,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    d: std::ops::Range<f64>,
) -> Config {
    let c = [rng.random_range(x), rng.random_range(y)];
    let th: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let half = rng.random_range(d) / 2.0;
    [c[0] - half * th.cos(), c[1] - half * th.sin(), c[0] + half * th.cos(), c[1] + half * th.sin()]
}

#[test]
fn no_motion_called_feasible_passes_an_infeasible_configuration() {
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    let w = cluttered();
    let mut feasible_motions = 0;
    for _ in 0..3000 {
        let a = random_pair(&mut rng, 2.0..38.0, 2.0..18.0, 2.3..3.3);
        let mut b = random_pair(&mut rng, 2.0..38.0, 2.0..18.0, 2.3..3.3);
        // Keep motions short enough that many are feasible.
        for i in 0..4 {
            b[i] = a[i] + (b[i] - a[i]) * 0.3;
        }
        let verdict = w.motion_feasible(&a, &b);
        if w.config_feasible(&a) {
            assert_eq!(w.motion_feasible_from_feasible(&a, &b), verdict, "{a:?} -> {b:?} from a feasible start");
        }
        if verdict {
            feasible_motions += 1;
            for k in 0..=400 {
                assert!(w.config_feasible(&lerp(&a, &b, k as f64 / 400.0)), "{a:?} -> {b:?} at {k}");
            }
        }
    }
    assert!(feasible_motions > 300, "the property needs feasible motions to check: {feasible_motions}");
}

#[test]
fn coarse_bounds_never_change_a_verdict() {
    // `explain` tests every part against every piece exactly, without the coarse lattice.
    let mut rng = Pcg64Mcg::seed_from_u64(3);
    let w = cluttered();
    let (mut feasible, mut infeasible) = (0, 0);
    for _ in 0..40_000 {
        let q = random_pair(&mut rng, -1.0..41.0, -1.0..21.0, 2.2..3.4);
        let verdict = w.config_feasible(&q);
        assert_eq!(verdict, w.explain(&q).is_none(), "{q:?}");
        if verdict {
            feasible += 1
        } else {
            infeasible += 1
        }
    }
    assert!(feasible > 5000 && infeasible > 5000, "{feasible} / {infeasible}");
}

/// A random curved motion from a random pair: the end and the control point drawn like `b` of the straight
/// property test, the control point pulled off the chord.
fn random_curve(rng: &mut Pcg64Mcg) -> BezierMotion {
    let a = random_pair(rng, 2.0..38.0, 2.0..18.0, 2.3..3.3);
    let far = random_pair(rng, 2.0..38.0, 2.0..18.0, 2.3..3.3);
    let off = random_pair(rng, 2.0..38.0, 2.0..18.0, 2.3..3.3);
    let b: Config = std::array::from_fn(|i| a[i] + (far[i] - a[i]) * 0.3);
    let c: Config = std::array::from_fn(|i| (a[i] + b[i]) / 2.0 + (off[i] - a[i]) * 0.15);
    BezierMotion { start: a, control: c, end: b }
}

#[test]
fn no_curved_motion_called_feasible_passes_an_infeasible_configuration() {
    let mut rng = Pcg64Mcg::seed_from_u64(12);
    let w = cluttered();
    let mut feasible_motions = 0;
    for _ in 0..3000 {
        let motion = random_curve(&mut rng);
        if w.bezier_motion_feasible(&motion) {
            feasible_motions += 1;
            for k in 0..=400 {
                let q = motion.at(k as f64 / 400.0);
                assert!(w.config_feasible(&q), "{motion:?} at {k}");
            }
        }
    }
    assert!(feasible_motions > 300, "the property needs feasible motions to check: {feasible_motions}");
}

#[test]
fn distance_range_of_a_curve_is_exact() {
    let mut rng = Pcg64Mcg::seed_from_u64(5);
    for _ in 0..2000 {
        let motion = random_curve(&mut rng);
        let (lo, hi) = motion.distance_range();
        let n = 4000;
        let sampled = (0..=n).map(|k| uav_distance(&motion.at(k as f64 / n as f64)));
        let (s_lo, s_hi) = sampled.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), d| (a.min(d), b.max(d)));
        // the exact extremes bound every sample, and dense samples come within their spacing's reach of them
        assert!(lo <= s_lo + 1e-12 && hi >= s_hi - 1e-12, "{motion:?}: {lo}..{hi} vs sampled {s_lo}..{s_hi}");
        assert!(s_lo - lo < 1e-5 && hi - s_hi < 1e-5, "{motion:?}: {lo}..{hi} vs sampled {s_lo}..{s_hi}");
    }
}

#[test]
fn a_straight_curve_is_checked_like_the_straight_motion() {
    let mut rng = Pcg64Mcg::seed_from_u64(13);
    let w = cluttered();
    let (mut agree, mut total) = (0, 0);
    for _ in 0..1000 {
        let curve = random_curve(&mut rng);
        let (a, b) = (curve.start, curve.end);
        let straight = BezierMotion::straight(&a, &b);
        let d_min = straight.distance_range().0;
        let expected = w.motion_speed_bound(&a, &b);
        if let Some(expected) = expected {
            let bound = straight.speed_bound(FORMATION.object_width, d_min);
            assert!((bound - expected).abs() <= 1e-9 * expected.max(1.0), "{bound} vs {expected}");
        }
        total += 1;
        agree += usize::from(w.bezier_motion_feasible(&straight) == w.motion_feasible(&a, &b));
    }
    // the same bound and the same steps; only rounding of the interpolation may differ
    assert!(agree >= total - 2, "{agree} of {total}");
}

#[test]
fn a_curve_that_bulges_into_a_pole_is_caught_and_one_around_it_is_free() {
    let w = world(vec![Obstacle::Circle { center: [20.0, 10.0], radius: 0.05 }]);
    // a horizontal pair passing 2 m below the pole: the chord is free
    let a = horizontal(15.0, 8.0, 3.0);
    let b = horizontal(25.0, 8.0, 3.0);
    assert!(w.motion_feasible(&a, &b));
    // the same ends with the control point 4 m up: the object's middle reaches y = 10 at t = 0.5
    let up = BezierMotion { start: a, control: horizontal(20.0, 12.0, 3.0), end: b };
    assert!((up.at(0.5)[1] - 10.0).abs() < 1e-12);
    assert!(!w.bezier_motion_feasible(&up));
    // a chord through the pole is infeasible; a curve bowing 1.5 m below it is free
    let (c, d) = (horizontal(15.0, 10.0, 3.0), horizontal(25.0, 10.0, 3.0));
    assert!(!w.motion_feasible(&c, &d));
    let around = BezierMotion { start: c, control: horizontal(20.0, 4.0, 3.0), end: d };
    assert!(w.bezier_motion_feasible(&around));
    assert!(w.pair_distance(&around.at(0.5)) > 1.0);
}

#[test]
fn a_curved_rotation_keeps_the_distance_that_its_chord_loses() {
    let w = world(vec![]);
    // quarter turn about (20, 10): UAV1 from the west to the south, UAV2 from the east to the north
    let a = horizontal(20.0, 10.0, 3.0);
    let b = [20.0, 8.5, 20.0, 11.5];
    assert!(!w.motion_feasible(&a, &b), "the chord brings the UAVs to 2.12 m");
    let control = [18.5, 8.5, 21.5, 11.5];
    let turn = BezierMotion { start: a, control, end: b };
    let (lo, hi) = turn.distance_range();
    // |r(t)|² = 9·(1 + 2t²(1 − t)²): 3 m at the ends, 3·√1.125 m half way
    assert!((lo - 3.0).abs() < 1e-12 && (hi - 3.0 * 1.125f64.sqrt()).abs() < 1e-12, "{lo} {hi}");
    assert!(w.bezier_motion_feasible(&turn));
    // too wide a control point stretches the pair beyond max_distance half way
    let wide = BezierMotion { start: a, control: [17.5, 7.5, 22.5, 12.5], end: b };
    assert!(wide.distance_range().1 > FORMATION.max_distance);
    assert!(!w.bezier_motion_feasible(&wide));
}

#[test]
fn a_piece_of_a_curve_is_the_same_curve() {
    let mut rng = Pcg64Mcg::seed_from_u64(9);
    for _ in 0..200 {
        let curve = random_curve(&mut rng);
        let (t0, t1) = (rng.random_range(0.0..0.5), rng.random_range(0.5..1.0));
        let piece = curve.piece(t0, t1);
        for k in 0..=10 {
            let u = k as f64 / 10.0;
            let (p, q) = (piece.at(u), curve.at(t0 + (t1 - t0) * u));
            assert!((0..4).all(|i| (p[i] - q[i]).abs() < 1e-12), "{p:?} vs {q:?}");
        }
    }
}

/// A random motion in body coordinates: centre, heading (turning up to ±1.5 rad) and distance drawn at random,
/// the control point off the straight line.
fn random_body_motion(rng: &mut Pcg64Mcg) -> body::BodyMotion {
    let mut b = || -> body::Body {
        [
            rng.random_range(2.0..38.0),
            rng.random_range(2.0..18.0),
            rng.random_range(-1.5..1.5),
            rng.random_range(2.3..3.3),
        ]
    };
    let (a, far, off) = (b(), b(), b());
    let e: body::Body = std::array::from_fn(|i| a[i] + (far[i] - a[i]) * 0.3);
    let c: body::Body = std::array::from_fn(|i| (a[i] + e[i]) / 2.0 + (off[i] - a[i]) * 0.15);
    body::BodyMotion { start: a, control: c, end: e }
}

#[test]
fn no_body_motion_called_feasible_passes_an_infeasible_configuration() {
    let mut rng = Pcg64Mcg::seed_from_u64(21);
    let w = cluttered();
    let mut feasible_motions = 0;
    for _ in 0..3000 {
        let motion = random_body_motion(&mut rng);
        if w.body_motion_feasible(&motion) {
            feasible_motions += 1;
            for k in 0..=400 {
                let q = motion.at(k as f64 / 400.0);
                assert!(w.config_feasible(&q), "{motion:?} at {k}");
            }
        }
    }
    assert!(feasible_motions > 300, "the property needs feasible motions to check: {feasible_motions}");
}

#[test]
fn body_motion_speed_bound_and_derivatives_hold() {
    let mut rng = Pcg64Mcg::seed_from_u64(22);
    for _ in 0..500 {
        let motion = random_body_motion(&mut rng);
        let (_, d_max) = motion.distance_range();
        let bound = motion.speed_bound(FORMATION.object_width, d_max);
        let h = 1e-6;
        for k in 1..100 {
            let t = k as f64 / 100.0;
            let [q, dq, ddq] = motion.derivatives(t);
            let (qa, qb) = (motion.at(t - h), motion.at(t + h));
            // the second difference needs a wider step: rounding grows as 1/h²
            let h2 = 1e-4;
            let (qa2, qb2) = (motion.at(t - h2), motion.at(t + h2));
            for i in 0..4 {
                assert!((q[i] - motion.at(t)[i]).abs() < 1e-12);
                assert!((dq[i] - (qb[i] - qa[i]) / (2.0 * h)).abs() < 1e-5, "{motion:?} at {t}");
                let second = (qb2[i] - 2.0 * q[i] + qa2[i]) / (h2 * h2);
                assert!((ddq[i] - second).abs() < 1e-3 * (1.0 + ddq[i].abs()), "{motion:?} at {t}");
            }
            // the UAV centres and the object's far corners move no faster than the bound
            assert!(dq[0].hypot(dq[1]) <= bound && dq[2].hypot(dq[3]) <= bound);
        }
    }
}

#[test]
fn a_body_turn_keeps_the_distance_exactly() {
    let w = world(vec![]);
    let a = [20.0, 10.0, 0.0, 3.0];
    let b = [22.0, 11.0, std::f64::consts::FRAC_PI_2, 3.0];
    let turn = body::BodyMotion::straight(&a, &b);
    assert_eq!(turn.distance_range(), (3.0, 3.0));
    for k in 0..=100 {
        assert!((uav_distance(&turn.at(k as f64 / 100.0)) - 3.0).abs() < 1e-12);
    }
    assert!(w.body_motion_feasible(&turn));
    // the chord of the same turn brings the UAVs to 2.12 m, below min_distance
    assert!(!w.motion_feasible(&body::config_of(&a), &body::config_of(&b)));
    // distance range of a curved d: 2.6 .. 3.0 with the minimum inside
    let dip = body::BodyMotion { start: a, control: [21.0, 10.5, 0.5, 2.2], end: [22.0, 11.0, 1.0, 3.0] };
    let (lo, hi) = dip.distance_range();
    assert!((lo - 2.6).abs() < 1e-12 && hi == 3.0, "{lo} {hi}");
    assert!(w.body_motion_feasible(&dip));
    // unwrapping: headings of a path turning through ±π stay continuous
    let path = [body::config_of(&[5.0, 5.0, 3.0, 3.0]), body::config_of(&[5.0, 5.0, 3.3, 3.0])];
    let bodies = body::bodies_of_path(&path);
    assert!((bodies[1][2] - 3.3).abs() < 1e-12, "{bodies:?}");
}

#[test]
fn a_margin_world_keeps_the_margin_at_configurations_and_along_motions() {
    // A pole of radius 1 at (20, 10); the pair passes below it, its discs' tops 0.05 m under the pole.
    let w = world(vec![Obstacle::Circle { center: [20.0, 10.0], radius: 1.0 }]);
    let below = |x: f64| horizontal(x, 10.0 - 1.0 - 0.5 - 0.05, 3.0);
    assert!(w.config_feasible(&below(20.0 - 1.5)));
    let kept = w.with_margin(Margin { base: 0.1, zones: Vec::new() }).unwrap();
    let clear = w.pair_distance(&below(20.0 - 1.5));
    assert!((clear - 0.05).abs() < 1e-9, "{clear}");
    assert!(!kept.config_feasible(&below(20.0 - 1.5)), "a disc 0.05 m from the pole does not keep 0.1 m");
    assert!(kept.config_feasible(&horizontal(10.0, 5.0, 3.0)), "far from everything");
    // A straight motion whose ends are far but whose middle passes 0.05 m under the pole.
    let (a, b) = (below(14.0), below(26.0));
    assert!(w.motion_feasible(&a, &b) && kept.config_feasible(&a) && kept.config_feasible(&b));
    assert!(!kept.motion_feasible(&a, &b), "the motion's middle comes within the margin");
    let body = super::body::BodyMotion::straight(&super::body::body_of(&a), &super::body::body_of(&b));
    assert!(w.body_motion_feasible(&body) && !kept.body_motion_feasible(&body));
    // Narrowed at the pole to 0.02 m: feasible again there, still 0.1 m away from the zone.
    let zone = Zone { point: [20.0, 8.45], radius: 1.0, margin: 0.02 };
    let narrowed = w.with_margin(Margin { base: 0.1, zones: vec![zone] }).unwrap();
    assert!(narrowed.config_feasible(&below(20.0 - 1.5)) && narrowed.motion_feasible(&a, &b));
    let wall =
        World::new(WorldSpec { border: rect(0.0, 0.0, 40.0, 20.0), obstacles: Vec::new(), formation: FORMATION })
            .unwrap();
    let hugging = horizontal(10.0, 0.5 + 0.06, 3.0); // 0.06 m above the border's bottom edge
    assert!(wall.config_feasible(&hugging));
    assert!(!wall.with_margin(Margin { base: 0.1, zones: Vec::new() }).unwrap().config_feasible(&hugging));
    assert!(!narrowed.config_feasible(&hugging), "the zone is elsewhere");
    assert!(w.with_margin(Margin { base: -0.1, zones: Vec::new() }).is_err());
    assert!(w.with_margin(Margin { base: f64::NAN, zones: Vec::new() }).is_err());
}
