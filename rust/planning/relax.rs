//! Squeeze relaxation (docs/planning.md): the T-RRT planners' last part. Each node of the found path where the
//! pair is off its ideal distance is moved, at its own UAV distance, to where the pair has the most room
//! (a pattern search over its object centre and heading, the pair's clearance as the measure), and its
//! distance is then moved toward the ideal one by twice that room: lengthening the pair by δ moves each end by
//! δ/2 along its axis, so no part comes nearer an obstacle by more than δ/2. The lengthening is cut (bisection)
//! to what keeps each UAV within one step of both neighbours. A move stands only if the node and its two
//! motions pass the exact checks. The sweeps (over the nodes deformed at least half as much as the worst) repeat
//! while some node gains; then the worst node, its long motions halved and with its neighbours, is relaxed
//! again while it gains. The path keeps its ends; nodes are only added, on checked motions.

use std::collections::HashSet;

use super::sampling::{longest_uav_move, Body};
use super::transition::uav_distance;
use super::{ConfigSpace, PlanParams};
use crate::world::Config;

/// Clearance kept by the lengthening (m): the chord allowance, so that the curve made from a relaxed node can
/// keep it too on a map without a clearance margin (1 mm left hairpin's exported lines touching a wall).
const MARGIN: f64 = crate::world::CHORD_ALLOWANCE;
/// Pattern-search step sizes for the centre (m); the heading's are these over half the UAV distance (the arc
/// a UAV moves).
const STEPS: [f64; 2] = [0.02, 0.005];
/// The pattern search's moves (each both ways): the centre along x and along y, a turn about the centre, and a
/// turn about either UAV (at a corner the pair pivots on one end; without these two the search stalled where a
/// move along one coordinate alone takes room from one part as it gives room to another: acute:0's worst node
/// at 0.491 m where its heading allows 0.460 m).
const MOVES: usize = 5;
/// Rounds of the pattern search at each step size (steps 0.02, 0.008, 0.003 m and 3 rounds: 1.9× the clearance
/// queries for 1-4 mm less deformation on the tuning maps).
const ROUNDS: usize = 2;
/// Bisections of the lengthening that keeps each UAV within one step of its neighbours.
const STEP_BISECTIONS: usize = 12;
/// The sweeps relax the nodes deformed at least this share of the most deformed node's |d − l|.
const SWEEP_SHARE: f64 = 0.5;
/// Rounds of the worst-first relaxation at most, nodes relaxed on either side of the worst one, and the gain (m)
/// of the worst node's deviation below which it stops.
const FOCUS_ROUNDS: usize = 200;
const FOCUS_REACH: usize = 2;
const FOCUS_GAIN: f64 = 2e-3;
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
    if n < 3 || space.pair_clearance(&path[0]).is_none() {
        return 0;
    }
    // A node's search depends only on it and its two neighbours: after the first sweep it is searched again only
    // if one of the three moved since (the same search would fail the same way). `moved[i]`: the move count
    // when node i last moved; `searched[i]`: the move count when it was last searched.
    let (mut moved, mut searched) = (vec![0usize; n], vec![0usize; n]);
    // Only the nodes deformed at least `SWEEP_SHARE` as much as the most deformed one: the others change neither
    // the path's max |d − l| nor much of its cost (eq. 6.1's fourth power: a sixteenth at half the deviation), and
    // every candidate move costs two exact motion checks.
    let deviation = |q: &Config| (uav_distance(q) - ideal_distance).abs();
    let worth = SETTLED.max(SWEEP_SHARE * path.iter().map(deviation).fold(0.0, f64::max));
    for sweep in 0..params.relax_sweeps {
        let mut gained = false;
        for i in 1..n - 1 {
            if deviation(&path[i]) <= worth {
                continue;
            }
            if sweep > 0 && moved[i - 1].max(moved[i]).max(moved[i + 1]) <= searched[i] {
                continue;
            }
            searched[i] = moves;
            if relax_node(space, path, i, ideal_distance, params) {
                moves += 1;
                moved[i] = moves;
                gained = true;
            }
        }
        if !gained {
            break;
        }
    }
    if params.relax_sweeps > 0 {
        moves += relax_worst(space, path, ideal_distance, params);
    }
    moves
}

