use super::*;

/// A straight 10 m flight along x at 1 m/s with 1 m/s² ramps, sampled every 0.2 s.
fn ramp_trajectory() -> Trajectory {
    let (v, a, len) = (1.0_f64, 1.0_f64, 10.0_f64);
    let t_acc = v / a;
    let d_acc = 0.5 * a * t_acc * t_acc;
    let cruise = (len - 2.0 * d_acc) / v;
    let total = 2.0 * t_acc + cruise;
    let n = (total / 0.2).ceil() as usize + 1;
    let points = (0..n)
        .map(|i| {
            let t = (i as f64 * 0.2).min(total);
            let s = if t < t_acc {
                0.5 * a * t * t
            } else if t < t_acc + cruise {
                d_acc + v * (t - t_acc)
            } else {
                let r = total - t;
                len - 0.5 * a * r * r
            };
            [s, 2.0, 2.5]
        })
        .collect();
    Trajectory::new(0.2, points).unwrap()
}

#[test]
fn trajectory_interpolates_and_holds_its_ends() {
    let t = Trajectory::new(0.5, vec![[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]]).unwrap();
    assert_eq!(t.sample(-1.0), [0.0, 0.0, 0.0]);
    assert_eq!(t.sample(0.25), [0.5, 1.0, 1.5]);
    assert_eq!(t.sample(7.0), [1.0, 2.0, 3.0]);
    assert!(Trajectory::new(0.0, vec![[0.0; 3]]).is_err());
    assert!(Trajectory::new(0.2, vec![]).is_err());
    assert!(Trajectory::new(0.2, vec![[f64::NAN, 0.0, 0.0]]).is_err());
}

#[test]
fn time_scaling_integrates_the_rate_it_predicts() {
    // The rate linear from `rate` up to 1, then 1: its integral against a fine midpoint sum, on both sides of
    // the knee; without a ramp the rate stays; the plan's own timing is the identity.
    for (rate, ramp) in [(0.0, 1.5), (0.4, 1.5), (0.9, 2.0), (0.3, 0.0), (1.0, 1.5)] {
        let scaling = TimeScaling::new(rate, ramp).unwrap();
        let rate_at = |t: f64| if ramp > 0.0 { (rate + t / ramp).min(1.0) } else { rate };
        for after in [0.05, 0.4, 1.0, 2.5, 7.85] {
            let n = 20_000;
            let h = after / n as f64;
            let sum: f64 = (0..n).map(|i| rate_at((i as f64 + 0.5) * h) * h).sum();
            let got = scaling.advance(after);
            assert!((got - sum).abs() < 1e-6, "rate {rate}, ramp {ramp}, after {after}: {got} against {sum}");
        }
    }
    assert_eq!(TimeScaling::PLANNED.advance(3.25), 3.25);
    assert!(TimeScaling::new(1.5, 1.0).is_err() && TimeScaling::new(-0.1, 1.0).is_err());
    assert!(TimeScaling::new(0.5, -1.0).is_err() && TimeScaling::new(0.5, f64::NAN).is_err());
}

#[test]
fn tracker_follows_a_ramp_within_its_limits() {
    let traj = ramp_trajectory();
    let params = MpcParams::default();
    let mut tracker = Tracker::new(params.clone(), traj.point(0)).unwrap();
    let mut worst_error: f64 = 0.0;
    let mut tau = 0.0;
    while tau < traj.duration() + 4.0 {
        let out = tracker.step(&traj, tau);
        assert!(out.solved);
        tau += params.control_period;
        let v = tracker.velocity();
        let a = tracker.acceleration();
        for i in 0..3 {
            let lim = if i == 2 { params.vertical() } else { params.horizontal() };
            assert!(v[i].abs() <= lim.speed, "speed {v:?}");
            assert!(a[i].abs() <= lim.acceleration, "acceleration {a:?}");
        }
        worst_error = worst_error.max((tracker.position()[0] - traj.sample(tau)[0]).abs());
    }
    let end = tracker.position();
    assert!((end[0] - 10.0).abs() < 0.01 && (end[1] - 2.0).abs() < 1e-6, "{end:?}");
    assert!(worst_error < 0.2, "model lags the ramp by {worst_error} m");
    assert_eq!(tracker.stats.failures, 0);
}

