//! Samples of the pair and the body expansion of the planners.
//!
//! A sample of the pair is an object centre, a heading and a UAV distance (uniform in
//! [min_distance, max_distance] scaled by `sample_distance_spread`). It is *unordered* (either UAV may take
//! either end: the planner assigns the ends by whichever assignment lies nearer to the tree, in one
//! nearest-neighbour query of a mirrored index) or *ordered* (UAV 2 ahead along the heading: aligned guided
//! samples and the goal). The goal sample (goal bias) is the ordered goal configuration itself.
//!
//! A step ([`steer_body`]) moves the pair as a body: its centre toward the sample's centre by at most one
//! step, its heading toward the sample's by at most `max_turn`, and its UAV distance to a distance the
//! planner chooses: the ideal distance first, and only when the map refuses that motion a distance nearer
//! the node's or the sample's (`plan`), so in free space the pair travels at d = l exactly and deviates only
//! where the map forces it. Each UAV moves at most one step (its straight displacement, the edge the motion
//! check tests).

use std::f64::consts::PI;

use rand::RngExt;
use rand_pcg::Pcg64Mcg;

use super::Config;

/// Length of (dx, dy). `f64::hypot` guards against overflow at a noticeable price in the hot loop; map
/// coordinates are far from that range.
#[inline]
pub fn norm(dx: f64, dy: f64) -> f64 {
    (dx * dx + dy * dy).sqrt()
}

/// Where the sample's object centre is drawn.
#[derive(Debug, Clone, Copy)]
pub enum Region {
    /// Uniform over the map's bounding box (RRT, T-RRT).
    Bounds([f64; 4]),
    /// Uniform over the disc of this radius around a point (the current guiding-path point).
    Disc { center: [f64; 2], radius: f64 },
}

/// One sample: the goal, an ordered pair (UAV1, UAV2 targets), or an unordered pair given as its two
/// assignments.
#[derive(Debug, Clone, Copy)]
pub enum Sample {
    Goal,
    Ordered(Config),
    Unordered([Config; 2]),
}

/// How a pair sample is oriented.
#[derive(Debug, Clone, Copy)]
pub enum Orientation {
    /// Uniform over [0, π), the pair unordered.
    Uniform,
    /// Along `yaw`, uniform within `yaw ± spread`; ordered (UAV2 ahead along the yaw) or, with `ordered` false,
    /// either way round (the axis only).
    Along { yaw: f64, spread: f64, ordered: bool },
    /// Lengthwise toward the goal (unordered, within ± spread); within `zone` of the goal centre, ordered
    /// like the goal.
    TowardGoal { goal: [f64; 2], goal_yaw: f64, zone: f64, spread: f64 },
}

/// Draw a pair sample in `region` with the UAV distance uniform in [min_distance, max_distance].
pub fn sample_pair(
    rng: &mut Pcg64Mcg,
    region: Region,
    min_distance: f64,
    max_distance: f64,
    orientation: Orientation,
) -> Sample {
    let center = match region {
        Region::Bounds([x0, y0, x1, y1]) => {
            [x0 + (x1 - x0) * rng.random::<f64>(), y0 + (y1 - y0) * rng.random::<f64>()]
        }
        Region::Disc { center, radius } => {
            // Uniform over the disc: radius ∝ sqrt(u).
            let r = radius * rng.random::<f64>().sqrt();
            let a = 2.0 * PI * rng.random::<f64>();
            [center[0] + r * a.cos(), center[1] + r * a.sin()]
        }
    };
    let jitter = 2.0 * rng.random::<f64>() - 1.0;
    let (yaw, ordered) = match orientation {
        Orientation::Uniform => (PI * rng.random::<f64>(), false),
        Orientation::Along { yaw, spread, ordered } => (yaw + spread * jitter, ordered),
        Orientation::TowardGoal { goal, goal_yaw, zone, spread } => {
            let (dx, dy) = (goal[0] - center[0], goal[1] - center[1]);
            if norm(dx, dy) < zone {
                (goal_yaw + spread * jitter, true)
            } else {
                (dy.atan2(dx) + spread * jitter, false)
            }
        }
    };
    let d = min_distance + (max_distance - min_distance) * rng.random::<f64>();
    let (s, c) = yaw.sin_cos();
    let (hx, hy) = (0.5 * d * c, 0.5 * d * s);
    let a = [center[0] - hx, center[1] - hy, center[0] + hx, center[1] + hy];
    if ordered {
        return Sample::Ordered(a);
    }
    let b = [a[2], a[3], a[0], a[1]];
    Sample::Unordered([a, b])
}

