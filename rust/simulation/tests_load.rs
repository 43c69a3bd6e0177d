//! The object's mechanics against closed forms (issue #24): the statics of the hang, the bifilar pendulum, the
//! energy of the undamped system, slack → taut transitions, the locked joint, the holding force.

use super::load::G;
use super::mechanics::{Body, Joint, Link, Mechanics, V3};
use super::*;

const H: f64 = 0.005;
/// Mass of an "anchor" UAV: so heavy that the object cannot move it (its weight is cancelled exactly).
const ANCHOR: f64 = 1e12;

fn geometry() -> Geometry {
    LoadParams::default().geometry(&Formation { ideal: 3.0, min: 2.2, max: 3.4 }).unwrap()
}

/// UAVs at `p1`, `p2` (mass `uav`), the object held by both grippers on free strings, its grip points at `ends`.
fn rig(g: &Geometry, uav: f64, p1: V3, p2: V3, ends: [V3; 2], drag: f64) -> Mechanics {
    let mut m = Mechanics::new([uav; 2], [p1, p2]);
    m.pos[2] = ends[0];
    m.pos[3] = ends[1];
    let taut = m.strings_at_length(g.string_length);
    m.body = Some(Body { drag, ..Body::held(g, -1e9, taut) });
    m
}

/// The forces of one step: each UAV's weight cancelled plus `thrust_extra`, the object's gravity and drag.
fn forces(m: &Mechanics, thrust_extra: [V3; 2]) -> [V3; 4] {
    let b = m.body_forces([0.0; 3]);
    [thrust_extra[0], thrust_extra[1], b[0], b[1]]
}

fn run(m: &mut Mechanics, seconds: f64, extra: [V3; 2]) -> Vec<(f64, [V3; 2], f64)> {
    let steps = (seconds / H).round() as usize;
    (0..steps)
        .map(|i| {
            let f = forces(m, extra);
            let out = m.step(&f, H);
            ((i + 1) as f64 * H, out.link_on_uav, m.energy())
        })
        .collect()
}

