//! Shortest paths: generic A* and Dijkstra over successor closures, and fast versions specialised for
//! dense 8-connected grids (flat arrays, a binary heap, no hash map).
//!
//! Grid moves: 8-connected, orthogonal steps cost 1 and diagonal steps √2 (times the mean weight of the
//! two cells when weights are given), and no corner cutting: a diagonal step needs both cells beside it
//! free. This is the Moving AI "octile" benchmark convention.

use std::cmp::Ordering;
use std::collections::hash_map::Entry as MapEntry;
use std::collections::{BinaryHeap, HashMap};
use std::hash::Hash;

use crate::CoreError;

const SQRT_2: f64 = std::f64::consts::SQRT_2;

/// An open-list entry: lowest `f` first; among equal `f`, the deeper node (higher `g`) first.
#[derive(Clone, Copy, Debug)]
struct Open {
    f: f64,
    g: f64,
    node: usize,
}

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: the "greatest" entry is the one with the smallest f.
        other.f.total_cmp(&self.f).then_with(|| self.g.total_cmp(&other.g)).then_with(|| other.node.cmp(&self.node))
    }
}

/// Generic A*: `successors(n)` yields `(neighbour, step cost ≥ 0)`, `heuristic(n)` must never overestimate
/// the remaining cost (and be consistent for the first path found to be optimal without re-expansions).
/// Returns the node sequence from `start` to the first goal node and its cost, or `None` when no goal node is
/// reachable (the search ends once the reachable set is exhausted, so an infinite graph may not end).
pub fn astar<N, FN, IN, FH, FG>(
    start: &N,
    mut successors: FN,
    mut heuristic: FH,
    mut is_goal: FG,
) -> Option<(Vec<N>, f64)>
where
    N: Eq + Hash + Clone,
    FN: FnMut(&N) -> IN,
    IN: IntoIterator<Item = (N, f64)>,
    FH: FnMut(&N) -> f64,
    FG: FnMut(&N) -> bool,
{
    // Nodes are numbered in discovery order; the map is only looked up, never iterated.
    let mut index: HashMap<N, usize> = HashMap::new();
    let mut nodes: Vec<N> = vec![start.clone()];
    let mut parent: Vec<usize> = vec![usize::MAX];
    let mut g: Vec<f64> = vec![0.0];
    index.insert(start.clone(), 0);
    let mut open = BinaryHeap::new();
    open.push(Open { f: heuristic(start), g: 0.0, node: 0 });
    while let Some(Open { g: gu, node: u, .. }) = open.pop() {
        if gu > g[u] {
            continue; // stale entry
        }
        if is_goal(&nodes[u]) {
            let mut path = Vec::new();
            let mut k = u;
            while k != usize::MAX {
                path.push(nodes[k].clone());
                k = parent[k];
            }
            path.reverse();
            return Some((path, gu));
        }
        let here = nodes[u].clone();
        for (v, step) in successors(&here) {
            let gv = gu + step;
            let k = match index.entry(v) {
                MapEntry::Occupied(e) => {
                    let k = *e.get();
                    if gv >= g[k] {
                        continue;
                    }
                    g[k] = gv;
                    parent[k] = u;
                    k
                }
                MapEntry::Vacant(e) => {
                    let k = nodes.len();
                    nodes.push(e.key().clone());
                    e.insert(k);
                    parent.push(u);
                    g.push(gv);
                    k
                }
            };
            let h = heuristic(&nodes[k]);
            open.push(Open { f: gv + h, g: gv, node: k });
        }
    }
    None
}

/// Generic Dijkstra: [`astar`] with a zero heuristic.
pub fn dijkstra<N, FN, IN, FG>(start: &N, successors: FN, is_goal: FG) -> Option<(Vec<N>, f64)>
where
    N: Eq + Hash + Clone,
    FN: FnMut(&N) -> IN,
    IN: IntoIterator<Item = (N, f64)>,
    FG: FnMut(&N) -> bool,
{
    astar(start, successors, |_| 0.0, is_goal)
}