/// Tries of [`narrow_sample`] for a centre where the map is narrow before it gives up (the caller then draws an
/// ordinary sample).
pub const NARROW_TRIES: usize = 32;

/// A sample where the map is narrow (T-RRT, `PlanParams::narrow_share`): an object centre uniform over `bounds`,
/// redrawn up to [`NARROW_TRIES`] times until the pair at the ideal distance `l` could not spin about it
/// (`ConfigSpace::narrow_axis`); a narrow place that runs straight on (the axis the same, within `bend`, l/2
/// ahead and behind along it) is kept only with probability `straight_keep`, so corners, where the pair must
/// turn and close up, draw more of the samples. The heading along the narrow place within ± `spread`
/// (± 2·`spread` at a corner), either end first; the UAV distance uniform in [min_distance, max_distance].
/// None when no try lands in a narrow place.
#[allow(clippy::too_many_arguments)]
pub fn narrow_sample<S: super::ConfigSpace + ?Sized>(
    space: &S,
    rng: &mut Pcg64Mcg,
    bounds: [f64; 4],
    l: f64,
    min_distance: f64,
    max_distance: f64,
    spread: f64,
    bend: f64,
    straight_keep: f64,
) -> Option<Sample> {
    let [x0, y0, x1, y1] = bounds;
    let axis_gap = |a: f64, b: f64| {
        let g = (a - b).rem_euclid(PI);
        g.min(PI - g)
    };
    for _ in 0..NARROW_TRIES {
        let center = [x0 + (x1 - x0) * rng.random::<f64>(), y0 + (y1 - y0) * rng.random::<f64>()];
        let Some(yaw) = space.narrow_axis(center, l) else { continue };
        let (s, c) = yaw.sin_cos();
        let straight = [-1.0, 1.0].iter().all(|&side| {
            let probe = [center[0] + side * 0.5 * l * c, center[1] + side * 0.5 * l * s];
            space.narrow_axis(probe, l).is_some_and(|a| axis_gap(a, yaw) <= bend)
        });
        if straight && rng.random::<f64>() >= straight_keep {
            continue;
        }
        let spread = if straight { spread } else { 2.0 * spread };
        let orientation = Orientation::Along { yaw, spread, ordered: false };
        return Some(sample_pair(rng, Region::Disc { center, radius: 0.0 }, min_distance, max_distance, orientation));
    }
    None
}

/// A configuration seen as a body: the object's centre, the heading (UAV 1 toward UAV 2) and the UAV distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    pub centre: [f64; 2],
    pub heading: f64,
    pub distance: f64,
}

impl Body {
    #[inline]
    pub fn of(q: &Config) -> Body {
        let (dx, dy) = (q[2] - q[0], q[3] - q[1]);
        Body { centre: [0.5 * (q[0] + q[2]), 0.5 * (q[1] + q[3])], heading: dy.atan2(dx), distance: norm(dx, dy) }
    }

    #[inline]
    pub fn config(&self) -> Config {
        let (s, c) = self.heading.sin_cos();
        let (hx, hy) = (0.5 * self.distance * c, 0.5 * self.distance * s);
        [self.centre[0] - hx, self.centre[1] - hy, self.centre[0] + hx, self.centre[1] + hy]
    }
}

