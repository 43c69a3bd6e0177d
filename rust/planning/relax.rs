//! Squeeze relaxation (docs/planning.md): the T-RRT planners' last part. Each node of the found path where the
//! pair is off its ideal distance is moved, at its own UAV distance, to where the pair has the most room
//! (a pattern search over its object centre and heading, the pair's clearance as the measure), and its
//! distance is then moved toward the ideal one by twice that room: lengthening the pair by δ moves each end by
//! δ/2 along its axis, so no part comes nearer an obstacle by more than δ/2. A move stands only if the node and
//! its two motions pass the exact checks and each UAV still moves at most one step along each motion. The
//! sweeps repeat while some node gains; the path keeps its nodes and ends.

use super::sampling::{longest_uav_move, Body};
use super::transition::uav_distance;
use super::{ConfigSpace, PlanParams};
use crate::world::Config;

/// Clearance kept by the lengthening (m), so that the relaxed node does not touch.
const MARGIN: f64 = 1e-3;
/// Pattern-search step sizes for the centre (m); the heading's are these over half the UAV distance (the arc
/// a UAV moves).
const STEPS: [f64; 3] = [0.02, 0.008, 0.003];
/// Rounds of the pattern search at each step size.
const ROUNDS: usize = 3;
/// Nodes closer than this to the ideal distance are left as they are (m).
const SETTLED: f64 = 1e-4;

/// Relax `path` in place (see the module doc); returns how many node moves stood.
pub fn relax_squeezes<S: ConfigSpace + ?Sized>(
    space: &S,
    path: &mut Vec<Config>,
    ideal_distance: f64,
    params: &PlanParams,
) -> usize {
    subdivide_squeezes(path, ideal_distance);
    let n = path.len();
    let mut moves = 0;
    if n < 3 {
        return 0;
    }
    // A node's search depends only on it and its two neighbours: after the first sweep it is searched again only
    // if one of the three moved since (the same search would fail the same way). `moved[i]`: the move count
    // when node i last moved; `searched[i]`: the move count when it was last searched.
    let (mut moved, mut searched) = (vec![0usize; n], vec![0usize; n]);
    for sweep in 0..params.relax_sweeps {
        let mut gained = false;
        for i in 1..n - 1 {
            let q = path[i];
            let d = uav_distance(&q);
            if (d - ideal_distance).abs() <= SETTLED {
                continue;
            }
            if sweep > 0 && moved[i - 1].max(moved[i]).max(moved[i + 1]) <= searched[i] {
                continue;
            }
            searched[i] = moves;
            let (prev, next) = (path[i - 1], path[i + 1]);
            let Some(room) = space.pair_clearance(&q) else {
                return moves;
            };
            let body = Body::of(&q);
            let fits = |b: &Body| {
                let c = b.config();
                longest_uav_move(&prev, &c) <= params.step && longest_uav_move(&c, &next) <= params.step
            };
            let (centred, room) = centre_by_clearance(space, body, room, fits);
            let reach = 2.0 * (room - MARGIN);
            if reach <= 0.0 {
                continue;
            }
            let gap = ideal_distance - d;
            let distance = d + gap.signum() * reach.min(gap.abs());
            let candidate = Body { distance, ..centred }.config();
            let step = params.step;
            let keeps_steps = longest_uav_move(&prev, &candidate) <= step + 1e-9
                && longest_uav_move(&candidate, &next) <= step + 1e-9;
            if keeps_steps
                && space.config_feasible(&candidate)
                && space.motion_feasible_from_feasible(&prev, &candidate)
                && space.motion_feasible_from_feasible(&candidate, &next)
            {
                path[i] = candidate;
                moves += 1;
                moved[i] = moves;
                gained = true;
            }
        }
        if !gained {
            break;
        }
    }
    moves
}

/// Halve every motion that has an end off the ideal distance at its 4-D midpoint, so that the nodes there have
/// room to move within one step of their neighbours. Each half is a part of a motion the exact check passed,
/// so the path stays feasible and its motions' UAV distances stay as they were.
fn subdivide_squeezes(path: &mut Vec<Config>, ideal_distance: f64) {
    let off = |q: &Config| (uav_distance(q) - ideal_distance).abs() > SETTLED;
    let mut out = Vec::with_capacity(2 * path.len());
    for w in path.windows(2) {
        out.push(w[0]);
        if off(&w[0]) || off(&w[1]) {
            // the 4-D midpoint: the two halves are the two halves of the checked straight motion
            out.push(std::array::from_fn(|k| 0.5 * (w[0][k] + w[1][k])));
        }
    }
    out.push(*path.last().expect("a path has nodes"));
    *path = out;
}

/// The pose near `body` (same UAV distance) where the pair's clearance is largest, by a pattern search over
/// the centre and the heading; returns it with its clearance (`room`: the clearance at `body`).
fn centre_by_clearance<S: ConfigSpace + ?Sized>(
    space: &S,
    body: Body,
    room: f64,
    fits: impl Fn(&Body) -> bool,
) -> (Body, f64) {
    let (mut best, mut best_room) = (body, room);
    let arm = 0.5 * body.distance;
    for h in STEPS {
        for _ in 0..ROUNDS {
            let mut improved = false;
            for k in 0..6 {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                let mut b = best;
                match k / 2 {
                    0 => b.centre[0] += sign * h,
                    1 => b.centre[1] += sign * h,
                    _ => b.heading += sign * h / arm,
                }
                if !fits(&b) {
                    continue;
                }
                if let Some(r) = space.pair_clearance(&b.config()) {
                    if r > best_room {
                        (best, best_room) = (b, r);
                        improved = true;
                    }
                }
            }
            if !improved {
                break;
            }
        }
    }
    (best, best_room)
}