/// The worst node first: while the most deformed node gains, halve the long motions about it (so that it and
/// its neighbours may move further within one step of each other) and relax it and `FOCUS_REACH` nodes on
/// either side. The max |d − l| of a path is one node's (or a plateau's, node after node), which sweeps over the
/// whole path reach only as fast as the step limit between neighbours lets them.
fn relax_worst<S: ConfigSpace + ?Sized>(
    space: &S,
    path: &mut Vec<Config>,
    ideal_distance: f64,
    params: &PlanParams,
) -> usize {
    let deviation = |q: &Config| (uav_distance(q) - ideal_distance).abs();
    let mut moves = 0;
    let mut failed: HashSet<[u64; 12]> = HashSet::new();
    for _ in 0..FOCUS_ROUNDS {
        let n = path.len();
        let Some(worst) = (1..n - 1).max_by(|&a, &b| deviation(&path[a]).total_cmp(&deviation(&path[b]))) else {
            break;
        };
        let before = deviation(&path[worst]);
        if before <= SETTLED {
            break;
        }
        let target = path[worst];
        let (lo, hi) = (worst.saturating_sub(FOCUS_REACH).max(1), (worst + FOCUS_REACH).min(n - 2));
        split_long_motions(path, lo - 1, hi + 1, 0.5 * params.step);
        let n = path.len();
        // The worst node's index after the splits, and the window about it again.
        let worst = (lo..n - 1).find(|&i| path[i] == target).expect("splitting keeps the nodes");
        let (lo, hi) = (worst.saturating_sub(FOCUS_REACH).max(1), (worst + FOCUS_REACH).min(n - 2));
        // From the worst node outward, then the worst node again with its neighbours moved. A node whose search
        // failed with the same neighbours before is not searched again (the same search fails the same way).
        let order = std::iter::once(worst)
            .chain((1..=FOCUS_REACH).flat_map(|k| [worst.wrapping_sub(k), worst + k]))
            .filter(|&i| lo <= i && i <= hi)
            .chain(std::iter::once(worst));
        for i in order {
            let key: [u64; 12] = std::array::from_fn(|k| path[i - 1 + k / 4][k % 4].to_bits());
            if failed.contains(&key) {
                continue;
            }
            if relax_node(space, path, i, ideal_distance, params) {
                moves += 1;
            } else {
                failed.insert(key);
            }
        }
        if deviation(&path[worst]) > before - FOCUS_GAIN {
            break;
        }
    }
    moves
}

/// Insert the 4-D midpoint into every motion between nodes `from` and `to` (inclusive, clamped to the path) on
/// which a UAV moves farther than `longest`: parts of checked straight motions, so the path stays feasible.
fn split_long_motions(path: &mut Vec<Config>, from: usize, to: usize, longest: f64) {
    let to = to.min(path.len() - 1);
    let mut i = from;
    let mut end = to;
    while i < end {
        if longest_uav_move(&path[i], &path[i + 1]) > longest {
            let mid = std::array::from_fn(|k| 0.5 * (path[i][k] + path[i + 1][k]));
            path.insert(i + 1, mid);
            end += 1;
            i += 2;
        } else {
            i += 1;
        }
    }
}

/// Move node `i` of `path` (not an end) to where the pair has the most room at its UAV distance and lengthen
/// it toward l (module doc); true if the move stood.
fn relax_node<S: ConfigSpace + ?Sized>(
    space: &S,
    path: &mut [Config],
    i: usize,
    ideal_distance: f64,
    params: &PlanParams,
) -> bool {
    let q = path[i];
    let d = uav_distance(&q);
    if (d - ideal_distance).abs() <= SETTLED {
        return false;
    }
    let (prev, next) = (path[i - 1], path[i + 1]);
    let Some(room) = space.pair_clearance(&q) else {
        return false;
    };
    let step = params.step;
    let within_steps = |c: &Config| longest_uav_move(&prev, c) <= step && longest_uav_move(c, &next) <= step;
    let (centred, room) = centre_by_clearance(space, Body::of(&q), room, |b: &Body| within_steps(&b.config()));
    let reach = 2.0 * (room - MARGIN);
    if reach <= 0.0 {
        return false;
    }
    // Lengthen toward l by the reach, or by as much of it as keeps each UAV within one step of both neighbours
    // (the centred pose itself does); bisection, as a UAV's move grows with the change.
    let gap = ideal_distance - d;
    let lengthened = |change: f64| Body { distance: d + gap.signum() * change, ..centred }.config();
    let mut change = reach.min(gap.abs());
    if !within_steps(&lengthened(change)) {
        let (mut lo, mut hi) = (0.0, change);
        for _ in 0..STEP_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if within_steps(&lengthened(mid)) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        change = lo;
    }
    if change <= SETTLED {
        return false;
    }
    let candidate = lengthened(change);
    let ok = space.config_feasible(&candidate)
        && space.motion_feasible_from_feasible(&prev, &candidate)
        && space.motion_feasible_from_feasible(&candidate, &next);
    if ok {
        path[i] = candidate;
    }
    ok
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
/// the centre and the heading (`MOVES`); returns it with its clearance (`room`: the clearance at `body`).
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
            for k in 0..2 * MOVES {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                let mut b = best;
                let (s, c) = b.heading.sin_cos();
                match k / 2 {
                    0 => b.centre[0] += sign * h,
                    1 => b.centre[1] += sign * h,
                    2 => b.heading += sign * h / arm,
                    // A turn about either UAV (the other moving by h): at a corner the pair pivots on one end.
                    _ => {
                        let end = if k / 2 == 3 { 1.0 } else { -1.0 };
                        let turn = sign * h / body.distance;
                        b.heading += turn;
                        // the centre moves with the turn about the end at −end·arm along the axis
                        b.centre[0] += -s * end * arm * turn;
                        b.centre[1] += c * end * arm * turn;
                    }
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