/// `a` wrapped into (−π, π].
#[inline]
fn wrap_pi(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// The longer of the two UAVs' straight displacements from `a` to `b`.
#[inline]
pub fn longest_uav_move(a: &Config, b: &Config) -> f64 {
    norm(b[0] - a[0], b[1] - a[1]).max(norm(b[2] - a[2], b[3] - a[3]))
}

/// The body expansion: one step of the pair from `from` toward `target` as a rigid body whose length is
/// steered separately. The object centre moves straight toward the target's centre by at most `step`, the
/// heading turns toward the target's by at most `max_turn` (the shorter way; for an unordered target, whose
/// ends may be taken either way round, modulo π, so the pair never turns more than a quarter turn toward it),
/// and the UAV distance moves to `distance` (the caller's choice: the ideal distance first, see
/// `plan`). All three are then scaled down together until each UAV's straight displacement (the edge the
/// motion check tests) is at most `step`, so the pair keeps its way and turning ratio whatever limits it.
/// Returns `from` itself when there is nothing to move.
pub fn steer_body(from: &Config, target: &Config, ordered: bool, distance: f64, step: f64, max_turn: f64) -> Config {
    let a = Body::of(from);
    let t = Body::of(target);
    let (dx, dy) = (t.centre[0] - a.centre[0], t.centre[1] - a.centre[1]);
    let way = norm(dx, dy);
    let shift = if way > step { step / way } else { 1.0 };
    let (dx, dy) = (dx * shift, dy * shift);
    let mut turn = wrap_pi(t.heading - a.heading);
    if !ordered {
        // The other end of the target is as good: turn toward the nearer of the two headings.
        if turn > 0.5 * PI {
            turn -= PI;
        } else if turn < -0.5 * PI {
            turn += PI;
        }
    }
    let turn = turn.clamp(-max_turn, max_turn);
    let stretch = distance - a.distance;
    let at = |f: f64| {
        Body {
            centre: [a.centre[0] + dx * f, a.centre[1] + dy * f],
            heading: a.heading + turn * f,
            distance: a.distance + stretch * f,
        }
        .config()
    };
    // A UAV's displacement grows nearly linearly with f (a turn's chord slightly less than linearly), so
    // rescaling by step / longest converges in a few rounds; the final guard halves until it holds.
    let mut f = 1.0;
    let mut q = at(f);
    for _ in 0..8 {
        let longest = longest_uav_move(from, &q);
        if longest <= step {
            return if longest == 0.0 { *from } else { q };
        }
        f *= step / longest * (1.0 - 1e-9);
        q = at(f);
    }
    while longest_uav_move(from, &q) > step {
        f *= 0.5;
        q = at(f);
    }
    q
}

/// The sample `target` slid onto `from`'s axis: its centre projected onto the line through `from`'s centre
/// along `from`'s heading, its heading and distance kept. None when the projection is (almost) nothing.
pub fn slide_target(from: &Config, target: &Config) -> Option<Config> {
    let a = Body::of(from);
    let t = Body::of(target);
    let (s, c) = a.heading.sin_cos();
    let along = (t.centre[0] - a.centre[0]) * c + (t.centre[1] - a.centre[1]) * s;
    if along.abs() < 1e-6 {
        return None;
    }
    Some(Body { centre: [a.centre[0] + along * c, a.centre[1] + along * s], ..t }.config())
}

/// The guiding path resampled at arc-length `spacing` along the polyline; the first and last points are kept.
pub fn resample_guide(points: &[[f64; 2]], spacing: f64) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    let Some(first) = points.first() else { return out };
    out.push(*first);
    let mut carried = 0.0; // arc length since the last kept point
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let seg = (b[0] - a[0]).hypot(b[1] - a[1]);
        if seg == 0.0 {
            continue;
        }
        let mut s = spacing - carried; // position along this segment of the next kept point
        while s <= seg {
            let f = s / seg;
            out.push([a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f]);
            s += spacing;
        }
        carried = seg - (s - spacing);
    }
    let last = *points.last().unwrap();
    if *out.last().unwrap() != last {
        out.push(last);
    }
    out
}