#[test]
fn tracker_respects_limits_on_a_step_it_cannot_follow() {
    // A 5 m jump of the reference: the model must accelerate and move at its limits, never beyond.
    let traj = Trajectory::hold(0.2, [5.0, -3.0, 1.0]).unwrap();
    let params = MpcParams::default();
    let mut tracker = Tracker::new(params.clone(), [0.0, 0.0, 2.0]).unwrap();
    let mut top: f64 = 0.0;
    for _ in 0..400 {
        assert!(tracker.step(&traj, 0.0).solved);
        let v = tracker.velocity();
        let a = tracker.acceleration();
        for i in 0..3 {
            let lim = if i == 2 { params.vertical() } else { params.horizontal() };
            assert!(v[i].abs() <= lim.speed && a[i].abs() <= lim.acceleration, "{v:?} {a:?}");
        }
        top = top.max(v[0].abs());
    }
    assert!(top > 0.98 * params.horizontal_speed, "never reached the speed limit: {top}");
    let end = tracker.position();
    assert!((end[0] - 5.0).abs() < 0.01 && (end[1] + 3.0).abs() < 0.01 && (end[2] - 1.0).abs() < 0.01);
}

#[test]
fn tracker_is_deterministic() {
    let traj = ramp_trajectory();
    let run = || {
        let mut t = Tracker::new(MpcParams::default(), traj.point(0)).unwrap();
        (0..200)
            .map(|i| {
                t.step(&traj, i as f64 * 0.05);
                t.position()
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

#[test]
fn tracker_refuses_bad_parameters() {
    let bad = MpcParams { horizon_steps: 1, ..MpcParams::default() };
    assert!(Tracker::new(bad, [0.0; 3]).is_err());
    let bad = MpcParams { control_period: 0.0, ..MpcParams::default() };
    assert!(Tracker::new(bad, [0.0; 3]).is_err());
}

fn lone_pair(wind: Wind, seed: u64, z: f64) -> PairFlight {
    PairFlight::new(PlantParams::default(), wind, [seed, seed + 1], [[0.0, 0.0, z], [5.0, 0.0, z]], None).unwrap()
}

fn hover_at(z: f64) -> Command {
    Command { position: [0.0, 0.0, z], velocity: [0.0; 3], acceleration: [0.0; 3] }
}

#[test]
fn plant_follows_a_steady_command_and_rejects_steady_wind() {
    let wind = Wind { mean_x: 3.0, ..Wind::default() };
    let mut pair = lone_pair(wind, 1, 2.0);
    let other = Command { position: [5.0, 0.0, 2.0], ..hover_at(2.0) };
    let mut worst: f64 = 0.0;
    for _ in 0..400 {
        pair.step(&[hover_at(2.0), other], 0.05);
        worst = worst.max(pair.mech.pos[0][0].abs());
    }
    assert!(worst > 0.02, "the wind should push it: {worst}");
    assert!(pair.mech.pos[0][0].abs() < 0.01, "the integral removes the steady offset: {:?}", pair.mech.pos[0]);
}

#[test]
fn plant_stays_on_its_floor() {
    let mut pair = lone_pair(Wind::default(), 1, 1.0);
    let floor = PlantParams::default().landing_height;
    let down = Command { position: [0.0, 0.0, -1.0], velocity: [0.0, 0.0, -0.5], acceleration: [0.0; 3] };
    for _ in 0..200 {
        pair.step(&[down, down], 0.05);
        assert!(pair.mech.pos[0][2] >= floor - 1e-9, "{:?}", pair.mech.pos[0]);
    }
    assert!(pair.mech.on_floor[0]);
    // Told to climb, it leaves the floor again.
    for _ in 0..40 {
        pair.step(&[hover_at(1.0), hover_at(1.0)], 0.05);
    }
    assert!(!pair.mech.on_floor[0] && pair.mech.pos[0][2] > 0.5, "{:?}", pair.mech.pos[0]);
}

#[test]
fn thrust_limits_keep_the_thrust_up_tilted_and_bounded() {
    let p = PlantParams::default();
    for demand in [[30.0, -40.0, 3.0], [0.0, 0.0, 50.0], [5.0, 0.0, -20.0], [1.0, 2.0, 0.5]] {
        let a = plant::limit_thrust(demand, p.thrust_to_weight, p.max_tilt_deg);
        let t = [a[0], a[1], a[2] + 9.81];
        let size = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
        assert!(t[2] >= 0.0 && size <= p.thrust_to_weight * 9.81 + 1e-9, "{demand:?} -> {a:?}");
        assert!(t[0].hypot(t[1]) <= t[2] * p.max_tilt_deg.to_radians().tan() + 1e-9, "{demand:?} -> {a:?}");
    }
    // Within the limits a demand passes unchanged.
    assert_eq!(plant::limit_thrust([1.0, 2.0, 0.5], 2.0, 60.0), [1.0, 2.0, 0.5]);
}

#[test]
fn gusts_are_seeded() {
    let wind = Wind { gust: 1.0, gust_time: 1.0, ..Wind::default() };
    let fly = |seed| {
        let mut p = lone_pair(wind.clone(), seed, 2.0);
        for _ in 0..100 {
            p.step(&[hover_at(2.0), hover_at(2.0)], 0.05);
        }
        p.mech.pos[0]
    };
    assert_eq!(fly(3), fly(3));
    assert_ne!(fly(3), fly(4));
}