fn tension(f: V3) -> f64 {
    (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()
}

/// Grip points of a level bar centred `depth` below two UAVs at height `z`, `d` apart along x.
fn level_ends(g: &Geometry, d: f64, z: f64, depth: f64) -> (V3, V3, [V3; 2]) {
    let p1 = [-0.5 * d, 0.0, z];
    let p2 = [0.5 * d, 0.0, z];
    let half = 0.5 * g.length;
    (p1, p2, [[-half, 0.0, z - depth], [half, 0.0, z - depth]])
}

#[test]
fn static_tension_is_the_closed_form_over_the_distance_band() {
    let g = geometry();
    let weight = g.hanging_mass() * G;
    let (mut worst, mut worst_angle): (f64, f64) = (0.0, 0.0);
    for i in 0..=12 {
        let d = 2.2 + 0.1 * i as f64;
        // Start slack, 4 cm higher than it can hang, off-centre: it drops, jerks taut, swings, and the drag
        // settles it where the forces balance; the closed form comes from the geometry alone.
        let (p1, p2, mut ends) = level_ends(&g, d, 3.0, 0.0);
        let sin = (d - g.length) / (2.0 * g.string_length);
        let cos = (1.0 - sin * sin).sqrt();
        for e in ends.iter_mut() {
            e[2] = 3.0 - g.string_length * cos + 0.04;
            e[1] += 0.05;
        }
        let mut m = rig(&g, ANCHOR, p1, p2, ends, 2.0);
        let out = run(&mut m, 30.0, [[0.0; 3]; 2]);
        let expected = weight / (2.0 * cos);
        for (u, f) in out.last().unwrap().1.iter().enumerate() {
            let t = tension(*f);
            let err = (t - expected).abs() / expected;
            assert!(err < 0.005, "d = {d:.1} m, string {u}: tension {t:.4} N, closed form {expected:.4} N ({err:.2e})");
            // The string's angle from the vertical: asin((d - L) / 2s).
            let angle = f[0].abs().atan2(-f[2]).to_degrees(); // the string pulls its UAV down and in
            assert!((angle - sin.asin().to_degrees()).abs() < 0.05, "d = {d:.1}: angle {angle:.3}");
            worst = worst.max(err);
            worst_angle = worst_angle.max((angle - sin.asin().to_degrees()).abs());
        }
        // The hang's own formula agrees with the mechanics.
        let hang = g.hang(d).unwrap();
        assert!((hang.tension - expected).abs() < 1e-9 && (hang.depth - g.string_length * cos).abs() < 1e-12);
    }
    println!(
        "static tension, 2.2-3.4 m: largest error {:.1e} %, string angle within {worst_angle:.1e} deg",
        100.0 * worst
    );
}

/// Times between successive upward zero crossings of `x` (linear interpolation), averaged.
fn period(t: &[f64], x: &[f64]) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let mut crossings = Vec::new();
    for i in 1..x.len() {
        let (a, b) = (x[i - 1] - mean, x[i] - mean);
        if a < 0.0 && b >= 0.0 {
            crossings.push(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
        }
    }
    assert!(crossings.len() >= 5, "too few oscillations");
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

/// Records `what` of the mechanics every step for `seconds`.
fn trace(m: &mut Mechanics, seconds: f64, what: impl Fn(&Mechanics) -> f64) -> (Vec<f64>, Vec<f64>) {
    let steps = (seconds / H).round() as usize;
    let (mut t, mut x) = (Vec::new(), Vec::new());
    for i in 0..steps {
        let f = forces(m, [[0.0; 3]; 2]);
        m.step(&f, H);
        t.push((i + 1) as f64 * H);
        x.push(what(m));
    }
    (t, x)
}

#[test]
fn bifilar_pendulum_periods() {
    // Vertical strings (the UAVs as far apart as the grip points): the classic bifilar pendulum.
    let g = geometry();
    let s = g.string_length;
    let (p1, p2, ends) = level_ends(&g, g.length, 3.0, s);
    let m_total = g.hanging_mass();
    let r = 0.5 * g.length;
    let inertia = g.mass * g.length * g.length / 12.0 + 2.0 * g.gripper_mass * r * r;

    // Twist about the vertical: T = 2π √(I s / (m g r²)).
    let theta: f64 = 0.02;
    let twisted = ends.map(|e| {
        let (x, y) = (e[0] * theta.cos(), e[0] * theta.sin());
        let p = if e[0] < 0.0 { p1 } else { p2 };
        let horizontal = (x - p[0]).hypot(y - p[1]);
        [x, y, p[2] - (s * s - horizontal * horizontal).sqrt()]
    });
    let mut m = rig(&g, ANCHOR, p1, p2, twisted, 0.0);
    let (t, yaw) = trace(&mut m, 30.0, |m| (m.pos[3][1] - m.pos[2][1]).atan2(m.pos[3][0] - m.pos[2][0]));
    let expected = 2.0 * std::f64::consts::PI * (inertia * s / (m_total * G * r * r)).sqrt();
    let measured = period(&t, &yaw);
    println!("bifilar torsion: {measured:.4} s against {expected:.4} s");
    assert!((measured - expected).abs() / expected < 0.01, "torsion: {measured:.4} s against {expected:.4} s");

    // A bar whose inertia is not a uniform bar's (RotorTM's long wooden bar, held 0.38 m apart, no grippers).
    let rotortm = LoadParams {
        mass: 0.104,
        length: Some(0.38),
        inertia: Some(0.004053),
        string_length: Some(0.5),
        gripper_mass: 0.0,
        ..LoadParams::default()
    }
    .geometry(&Formation { ideal: 0.6, min: 0.38, max: 1.0 })
    .unwrap();
    let (q1, q2, bar) = level_ends(&rotortm, 0.38, 3.0, 0.5);
    let twisted = bar.map(|e| {
        let (x, y) = (e[0] * theta.cos(), e[0] * theta.sin());
        let p = if e[0] < 0.0 { q1 } else { q2 };
        let horizontal = (x - p[0]).hypot(y - p[1]);
        [x, y, p[2] - (0.25 - horizontal * horizontal).sqrt()]
    });
    let mut m = rig(&rotortm, ANCHOR, q1, q2, twisted, 0.0);
    let (t, yaw) = trace(&mut m, 30.0, |m| (m.pos[3][1] - m.pos[2][1]).atan2(m.pos[3][0] - m.pos[2][0]));
    let expected = 2.0 * std::f64::consts::PI * (0.004053 * 0.5 / (0.104 * G * 0.19 * 0.19)).sqrt();
    let measured = period(&t, &yaw);
    println!("bifilar torsion, RotorTM's bar: {measured:.4} s against {expected:.4} s");
    assert!((measured - expected).abs() / expected < 0.01, "torsion, given inertia: {measured:.4} s, {expected:.4} s");

    // Swing along the bar and across it: every point moves on a circle of radius s, T = 2π √(s / g).
    let expected = 2.0 * std::f64::consts::PI * (s / G).sqrt();
    for axis in [0usize, 1] {
        let phi: f64 = 0.03;
        let swung = ends.map(|e| {
            let mut out = e;
            out[axis] += s * phi.sin();
            out[2] = 3.0 - s * phi.cos();
            out
        });
        let mut m = rig(&g, ANCHOR, p1, p2, swung, 0.0);
        let (t, x) = trace(&mut m, 30.0, |m| m.centre()[axis]);
        let measured = period(&t, &x);
        println!("swing along axis {axis}: {measured:.4} s against {expected:.4} s");
        assert!((measured - expected).abs() / expected < 0.01, "swing axis {axis}: {measured:.4} s, {expected:.4} s");
    }
}

/// The pair at the ideal distance on constant thrust (their weight and the object's hanging share), the object
/// swung off its rest; the thrust's work is the potential −F·p.
fn free_swing() -> (Mechanics, [V3; 2], f64) {
    let g = geometry();
    let uav = PlantParams::default().mass - g.gripper_mass;
    let hang = g.hang(3.0).unwrap();
    let (p1, p2, mut ends) = level_ends(&g, 3.0, 3.0, hang.depth);
    // Swing it 10 cm across the pair's line, strings kept taut.
    for (e, p) in ends.iter_mut().zip([p1, p2]) {
        e[1] = 0.10;
        let horizontal = (e[0] - p[0]).hypot(e[1] - p[1]);
        e[2] = p[2] - (g.string_length * g.string_length - horizontal * horizontal).sqrt();
    }
    let m = rig(&g, uav, p1, p2, ends, 0.0);
    let lift = [0.0, 0.0, uav * G + hang.vertical_pull];
    let rest = {
        let mut r = rig(&g, uav, p1, p2, level_ends(&g, 3.0, 3.0, hang.depth).2, 0.0);
        r.vel = [[0.0; 3]; 4];
        r.energy() - (lift[2] * (p1[2] + p2[2]))
    };
    (m, [lift, lift], rest)
}

fn total_energy(m: &Mechanics, thrust: &[V3; 2]) -> f64 {
    m.energy() - (0..2).map(|u| (0..3).map(|k| thrust[u][k] * m.pos[u][k]).sum::<f64>()).sum::<f64>()
}

#[test]
fn energy_is_kept_without_damping_over_60_s() {
    let (mut m, thrust, rest) = free_swing();
    let uav_weight = [0, 1].map(|u| [0.0, 0.0, -m.uav_mass[u] * G]);
    let start = total_energy(&m, &thrust);
    let swing = start - rest; // the energy of the swing, above the hang at rest
    assert!(swing > 0.05, "{swing}");
    let mut worst: f64 = 0.0;
    let steps = (60.0 / H) as usize;
    for _ in 0..steps {
        let b = m.body_forces([0.0; 3]);
        let f = [0, 1].map(|u| [0, 1, 2].map(|k| thrust[u][k] + uav_weight[u][k]));
        let out = m.step(&[f[0], f[1], b[0], b[1]], H);
        assert!(!out.unconverged && !out.slack[0] && !out.slack[1]);
        worst = worst.max((total_energy(&m, &thrust) - start).abs());
    }
    println!("swing energy {swing:.5} J, largest error over 60 s {worst:.2e} J ({:.4} %)", 100.0 * worst / swing);
    assert!(worst / swing < 1e-3, "energy error {worst:.3e} J against the swing's {swing:.4} J");
    // The UAVs moved with the swing: they are masses, not anchors.
    assert!((m.pos[0][1]).abs() > 1e-4);
}

#[test]
fn a_slack_to_taut_jerk_never_gains_energy() {
    // Dropped from slack strings, with the UAVs free on constant thrust: each step in which a string goes taut
    // loses energy (a perfectly inelastic jerk), more than the integrator's own step-to-step wobble; over the
    // whole run the energy only goes down.
    let g = geometry();
    let uav = PlantParams::default().mass - g.gripper_mass;
    let hang = g.hang(3.0).unwrap();
    let (p1, p2, mut ends) = level_ends(&g, 3.0, 3.0, hang.depth - 0.08);
    ends[1][1] += 0.05;
    ends[0][2] -= 0.05; // string 1 goes taut first, then the bar pivots until string 2 does
    let mut m = rig(&g, uav, p1, p2, ends, 0.0);
    assert!(!m.body.as_ref().unwrap().taut.iter().any(|t| *t));
    let thrust = [[0.0, 0.0, uav * G + hang.vertical_pull]; 2];
    let start = total_energy(&m, &thrust);
    let mut before = start;
    let mut jerk_changes = Vec::new();
    let mut wobble: f64 = 0.0;
    for _ in 0..(10.0 / H) as usize {
        let taut_before = m.body.as_ref().unwrap().taut;
        let b = m.body_forces([0.0; 3]);
        let f = [0, 1].map(|u| [0.0, 0.0, thrust[u][2] - m.uav_mass[u] * G]);
        m.step(&[f[0], f[1], b[0], b[1]], H);
        let after = total_energy(&m, &thrust);
        let taut = m.body.as_ref().unwrap().taut;
        if (0..2).any(|u| taut[u] && !taut_before[u]) {
            jerk_changes.push(after - before);
        } else {
            wobble = wobble.max((after - before).abs());
        }
        before = after;
    }
    println!("energy change at the jerks {jerk_changes:?} J; largest other step change {wobble:.2e} J");
    assert!(jerk_changes.len() >= 2, "the strings never went taut: {jerk_changes:?}");
    assert!(jerk_changes.iter().all(|d| *d < -wobble), "a jerk gained energy: {jerk_changes:?}, wobble {wobble:.2e}");
    assert!(before < start, "{start} -> {before}");
}

#[test]
fn a_locked_joint_is_a_rigid_link() {
    let g = geometry();
    let uav = PlantParams::default().mass - g.gripper_mass;
    // UAV 1 locked (its grip point fixed below it), UAV 2 on its free string.
    let p1 = [0.0, 0.0, 3.0];
    let e1 = [0.0, 0.0, 3.0 - g.locked_length];
    let e2 = [g.length, 0.0, e1[2]];
    let p2 = [g.length + 0.3, 0.0, e1[2] + (g.string_length.powi(2) - 0.09).sqrt()];
    let mut m = rig(&g, uav, p1, p2, [e1, e2], 0.0);
    m.body.as_mut().unwrap().links[0] = Some(Link { joint: Joint::Locked, length: g.locked_length });
    for i in 0..2000 {
        let b = m.body_forces([0.0; 3]);
        let push = if i < 400 { 2.0 } else { 0.0 }; // UAV 1 is pushed sideways a while
        m.step(&[[push, 0.0, 15.0], [0.0, 0.0, 10.0], b[0], b[1]], H);
        let (p, e) = (m.pos[0], m.pos[2]);
        assert!((e[0] - p[0]).abs() < 1e-8 && (e[1] - p[1]).abs() < 1e-8);
        assert!((p[2] - e[2] - g.locked_length).abs() < 1e-8);
        assert!(
            (m.pos[3][0] - m.pos[2][0]).hypot(m.pos[3][1] - m.pos[2][1]).hypot(m.pos[3][2] - m.pos[2][2]) - g.length
                < 1e-8
        );
    }
}

#[test]
fn overloaded_grippers_let_go_and_the_object_falls() {
    // A 12 kg object: each string carries about 70 N, more than a gripper's 50 N.
    let mut params = LoadParams { mass: 12.0, ..LoadParams::default() };
    params.holding_force = 50.0;
    let g = params.geometry(&Formation { ideal: 3.0, min: 2.2, max: 3.4 }).unwrap();
    let plant = PlantParams { thrust_to_weight: 4.0, ..PlantParams::default() };
    let mut pair =
        PairFlight::new(plant, Wind::default(), [1, 2], [[0.0, 0.0, 3.0], [3.0, 0.0, 3.0]], Some(g)).unwrap();
    pair.hang_object().unwrap();
    let hold =
        [[0.0, 0.0, 3.0], [3.0, 0.0, 3.0]].map(|p| Command { position: p, velocity: [0.0; 3], acceleration: [0.0; 3] });
    let events = pair.step(&hold, 0.05);
    assert!(events.iter().any(|e| matches!(e, Event::Dropped { force, .. } if *force > 50.0)), "{events:?}");
    for _ in 0..20 {
        pair.step(&hold, 0.05);
    }
    assert!(!pair.holding(0) || !pair.holding(1));
    let z = pair.mech.centre()[2];
    assert!(z < 3.0 - g.string_length - 0.2, "the object should fall, centre at {z}");
}

#[test]
fn the_hanging_pair_holds_still_and_the_strings_carry_the_weight() {
    let g = geometry();
    let starts = [[0.0, 0.0, 2.5], [3.0, 0.0, 2.5]];
    let mut pair = PairFlight::new(PlantParams::default(), Wind::default(), [1, 2], starts, Some(g)).unwrap();
    pair.hang_object().unwrap();
    let hold = starts.map(|p| Command { position: p, velocity: [0.0; 3], acceleration: [0.0; 3] });
    for _ in 0..200 {
        assert!(pair.step(&hold, 0.05).is_empty());
    }
    let last = pair.history.last().unwrap();
    let vertical: f64 = last.link_force.iter().map(|f| -f[2]).sum();
    let weight = g.hanging_mass() * G;
    assert!((vertical - weight).abs() / weight < 1e-3, "{vertical} N against {weight} N");
    for (u, start) in starts.iter().enumerate() {
        let p = pair.mech.pos[u];
        assert!((p[0] - start[0]).abs() < 1e-3 && (p[2] - start[2]).abs() < 1e-3, "{p:?}");
        assert!(last.thrust[u] > 0.5 && last.thrust[u] < 1.0);
        assert_eq!(last.slack[u], 0.0);
    }
    assert!(last.swing.abs() < 0.01);
}

#[test]
fn derived_defaults_and_refusals() {
    let f = Formation { ideal: 3.0, min: 2.2, max: 3.4 };
    let g = LoadParams::default().geometry(&f).unwrap();
    assert_eq!(g.length, 2.2);
    let at_max = g.hang(3.4).unwrap();
    assert!((at_max.angle_deg - 60.0).abs() < 1e-9 && (at_max.tension - g.hanging_mass() * G).abs() < 1e-9);
    let at_min = g.hang(2.2).unwrap();
    assert!(at_min.angle_deg.abs() < 1e-12 && at_min.inward_pull.abs() < 1e-12);
    let short = LoadParams { string_length: Some(0.3), ..LoadParams::default() };
    assert!(short.geometry(&f).unwrap_err().to_string().contains("cannot hang at the ideal distance"));
    let long = LoadParams { length: Some(3.5), ..LoadParams::default() };
    assert!(long.geometry(&f).unwrap_err().to_string().contains("string_length"));
    assert!(LoadParams { mass: -1.0, ..LoadParams::default() }.geometry(&f).is_err());
}

#[test]
fn swing_is_zero_straight_below_and_grows_with_the_offset() {
    assert!(swing_angle([0.0, 0.0, 3.0], [3.0, 0.0, 3.0], [1.5, 0.0, 2.0]).abs() < 1e-12);
    let a = swing_angle([0.0, 0.0, 3.0], [3.0, 0.0, 3.0], [1.5, 1.0, 2.0]);
    assert!((a - 45.0).abs() < 1e-9, "{a}");
}