/// The octile distance between two cells: the grid path length without obstacles.
pub fn octile(a: [usize; 2], b: [usize; 2]) -> f64 {
    let dr = a[0].abs_diff(b[0]) as f64;
    let dc = a[1].abs_diff(b[1]) as f64;
    dr.max(dc) + (SQRT_2 - 1.0) * dr.min(dc)
}

/// The 8 moves (drow, dcol); the first four are orthogonal.
pub const MOVES: [(isize, isize); 8] = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)];

/// The neighbours of `cell` reachable in one move on a `rows × cols` grid, with the move's length
/// (1 or √2), without corner cutting. For the generic searches and for tests; the fast grid searches
/// below do the same on a padded flat array.
pub fn grid_successors(free: &[bool], rows: usize, cols: usize, cell: [usize; 2]) -> Vec<([usize; 2], f64)> {
    let ok = |r: isize, c: isize| {
        r >= 0 && c >= 0 && (r as usize) < rows && (c as usize) < cols && free[r as usize * cols + c as usize]
    };
    let (r, c) = (cell[0] as isize, cell[1] as isize);
    let mut out = Vec::with_capacity(8);
    for (k, &(dr, dc)) in MOVES.iter().enumerate() {
        if !ok(r + dr, c + dc) {
            continue;
        }
        if k >= 4 && !(ok(r + dr, c) && ok(r, c + dc)) {
            continue;
        }
        out.push(([(r + dr) as usize, (c + dc) as usize], if k < 4 { 1.0 } else { SQRT_2 }));
    }
    out
}

/// A path found on a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPath {
    /// From start to goal, both included, each `[row, col]`; consecutive cells are one move apart.
    pub cells: Vec<[usize; 2]>,
    /// Geometric length in cells: orthogonal moves count 1, diagonal ones √2.
    pub length: f64,
    /// The cost the search minimised (equal to `length` without cell weights).
    pub cost: f64,
}

const BLOCKED: u8 = 0;
/// Free and not reached yet: its `g` and parent are not set.
const NEW: u8 = 1;
/// Reached: `g` and parent hold the best path found so far.
const OPEN: u8 = 2;
const CLOSED: u8 = 3;

/// A monotone priority queue (radix heap) on non-negative f64 keys, which order like their bit patterns.
/// A* with a consistent heuristic and Dijkstra with non-negative costs pop keys in non-decreasing order,
/// which is all a radix heap needs; a key that rounding puts an ulp below the last popped one is raised
/// to it. Entries with equal keys come out last in, first out (the deeper node first).
struct RadixHeap {
    last: u64,
    buckets: Vec<Vec<(u64, u32)>>,
}

impl RadixHeap {
    fn new() -> Self {
        RadixHeap { last: 0, buckets: (0..65).map(|_| Vec::new()).collect() }
    }

    #[inline(always)]
    fn bucket(key: u64, last: u64) -> usize {
        64 - (key ^ last).leading_zeros() as usize
    }

    #[inline(always)]
    fn push(&mut self, key: f64, node: u32) {
        let k = key.to_bits().max(self.last);
        self.buckets[Self::bucket(k, self.last)].push((k, node));
    }

    fn pop(&mut self) -> Option<u32> {
        if self.buckets[0].is_empty() {
            let i = (1..65).find(|&i| !self.buckets[i].is_empty())?;
            let items = std::mem::take(&mut self.buckets[i]);
            self.last = items.iter().map(|e| e.0).min().unwrap_or(self.last);
            for &(k, n) in &items {
                self.buckets[Self::bucket(k, self.last)].push((k, n));
            }
            // Keep the emptied vector's allocation for later redistributions.
            let mut items = items;
            items.clear();
            self.buckets[i] = items;
        }
        self.buckets[0].pop().map(|e| e.1)
    }
}

/// Geometric length of a cell path (1 per orthogonal move, √2 per diagonal one).
pub fn path_length(cells: &[[usize; 2]]) -> f64 {
    let (mut orth, mut diag) = (0usize, 0usize);
    for w in cells.windows(2) {
        if w[0][0] != w[1][0] && w[0][1] != w[1][1] {
            diag += 1;
        } else {
            orth += 1;
        }
    }
    orth as f64 + diag as f64 * SQRT_2
}