/// At each guiding point, the direction of the chord from the point `window` of arc length behind it to the point
/// `window` ahead (the ends of the path where it is shorter; `window` 0: the segment to the next point), and how
/// much the path bends over that stretch (the angle between its halves, rad).
pub fn guide_chords(guide: &[[f64; 2]], window: f64) -> Vec<(f64, f64)> {
    let n = guide.len();
    let dir = |a: [f64; 2], b: [f64; 2]| (b[1] - a[1]).atan2(b[0] - a[0]);
    if n < 2 {
        return vec![(0.0, 0.0); n];
    }
    let mut arc = vec![0.0; n];
    for i in 1..n {
        arc[i] = arc[i - 1] + (guide[i][0] - guide[i - 1][0]).hypot(guide[i][1] - guide[i - 1][1]);
    }
    (0..n)
        .map(|i| {
            if window <= 0.0 {
                let (p, q) = if i + 1 < n { (guide[i], guide[i + 1]) } else { (guide[i - 1], guide[i]) };
                return (dir(p, q), 0.0);
            }
            // the last point at least `window` behind (else the first), the first at least `window` ahead (else
            // the last)
            let back = arc.partition_point(|&s| s <= arc[i] - window).saturating_sub(1);
            let back = if arc[i] - arc[back] >= window { back } else { 0 };
            let ahead = arc.partition_point(|&s| s < arc[i] + window).min(n - 1);
            let bend = if back < i && i < ahead {
                let d = (dir(guide[i], guide[ahead]) - dir(guide[back], guide[i])).rem_euclid(2.0 * PI);
                d.min(2.0 * PI - d)
            } else {
                0.0
            };
            (dir(guide[back], guide[ahead]), bend)
        })
        .collect()
}

