//! INTERIM guiding path for the -Path planners, until the grid layer's `grid::guide::guiding_path` lands on
//! main (issue #3); then this file goes and `guiding_path` below forwards to it. A grid over the map at
//! `resolution`, a cell free when the exact clearance at its centre is at least the UAV radius, 8-connected
//! moves without corner cutting; A*: shortest path; Dijkstra: each move costs its length × (1 + 1 m /
//! clearance), so the path keeps to the middle of free space (the thesis's "optimal regarding distance from
//! the nearest obstacle").

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

use crate::world::World;
use crate::CoreError;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GuideMethod {
    AStar,
    Dijkstra,
}

impl GuideMethod {
    pub fn parse(name: &str) -> Result<GuideMethod, CoreError> {
        match name {
            "astar" => Ok(GuideMethod::AStar),
            "dijkstra" => Ok(GuideMethod::Dijkstra),
            other => Err(CoreError::InvalidInput(format!("unknown guide {other:?} (expected astar or dijkstra)"))),
        }
    }
}

/// A guiding path for the object centre, start and goal at its ends.
#[derive(Debug, Clone)]
pub struct GuidePath {
    pub points: Vec<[f64; 2]>,
    pub length: f64,
    pub min_clearance: f64,
    /// Seconds for the clearance grid and the search (Table 6.1's prepare time).
    pub prepare_time: f64,
}

pub fn guiding_path(
    world: &World,
    start: [f64; 2],
    goal: [f64; 2],
    method: GuideMethod,
    resolution: f64,
) -> Result<Option<GuidePath>, CoreError> {
    if !(resolution.is_finite() && resolution > 0.0) {
        return Err(CoreError::InvalidInput(format!("guide resolution must be positive, not {resolution}")));
    }
    let clock = Instant::now();
    let [x0, y0, x1, y1] = world.bounds();
    let cols = ((x1 - x0) / resolution).floor() as usize + 1;
    let rows = ((y1 - y0) / resolution).floor() as usize + 1;
    if cols * rows > 25_000_000 {
        return Err(CoreError::InvalidInput(format!("guide resolution {resolution} m is too fine for this map")));
    }
    let centre = |i: usize, j: usize| [x0 + i as f64 * resolution, y0 + j as f64 * resolution];
    let cell = |p: [f64; 2]| {
        let i = (((p[0] - x0) / resolution).round().max(0.0) as usize).min(cols - 1);
        let j = (((p[1] - y0) / resolution).round().max(0.0) as usize).min(rows - 1);
        j * cols + i
    };
    let need = world.formation().uav_radius;
    let clearance: Vec<f64> = (0..rows * cols).map(|k| world.clearance(centre(k % cols, k / cols))).collect();
    let (s, g) = (cell(start), cell(goal));
    let free = |k: usize| k == s || k == g || clearance[k] >= need;
    let octile = |a: usize, b: usize| {
        let (dx, dy) = (((a % cols) as f64 - (b % cols) as f64).abs(), ((a / cols) as f64 - (b / cols) as f64).abs());
        resolution * (dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy))
    };
    let mut dist = vec![f64::INFINITY; rows * cols];
    let mut prev = vec![usize::MAX; rows * cols];
    let mut heap = BinaryHeap::new();
    dist[s] = 0.0;
    heap.push(Reverse((0u64, s)));
    while let Some(Reverse((_, u))) = heap.pop() {
        if u == g {
            break;
        }
        let (ui, uj) = ((u % cols) as isize, (u / cols) as isize);
        for (di, dj) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
            let (vi, vj) = (ui + di, uj + dj);
            if vi < 0 || vj < 0 || vi >= cols as isize || vj >= rows as isize {
                continue;
            }
            let v = vj as usize * cols + vi as usize;
            if !free(v) {
                continue;
            }
            if di != 0 && dj != 0 && !(free(uj as usize * cols + vi as usize) && free(vj as usize * cols + ui as usize)) {
                continue; // no corner cutting
            }
            let len = if di != 0 && dj != 0 { resolution * std::f64::consts::SQRT_2 } else { resolution };
            let step = match method {
                GuideMethod::AStar => len,
                GuideMethod::Dijkstra => len * (1.0 + 1.0 / clearance[v].max(1e-3)),
            };
            let nd = dist[u] + step;
            if nd < dist[v] {
                dist[v] = nd;
                prev[v] = u;
                let key = nd + if method == GuideMethod::AStar { octile(v, g) } else { 0.0 };
                heap.push(Reverse((key.to_bits(), v))); // non-negative floats order like their bits
            }
        }
    }
    if !dist[g].is_finite() {
        return Ok(None);
    }
    let mut cells = vec![g];
    while *cells.last().unwrap() != s {
        cells.push(prev[*cells.last().unwrap()]);
    }
    cells.reverse();
    let mut points: Vec<[f64; 2]> = cells.iter().map(|&k| centre(k % cols, k / cols)).collect();
    points[0] = start;
    *points.last_mut().unwrap() = goal;
    let length = points.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum();
    let min_clearance = cells.iter().map(|&k| clearance[k]).fold(f64::INFINITY, f64::min);
    Ok(Some(GuidePath { points, length, min_clearance, prepare_time: clock.elapsed().as_secs_f64() }))
}