/// Optimal 8-connected A* with the octile heuristic. `free` is row-major, `true` = passable.
/// `Ok(None)` when the goal is unreachable (or start or goal is blocked).
pub fn grid_astar(
    free: &[bool],
    rows: usize,
    cols: usize,
    start: [usize; 2],
    goal: [usize; 2],
) -> Result<Option<GridPath>, CoreError> {
    grid_search(free, rows, cols, start, goal, None, true)
}

/// Dijkstra on the same graph. Without `weights`, edges cost their length (1 or √2); with a per-cell
/// weight array, the move from cell u to cell v costs `length · (w(u) + w(v)) / 2` (the trapezoid rule
/// for the integral of the weight along the move). Weights must be finite and non-negative.
pub fn grid_dijkstra(
    free: &[bool],
    rows: usize,
    cols: usize,
    start: [usize; 2],
    goal: [usize; 2],
    weights: Option<&[f64]>,
) -> Result<Option<GridPath>, CoreError> {
    grid_search(free, rows, cols, start, goal, weights, false)
}

fn check_cell(name: &str, cell: [usize; 2], rows: usize, cols: usize) -> Result<(), CoreError> {
    if cell[0] >= rows || cell[1] >= cols {
        return Err(CoreError::InvalidInput(format!(
            "{name} cell ({}, {}) lies outside the {rows} × {cols} grid",
            cell[0], cell[1]
        )));
    }
    Ok(())
}