/// The orientation the pair should have at each guiding point: along the path (the object carried lengthwise,
/// which is how it fits through passages), and the goal's orientation within `goal_zone` of the goal. Along
/// the path each point may face either way; the ends are chosen (two-state dynamic programme) so that the
/// total turning from `start_yaw` to `goal_yaw` is least, so the pair never arrives the wrong way round.
pub fn guide_yaws(guide: &[[f64; 2]], start_yaw: f64, goal_yaw: f64, goal_zone: f64) -> Vec<f64> {
    let n = guide.len();
    let end = guide[n - 1];
    let chords = guide_chords(guide, 0.5 * goal_zone);
    let axis: Vec<Option<f64>> = (0..n)
        .map(|i| {
            let p = guide[i];
            if n < 2 || (p[0] - end[0]).hypot(p[1] - end[1]) < goal_zone {
                return None; // the goal's own orientation
            }
            Some(chords[i].0)
        })
        .collect();
    let turn = |a: f64, b: f64| {
        let d = (b - a).rem_euclid(2.0 * PI);
        d.min(2.0 * PI - d)
    };
    let choice = |i: usize, s: usize| match axis[i] {
        Some(a) => a + PI * s as f64,
        None => goal_yaw,
    };
    // cost[i][s]: least turning from the start to point i facing choice(i, s); from[i][s]: the best s at i − 1.
    let mut cost = vec![[0.0f64; 2]; n];
    let mut from = vec![[0usize; 2]; n];
    for (s, c) in cost[0].iter_mut().enumerate() {
        *c = turn(start_yaw, choice(0, s));
    }
    for i in 1..n {
        for s in 0..2 {
            let (best, c) = (0..2)
                .map(|t| (t, cost[i - 1][t] + turn(choice(i - 1, t), choice(i, s))))
                .fold((0, f64::INFINITY), |acc, x| if x.1 < acc.1 { x } else { acc });
            cost[i][s] = c;
            from[i][s] = best;
        }
    }
    let mut s =
        if cost[n - 1][0] + turn(choice(n - 1, 0), goal_yaw) <= cost[n - 1][1] + turn(choice(n - 1, 1), goal_yaw) {
            0
        } else {
            1
        };
    let mut out = vec![0.0; n];
    for i in (0..n).rev() {
        out[i] = choice(i, s);
        s = from[i][s];
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_slid_target_lies_on_the_nodes_axis() {
        let from = Body { centre: [1.0, 2.0], heading: 0.5, distance: 3.0 }.config();
        let target = Body { centre: [4.0, -1.0], heading: 2.0, distance: 2.5 }.config();
        let slid = Body::of(&slide_target(&from, &target).unwrap());
        let (s, c) = 0.5f64.sin_cos();
        let along = 3.0 * c - 3.0 * s;
        assert!(
            (slid.centre[0] - (1.0 + along * c)).abs() < 1e-12 && (slid.centre[1] - (2.0 + along * s)).abs() < 1e-12
        );
        assert!((slid.heading - 2.0).abs() < 1e-12 && (slid.distance - 2.5).abs() < 1e-12);
        // Straight across the axis there is nothing to slide.
        let across = Body { centre: [1.0 - s, 2.0 + c], heading: 0.5, distance: 3.0 }.config();
        assert!(slide_target(&from, &across).is_none());
    }

    use super::*;
    use rand::SeedableRng;

    #[test]
    fn body_steps_keep_the_ideal_distance_and_each_uav_within_one_step() {
        let from = [0.0, 0.0, 3.0, 0.0];
        // Far target, same heading, other distance: the centre moves one step, d goes to the asked distance.
        let q = steer_body(&from, &[10.0, 1.0, 12.5, 1.0], true, 3.0, 0.25, 0.1);
        let b = Body::of(&q);
        assert!((b.distance - 3.0).abs() < 1e-12 && b.heading.abs() < 1e-12, "{b:?}");
        assert!((longest_uav_move(&from, &q) - 0.25).abs() < 1e-6);
        // Turning: the heading changes by at most max_turn, each UAV by at most one step.
        let mut rng = Pcg64Mcg::seed_from_u64(5);
        for _ in 0..2000 {
            let a = Body {
                centre: [rng.random::<f64>() * 4.0, rng.random::<f64>() * 4.0],
                heading: (rng.random::<f64>() - 0.5) * 2.0 * PI,
                distance: 2.2 + 1.2 * rng.random::<f64>(),
            };
            let t = Body {
                centre: [rng.random::<f64>() * 4.0, rng.random::<f64>() * 4.0],
                heading: (rng.random::<f64>() - 0.5) * 2.0 * PI,
                distance: 2.2 + 1.2 * rng.random::<f64>(),
            };
            let ordered = rng.random::<f64>() < 0.5;
            let (qa, qt) = (a.config(), t.config());
            let q = steer_body(&qa, &qt, ordered, 3.0, 0.25, 0.1);
            assert!(longest_uav_move(&qa, &q) <= 0.25 + 1e-12);
            let b = Body::of(&q);
            assert!(wrap_pi(b.heading - a.heading).abs() <= 0.1 + 1e-9);
            // d moves toward the ideal distance, never away from it.
            assert!((b.distance - 3.0).abs() <= (a.distance - 3.0).abs() + 1e-9);
            let turn = wrap_pi(t.heading - a.heading);
            let wanted = if ordered || turn.abs() <= 0.5 * PI { turn } else { wrap_pi(turn + PI) };
            assert!(wrap_pi(b.heading - a.heading) * wanted >= -1e-12, "turned the wrong way");
        }
        // Unordered: the target's other end is nearer, so the pair turns the short way (−), not by +170°.
        let t = Body { centre: [1.5, 0.0], heading: 170f64.to_radians(), distance: 3.0 }.config();
        let b = Body::of(&steer_body(&from, &t, false, 3.0, 0.25, 0.1));
        assert!(b.heading < 0.0 && b.heading >= -0.1 - 1e-12, "{b:?}");
        assert_eq!(steer_body(&from, &from, true, 3.0, 0.25, 0.1), from, "nothing to move");
    }

    #[test]
    fn pair_samples_lie_in_their_region_with_distances_in_range() {
        let mut rng = Pcg64Mcg::seed_from_u64(3);
        for _ in 0..1000 {
            let Sample::Unordered([a, b]) =
                sample_pair(&mut rng, Region::Disc { center: [5.0, 5.0], radius: 1.0 }, 2.0, 3.0, Orientation::Uniform)
            else {
                panic!("pair expected")
            };
            let d = (a[2] - a[0]).hypot(a[3] - a[1]);
            assert!((2.0..=3.0).contains(&d));
            let c = [(a[0] + a[2]) / 2.0, (a[1] + a[3]) / 2.0];
            assert!((c[0] - 5.0).hypot(c[1] - 5.0) <= 1.0 + 1e-12);
            assert_eq!([a[0], a[1]], [b[2], b[3]]);
        }
    }

    #[test]
    fn guide_yaws_turn_the_short_way_and_end_on_the_goal_yaw() {
        let guide: Vec<[f64; 2]> = (0..21).map(|i| [i as f64, 0.0]).collect();
        // Start facing up, goal facing +x: the path direction must be taken as +x, not −x.
        let yaws = guide_yaws(&guide, PI / 2.0, 0.0, 3.0);
        assert!(yaws[..17].iter().all(|&y| y.abs() < 1e-12), "{yaws:?}");
        assert!(yaws[18..].iter().all(|&y| y == 0.0));
        // Goal facing −x: the whole path is flown facing −x.
        let yaws = guide_yaws(&guide, PI / 2.0, PI, 3.0);
        assert!(yaws[..17].iter().all(|&y| (y - PI).abs() < 1e-12), "{yaws:?}");
    }

    #[test]
    fn guide_resampling_keeps_ends_and_spacing() {
        let g = resample_guide(&[[0.0, 0.0], [1.0, 0.0], [1.0, 2.05]], 0.5);
        assert_eq!(g[0], [0.0, 0.0]);
        assert_eq!(*g.last().unwrap(), [1.0, 2.05]);
        for w in g.windows(2) {
            let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            assert!(d <= 0.5 + 1e-9, "{d}");
        }
        assert_eq!(g.len(), 8); // 0, .5, 1 | (1,.5) (1,1) (1,1.5) (1,2) end
    }

    #[test]
    fn guide_chords_see_bends_over_their_window() {
        // Straight: no bend, the chord along the line.
        let line: Vec<[f64; 2]> = (0..11).map(|i| [0.5 * i as f64, 0.0]).collect();
        for (chord, bend) in guide_chords(&line, 1.5) {
            assert!(chord.abs() < 1e-12 && bend.abs() < 1e-12);
        }
        // An L (along +x to (5, 0), then +y): the corner's window sees the whole right angle, a point 2 m before
        // it none; the chord at the corner runs diagonally.
        let mut l: Vec<[f64; 2]> = (0..=10).map(|i| [0.5 * i as f64, 0.0]).collect();
        l.extend((1..=10).map(|i| [5.0, 0.5 * i as f64]));
        let c = guide_chords(&l, 1.5);
        assert!((c[10].1 - 0.5 * PI).abs() < 1e-12, "{:?}", c[10]);
        assert!((c[10].0 - 0.25 * PI).abs() < 1e-12);
        assert!(c[6].1.abs() < 1e-12, "{:?}", c[6]);
        // Window 0: the segment to the next point.
        let c0 = guide_chords(&l, 0.0);
        assert!(c0[9].0.abs() < 1e-12 && (c0[10].0 - 0.5 * PI).abs() < 1e-12);
    }
}