/// The shared dense-grid search. The grid is copied into a frame one cell wider on every side, all
/// blocked, so that neighbour indices are constant offsets and need no bounds checks.
fn grid_search(
    free: &[bool],
    rows: usize,
    cols: usize,
    start: [usize; 2],
    goal: [usize; 2],
    weights: Option<&[f64]>,
    heuristic: bool,
) -> Result<Option<GridPath>, CoreError> {
    if rows.checked_mul(cols) != Some(free.len()) {
        return Err(CoreError::Shape(format!("grid has {} cells, not {rows} × {cols}", free.len())));
    }
    if let Some(w) = weights {
        if w.len() != free.len() {
            return Err(CoreError::Shape(format!("weights have {} cells, the grid {}", w.len(), free.len())));
        }
        if let Some(bad) = w.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
            return Err(CoreError::InvalidInput(format!("cell weights must be finite and ≥ 0, found {bad}")));
        }
    }
    check_cell("start", start, rows, cols)?;
    check_cell("goal", goal, rows, cols)?;
    let width = cols + 2;
    let padded = (rows + 2)
        .checked_mul(width)
        .filter(|&n| n < u32::MAX as usize)
        .ok_or_else(|| CoreError::InvalidInput(format!("grid of {rows} × {cols} cells is too large")))?;
    let at = |cell: [usize; 2]| (cell[0] + 1) * width + cell[1] + 1;
    if !free[start[0] * cols + start[1]] || !free[goal[0] * cols + goal[1]] {
        return Ok(None);
    }
    if start == goal {
        return Ok(Some(GridPath { cells: vec![start], length: 0.0, cost: 0.0 }));
    }

    // Cell states: BLOCKED (the frame and obstacles), NEW, OPEN, CLOSED (expanded). Only reached cells'
    // g and parent are read, so those arrays start zeroed (untouched pages cost nothing).
    let mut state = vec![BLOCKED; padded];
    for r in 0..rows {
        let dst = &mut state[(r + 1) * width + 1..(r + 1) * width + 1 + cols];
        for (d, &f) in dst.iter_mut().zip(&free[r * cols..(r + 1) * cols]) {
            *d = if f { NEW } else { BLOCKED };
        }
    }
    // Cell weights on the padded frame (blocked cells are never entered, their weight does not matter).
    let wpad: Option<Vec<f64>> = weights.map(|w| {
        let mut p = vec![0.0; padded];
        for r in 0..rows {
            p[(r + 1) * width + 1..(r + 1) * width + 1 + cols].copy_from_slice(&w[r * cols..(r + 1) * cols]);
        }
        p
    });

    let (gr, gc) = (goal[0] as isize, goal[1] as isize);
    let h = |r: isize, c: isize| -> f64 {
        if !heuristic {
            return 0.0;
        }
        let dr = (r - gr).abs();
        let dc = (c - gc).abs();
        let (lo, hi) = if dr < dc { (dr, dc) } else { (dc, dr) };
        hi as f64 + (SQRT_2 - 1.0) * lo as f64
    };

    let mut g = vec![0f64; padded];
    let mut parent = vec![0u32; padded];
    let s = at(start);
    let t = at(goal);
    g[s] = 0.0;
    state[s] = OPEN;
    let mut open = RadixHeap::new();
    open.push(h(start[0] as isize, start[1] as isize), s as u32);
    let mut found = false;
    while let Some(u) = open.pop() {
        let u = u as usize;
        if state[u] == CLOSED {
            continue; // a stale entry: the node was expanded from a better one already
        }
        if u == t {
            found = true;
            break;
        }
        state[u] = CLOSED;
        let gu = g[u];
        let r = (u / width) as isize - 1;
        let c = (u % width) as isize - 1;
        // Relaxes the move to v (drow, dcol, length); u is an interior cell of the padded frame, so its
        // eight neighbours are in range.
        macro_rules! relax {
            ($v:expr, $dr:expr, $dc:expr, $len:expr) => {{
                let v: usize = $v;
                let sv = state[v];
                if sv == NEW || sv == OPEN {
                    let step = match &wpad {
                        None => $len,
                        Some(wp) => $len * 0.5 * (wp[u] + wp[v]),
                    };
                    let gv = gu + step;
                    if sv == NEW || gv < g[v] {
                        g[v] = gv;
                        parent[v] = u as u32;
                        state[v] = OPEN;
                        open.push(gv + h(r + $dr, c + $dc), v as u32);
                    }
                }
            }};
        }
        let (up, down, left, right) = (u - width, u + width, u - 1, u + 1);
        let pass = |i: usize| state[i] != BLOCKED;
        let (pu, pd, pl, pr) = (pass(up), pass(down), pass(left), pass(right));
        relax!(up, -1, 0, 1.0);
        relax!(down, 1, 0, 1.0);
        relax!(left, 0, -1, 1.0);
        relax!(right, 0, 1, 1.0);
        // No corner cutting: a diagonal move needs both orthogonal neighbours beside it passable.
        if pu && pl {
            relax!(up - 1, -1, -1, SQRT_2);
        }
        if pu && pr {
            relax!(up + 1, -1, 1, SQRT_2);
        }
        if pd && pl {
            relax!(down - 1, 1, -1, SQRT_2);
        }
        if pd && pr {
            relax!(down + 1, 1, 1, SQRT_2);
        }
    }
    if !found {
        return Ok(None);
    }
    let mut cells = Vec::new();
    let mut k = t;
    loop {
        cells.push([k / width - 1, k % width - 1]);
        if k == s {
            break;
        }
        k = parent[k] as usize;
    }
    cells.reverse();
    let length = path_length(&cells);
    Ok(Some(GridPath { cells, length, cost: g[t] }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64Mcg;

    fn parse(rows: &[&str]) -> (Vec<bool>, usize, usize) {
        let cols = rows[0].len();
        (rows.iter().flat_map(|r| r.bytes().map(|b| b == b'.')).collect(), rows.len(), cols)
    }

    fn valid_path(free: &[bool], rows: usize, cols: usize, p: &GridPath, s: [usize; 2], t: [usize; 2]) {
        assert_eq!(p.cells.first(), Some(&s));
        assert_eq!(p.cells.last(), Some(&t));
        for w in p.cells.windows(2) {
            let succ = grid_successors(free, rows, cols, w[0]);
            assert!(succ.iter().any(|(n, _)| *n == w[1]), "illegal move {:?} -> {:?}", w[0], w[1]);
        }
    }

    #[test]
    fn no_corner_cutting() {
        let (free, rows, cols) = parse(&[".#", "#."]);
        assert_eq!(grid_astar(&free, rows, cols, [0, 0], [1, 1]).unwrap(), None);
        let (free, rows, cols) = parse(&["..", "#.", ".."]);
        let p = grid_astar(&free, rows, cols, [0, 0], [2, 0]).unwrap().unwrap();
        // (0,0) -> (0,1) -> (1,1) -> (2,0) would cut the corner of (1,0): four orthogonal moves instead.
        assert!((p.length - 4.0).abs() < 1e-12, "{p:?}");
        valid_path(&free, rows, cols, &p, [0, 0], [2, 0]);
    }

    #[test]
    fn trivial_and_blocked_queries() {
        let (free, rows, cols) = parse(&["...", ".#.", "..."]);
        let p = grid_astar(&free, rows, cols, [0, 0], [0, 0]).unwrap().unwrap();
        assert_eq!(p.cells, vec![[0, 0]]);
        assert_eq!(p.length, 0.0);
        assert_eq!(grid_astar(&free, rows, cols, [0, 0], [1, 1]).unwrap(), None);
        assert!(grid_astar(&free, rows, cols, [0, 0], [3, 0]).is_err());
        assert!(grid_astar(&free[..8], rows, cols, [0, 0], [2, 2]).is_err());
        assert!(grid_dijkstra(&free, rows, cols, [0, 0], [2, 2], Some(&[1.0; 8])).is_err());
        assert!(grid_dijkstra(&free, rows, cols, [0, 0], [2, 2], Some(&[f64::NAN; 9])).is_err());
    }

    #[test]
    fn fast_searches_agree_with_the_generic_ones() {
        let mut rng = Pcg64Mcg::seed_from_u64(11);
        for case in 0..200 {
            let rows = rng.random_range(1..30);
            let cols = rng.random_range(1..30);
            let free: Vec<bool> = (0..rows * cols).map(|_| rng.random_bool(0.7)).collect();
            let weights: Vec<f64> = (0..rows * cols).map(|_| rng.random_range(0.5..3.0)).collect();
            let s = [rng.random_range(0..rows), rng.random_range(0..cols)];
            let t = [rng.random_range(0..rows), rng.random_range(0..cols)];
            let fa = grid_astar(&free, rows, cols, s, t).unwrap();
            let fd = grid_dijkstra(&free, rows, cols, s, t, None).unwrap();
            let fw = grid_dijkstra(&free, rows, cols, s, t, Some(&weights)).unwrap();
            let ok = |c: &[usize; 2]| free[c[0] * cols + c[1]];
            let reference = if ok(&s) && ok(&t) {
                astar(&s, |c| grid_successors(&free, rows, cols, *c), |c| octile(*c, t), |c| *c == t)
            } else {
                None
            };
            let weighted = if ok(&s) && ok(&t) {
                dijkstra(
                    &s,
                    |c| {
                        let wc = weights[c[0] * cols + c[1]];
                        grid_successors(&free, rows, cols, *c)
                            .into_iter()
                            .map(|(n, l)| (n, l * 0.5 * (wc + weights[n[0] * cols + n[1]])))
                            .collect::<Vec<_>>()
                    },
                    |c| *c == t,
                )
            } else {
                None
            };
            match reference {
                None => {
                    assert_eq!(fa, None, "case {case}");
                    assert_eq!(fd, None);
                    assert_eq!(fw, None);
                }
                Some((_, len)) => {
                    let (fa, fd, fw) = (fa.unwrap(), fd.unwrap(), fw.unwrap());
                    assert!((fa.length - len).abs() < 1e-9 && (fd.length - len).abs() < 1e-9, "case {case}");
                    valid_path(&free, rows, cols, &fa, s, t);
                    valid_path(&free, rows, cols, &fd, s, t);
                    valid_path(&free, rows, cols, &fw, s, t);
                    let (_, wcost) = weighted.unwrap();
                    assert!((fw.cost - wcost).abs() < 1e-9 * wcost.max(1.0), "case {case}");
                    assert!(fw.length >= len - 1e-9);
                }
            }
        }
    }
}
