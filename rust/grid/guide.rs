//! Guiding paths for the object's centre (thesis §6.2, §8.2): the grid path that RRT-Path and
//! T-RRT-Path grow their tree along.
//!
//! The world is rasterised conservatively ([`OccupancyGrid`]) and its exact distance map `d` (metres from
//! each cell centre to the nearest occupied cell centre) computed. The centre of the pair may use a cell
//! when the pair, turned in line with its motion, fits there: its half width across the motion is
//! `r = max(uav_radius, object_width / 2)`, and since `d` is within `res / √2` of the true clearance,
//! the cells with `d ≥ r + res / √2` are those whose true clearance is certainly at least `r`.
//!
//! Let `B` be the bottleneck of the widest start–goal path through free cells (the largest `t` for which
//! the cells with `d ≥ t` still connect start and goal; see [`widest_bottleneck`]). Then:
//! - **A\***: the shortest 8-connected path (octile, no corner cutting) through the cells with
//!   `d ≥ min(r + res/√2, B)`: the required clearance where the map allows it, else the most it allows.
//! - **Dijkstra**: the path through the cells with `d ≥ B` that minimises
//!   `Σ step · (w(u) + w(v)) / 2` over its moves u → v (step = res or res·√2), with
//!   `w(c) = max(1, ρ / d(c))²` and `ρ = ideal_distance / 2 + uav_radius`, the clearance at which the
//!   pair can turn freely. Far from obstacles a move costs its length; closer than `ρ` it costs more,
//!   as the inverse square of the clearance. Its minimum clearance is `B`, the largest of any path, and so
//!   never smaller than A*'s.
//!
//! **Can the pair pass at all?** ([`narrowest_way`], the one rule `map check`, the guide and a failed plan's
//! diagnosis share.) The grid alone decides the clear cases: the widest way's bottleneck `B` at least
//! `r + res/√2` is certainly wide enough, `B + √2·res < r` certainly too narrow. In between (at the
//! [`CHECK_RESOLUTION`] grid, doors some 0.2 m either side of the needed width) the exact width decides: each
//! narrow place of the widest way (a local minimum of the distance map near its bottleneck) is measured with
//! [`narrowest_place`]; when all are wider than [`needed_width`] the pair can pass; a place no wider (as wide, the
//! pair would touch both sides: a collision) is closed and the next widest way is judged the same way, until one
//! passes or none is left.

use super::raster::OccupancyGrid;
use super::search::{grid_astar, grid_dijkstra};
use crate::choice::choice_enum;
use crate::world::World;
use crate::CoreError;

const SQRT_2: f64 = std::f64::consts::SQRT_2;

choice_enum! {
    /// Which search finds the guiding path.
    pub enum GuideMethod("guide method") {
        /// The shortest path (thesis: A*).
        AStar = "astar",
        /// The path that keeps away from obstacles (thesis: Dijkstra over the distance map).
        Dijkstra = "dijkstra",
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuideOptions {
    pub method: GuideMethod,
    /// Grid cell side (metres); [`super::raster::DEFAULT_RESOLUTION`] is 0.1.
    pub resolution: f64,
}

impl Default for GuideOptions {
    fn default() -> Self {
        GuideOptions { method: GuideMethod::AStar, resolution: super::raster::DEFAULT_RESOLUTION }
    }
}

/// A guiding path for the object's centre.
#[derive(Debug, Clone, PartialEq)]
pub struct GuidePath {
    /// Grid cells `[row, col]` from the start's cell to the goal's (rows grow with y).
    pub cells: Vec<[usize; 2]>,
    /// World coordinates: the exact start, the centres of the inner cells, the exact goal
    /// (as many points as cells, but 2 when start and goal share a cell).
    pub points: Vec<[f64; 2]>,
    /// Length of the polyline `points` (metres).
    pub length: f64,
    /// The smallest distance-map value over `cells` (metres): the path's clearance as the grid sees it,
    /// within `resolution / √2` of the true one.
    pub min_clearance: f64,
    /// Where that smallest value is ([`narrowest_place`] measures the way there).
    pub narrowest: [f64; 2],
}

/// The narrowest place of a way: a point, its exact clearance (`World::clearance`) and what the pair needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Narrowest {
    pub point: [f64; 2],
    /// Metres from `point` to the nearest obstacle or border edge.
    pub clearance: f64,
    /// `2 · clearance`: the width of the free disc centred on `point` (the gap's width when the way passes
    /// through its middle, as the widest way does).
    pub width: f64,
    /// [`needed_width`]: the narrowest gap the pair can pass at all.
    pub needed_width: f64,
    /// The verdict of [`narrowest_way`]: false when the pair cannot pass here (the grid shows the way certainly too
    /// narrow, or its exact width is no more than `needed_width`); a guide's own narrowest place is passable.
    pub passable: bool,
}

/// What a guide search found: the guide, or why there is none.
#[derive(Debug, Clone, PartialEq)]
pub struct GuideSearch {
    pub path: Option<GuidePath>,
    /// Without a path: the narrowest place of the widest way from start to goal (found at
    /// [`CHECK_RESOLUTION`]), or None when not even that grid connects them. None with a path.
    pub narrowest: Option<Narrowest>,
}

/// The grid, distance map and search region that a guiding path is found in (for plots and tests).
#[derive(Debug, Clone)]
pub struct GuideGrid {
    pub grid: OccupancyGrid,
    /// Metres, row-major like the grid.
    pub distance: Vec<f64>,
}

impl GuideGrid {
    pub fn new(world: &World, resolution: f64) -> Result<GuideGrid, CoreError> {
        let grid = OccupancyGrid::from_world(world, resolution)?;
        let distance = grid.distance_map()?;
        Ok(GuideGrid { grid, distance })
    }

    fn locate(&self, name: &str, p: [f64; 2]) -> Result<[usize; 2], CoreError> {
        self.grid.cell_of(p).ok_or_else(|| {
            CoreError::InvalidInput(format!("{name} point ({}, {}) lies outside the map's border box", p[0], p[1]))
        })
    }
}

/// The narrowest gap the pair can pass (metres): turned in line with its motion, its width across the motion is
/// the larger of a UAV's diameter and the object's width; turned any other way it is wider.
pub fn needed_width(world: &World) -> f64 {
    let f = world.formation();
    pair_width(f.uav_radius, f.object_width).0
}

/// [`needed_width`] of a pair with these UAVs and object (metres), and whether the UAVs' diameter (not the
/// object's width) sets it: the one formula, for a world or a formation not yet built into one.
pub fn pair_width(uav_radius: f64, object_width: f64) -> (f64, bool) {
    let diameter = 2.0 * uav_radius;
    (diameter.max(object_width), diameter >= object_width)
}

/// The clearance (metres, on the distance map) that the centre's cells must have: the pair's half width
/// across its motion plus the distance map's error bound.
pub fn required_clearance(world: &World, resolution: f64) -> f64 {
    needed_width(world) / 2.0 + resolution / SQRT_2
}

/// The cell side (m) at which a way the guide's grid does not certify is checked before it is refused or
/// followed: fine enough that the check errs by at most 7 cm (√2 · 0.05) on a gap's half width.
pub const CHECK_RESOLUTION: f64 = 0.05;

/// How many ways the passage check judges (each time closing the places it measured too narrow) before it leaves
/// the verdict to the planner: passable.
const MAX_WAYS: usize = 24;

/// At most this many narrow places of one way are measured exactly.
const MAX_PLACES: usize = 64;

/// Finds the guiding path of the object's centre from `start` to `goal` (world coordinates). No path when the
/// grid has no way, or when the widest way is certainly too narrow for the pair ([`narrowest_way`]); an error
/// for a bad resolution or an end outside the map.
pub fn guiding_path(
    world: &World,
    start: [f64; 2],
    goal: [f64; 2],
    opts: &GuideOptions,
) -> Result<GuideSearch, CoreError> {
    let gg = GuideGrid::new(world, opts.resolution)?;
    guiding_path_on(world, &gg, start, goal, opts.method)
}

/// [`guiding_path`] on a grid already built (so that both methods can share one).
///
/// The cells with the required clearance are used when they connect start and goal. When they do not, the
/// widest way is measured where this grid sees it narrowest ([`narrowest_place`] at its few lowest cells); if the
/// pair fits there, the guide takes the widest passage there is and the planner decides; if not, the whole map
/// is checked on a [`CHECK_RESOLUTION`] grid, and when even the widest way is certainly narrower than the pair
/// ([`narrowest_way`]) there is no guide.
pub fn guiding_path_on(
    world: &World,
    gg: &GuideGrid,
    start: [f64; 2],
    goal: [f64; 2],
    method: GuideMethod,
) -> Result<GuideSearch, CoreError> {
    let grid = &gg.grid;
    let (s, g) = (gg.locate("start", start)?, gg.locate("goal", goal)?);
    let free = grid.free();
    let (rows, cols) = (grid.rows, grid.cols);
    let d = &gg.distance;
    let region = |t: f64| -> Vec<bool> { d.iter().map(|&v| v >= t).collect() };
    let widest = || widest_way(&free, d, rows, cols, s, g);
    let required = required_clearance(world, grid.resolution);
    // When the required clearance does not connect start and goal: the bottleneck to search within, or None
    // when there is no guide, and the narrowest place that the passage check found. The check is the one rule
    // of `narrowest_way`: on this grid first (its widest way, its narrow places measured exactly, a fraction of
    // a millisecond), and only when that does not show a way wide enough on the fine grid, which alone may
    // refuse the guide.
    let fallback = |way: Option<(f64, Vec<usize>)>| -> Result<(Option<f64>, Option<Narrowest>), CoreError> {
        let bottleneck = way.map(|(b, _)| b);
        match (bottleneck, narrowest_way(world, start, goal, Some(gg))?) {
            (Some(b), Some(n)) if n.passable => Ok((Some(b), None)),
            (_, n) => Ok((None, n)),
        }
    };
    let (path, checked) = match method {
        GuideMethod::AStar => match grid_astar(&region(required), rows, cols, s, g)? {
            Some(p) => (Some(p), None),
            None => match fallback(widest())? {
                (Some(b), checked) => (grid_astar(&region(b.min(required)), rows, cols, s, g)?, checked),
                (None, checked) => (None, checked),
            },
        },
        GuideMethod::Dijkstra => {
            let (b, checked) = match widest() {
                Some((b, _)) if b >= required => (Some(b), None),
                way => fallback(way)?,
            };
            match b {
                Some(b) => {
                    let f = world.formation();
                    let rho = f.ideal_distance / 2.0 + f.uav_radius;
                    let weights: Vec<f64> = d
                        .iter()
                        .map(|&v| if v > 0.0 && v.is_finite() { (rho / v).max(1.0).powi(2) } else { 1.0 })
                        .collect();
                    (grid_dijkstra(&region(b), rows, cols, s, g, Some(&weights))?, checked)
                }
                None => (None, checked),
            }
        }
    };
    let Some(path) = path else {
        return Ok(GuideSearch { path: None, narrowest: checked });
    };
    let k = path.cells.len();
    let mut points: Vec<[f64; 2]> = Vec::with_capacity(k.max(2));
    points.push(start);
    for c in path.cells.iter().take(k.saturating_sub(1)).skip(1) {
        points.push(grid.cell_centre(*c));
    }
    points.push(goal);
    let length = points.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum();
    let (at, min_clearance) = path
        .cells
        .iter()
        .enumerate()
        .map(|(i, c)| (i, d[c[0] * cols + c[1]]))
        .fold((0, f64::INFINITY), |best, x| if x.1 < best.1 { x } else { best });
    let point = if at == 0 {
        start
    } else if at + 1 == k {
        goal
    } else {
        points[at]
    };
    let guide = GuidePath { cells: path.cells, points, length, min_clearance, narrowest: point };
    Ok(GuideSearch { path: Some(guide), narrowest: None })
}

/// The way's narrowest place at `point` (a guide's [`GuidePath::narrowest`]): the middle of the free space across
/// it there ([`centre_across`]) and its width, against the pair's.
pub fn narrowest_place(world: &World, point: [f64; 2], passable: bool) -> Narrowest {
    let (point, clearance) = centre_across(world, point);
    Narrowest { point, clearance, width: 2.0 * clearance, needed_width: needed_width(world), passable }
}

/// The middle of the free space across the way at `p`: moving from `p` straight away from its nearest obstacle
/// (the clearance's gradient), the clearance grows at rate 1 until the middle of the gap; from there
/// [`narrowest_chord`] finds the gap's narrowest chord nearby (a point in front of a door in a thin wall reaches
/// the middle between its jambs). Returns that point and its clearance (half the gap's width there; `p` and its
/// own when it is blocked). Some 30 to 70 exact clearance queries (tens of µs).
fn centre_across(world: &World, p: [f64; 2]) -> ([f64; 2], f64) {
    let c = world.clearance(p);
    if c <= 0.0 {
        return (p, c);
    }
    let h = 1e-4 * c.max(1e-2);
    let gx = (world.clearance([p[0] + h, p[1]]) - world.clearance([p[0] - h, p[1]])) / (2.0 * h);
    let gy = (world.clearance([p[0], p[1] + h]) - world.clearance([p[0], p[1] - h])) / (2.0 * h);
    let g = gx.hypot(gy);
    if g < 0.5 {
        return narrowest_chord(world, p, c); // on the medial axis: the gradient is no direction here
    }
    let at = |t: f64| [p[0] + t * gx / g, p[1] + t * gy / g];
    // `rising(t)`: still on the side of `p`'s obstacle, where the clearance is c + t (it is 1-Lipschitz).
    let tolerance = 1e-6 * c.max(1.0);
    let rising = |t: f64| world.clearance(at(t)) >= c + t - tolerance;
    let (mut lo, mut hi) = (0.0, c.max(1e-3));
    while rising(hi) && hi < 1e6 {
        (lo, hi) = (hi, 2.0 * hi);
    }
    for _ in 0..24 {
        let mid = 0.5 * (lo + hi);
        if rising(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let q = at(lo);
    narrowest_chord(world, q, world.clearance(q))
}

/// From `q` (clearance `c`) on the middle line of a gap, the middle of the gap's narrowest chord nearby: the nearest
/// obstacle points on either side of `q` span a chord whose middle is nearer both (its clearance half the chord,
/// never more than q's); repeated a few times, within `c` of `q`. Between parallel walls the first chord's middle is
/// `q` itself; between two jambs or two poles it is the narrowest place. The point found is kept only when it is
/// one (a saddle of the clearance: no lower a quarter of its clearance either way across its chord); otherwise the
/// chords were closing into a room's inner corner or a dead end, not across a gap, and `q` stays.
fn narrowest_chord(world: &World, q: [f64; 2], c: f64) -> ([f64; 2], f64) {
    if c <= 0.0 {
        return (q, c);
    }
    let (mut m, mut cm) = (q, c);
    let mut across = None; // the last chord's direction
    for _ in 0..12 {
        let Some(near) = world.nearest_obstacle_point(m) else { break };
        let (ux, uy) = (m[0] - near[0], m[1] - near[1]);
        let len = ux.hypot(uy);
        if len < 1e-12 {
            break;
        }
        let eps = 1e-4 * cm;
        let (ux, uy) = (ux / len * eps, uy / len * eps);
        let (Some(a), Some(b)) = (
            world.nearest_obstacle_point([m[0] - ux, m[1] - uy]),
            world.nearest_obstacle_point([m[0] + ux, m[1] + uy]),
        ) else {
            break;
        };
        let chord = (b[0] - a[0]).hypot(b[1] - a[1]);
        if chord < 1e-12 {
            break; // one point on both sides: no gap here
        }
        let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        let cmid = world.clearance(mid);
        // The middle may be clearer than `m` by the first step's tolerance (which stops just short of the middle
        // line), never by more; a step that no longer moves ends it.
        let moved = (mid[0] - m[0]).hypot(mid[1] - m[1]);
        if (mid[0] - q[0]).hypot(mid[1] - q[1]) > c || cmid.is_nan() || cmid > cm + 1e-5 * cm.max(1.0) {
            break;
        }
        (m, cm) = (mid, cmid);
        across = Some([(b[0] - a[0]) / chord, (b[1] - a[1]) / chord]);
        if moved < 1e-12 {
            break;
        }
    }
    let Some(dir) = across else { return (q, c) };
    let h = 0.25 * cm;
    let saddle = [1.0, -1.0].iter().all(|side| {
        let p = [m[0] - side * dir[1] * h, m[1] + side * dir[0] * h];
        world.clearance(p) >= cm * (1.0 - 1e-6)
    });
    if saddle && cm > 0.0 {
        (m, cm)
    } else {
        (q, c)
    }
}

/// Whether the pair can pass from `start` to `goal` (the rule of the module docs, "Can the pair pass at all?"), as
/// the narrowest place of the widest way: measured exactly, `passable` the verdict. When no way is wide enough, the
/// widest of the places that closed them (or of the last way, certainly too narrow). None when nothing connects start
/// and goal at all. `coarse` (a guide's grid) is tried first: a way it shows wide enough, measured exactly, decides
/// at once; otherwise the [`CHECK_RESOLUTION`] grid decides (or `coarse` itself when that is as fine).
pub fn narrowest_way(
    world: &World,
    start: [f64; 2],
    goal: [f64; 2],
    coarse: Option<&GuideGrid>,
) -> Result<Option<Narrowest>, CoreError> {
    if let Some(gg) = coarse.filter(|gg| gg.grid.resolution > CHECK_RESOLUTION) {
        let judged = JudgedGrid::new(world, gg, start, goal)?;
        if let Some((b, cells)) = judged.widest(&gg.grid.free()) {
            if let Verdict::Wide(n) = judged.judge(b, &cells) {
                return Ok(Some(n));
            }
        }
    }
    let fine;
    let gg = match coarse {
        Some(gg) if gg.grid.resolution <= CHECK_RESOLUTION => gg,
        _ => {
            fine = GuideGrid::new(world, CHECK_RESOLUTION)?;
            &fine
        }
    };
    let judged = JudgedGrid::new(world, gg, start, goal)?;
    let mut free = gg.grid.free();
    let mut closed: Vec<Narrowest> = Vec::new();
    let widest = |places: &[Narrowest]| places.iter().copied().max_by(|a, b| a.width.total_cmp(&b.width));
    for _ in 0..MAX_WAYS {
        let Some((b, cells)) = judged.widest(&free) else {
            return Ok(widest(&closed)); // None when nothing was closed: nothing connects start and goal
        };
        let half = needed_width(world) / 2.0;
        if b + SQRT_2 * gg.grid.resolution < half {
            closed.push(Narrowest { passable: false, ..judged.narrowest_cell(&cells) });
            return Ok(widest(&closed));
        }
        match judged.judge(b, &cells) {
            Verdict::Wide(n) => return Ok(Some(n)),
            Verdict::Narrow(places) => {
                for n in &places {
                    judged.close(&mut free, n.point, n.clearance + 2.0 * gg.grid.resolution);
                }
                closed.extend(places);
            }
        }
    }
    // Undecided after so many ways: the planner decides.
    Ok(widest(&closed).map(|n| Narrowest { passable: true, ..n }))
}

/// A way's verdict: wide enough (its narrowest place, measured), or the places measured too narrow.
enum Verdict {
    Wide(Narrowest),
    Narrow(Vec<Narrowest>),
}

/// A grid prepared for the passage check: the distance map with the pair's own start and goal places counted as
/// wide (the cells within [`needed_width`] of either: the pair stands there already, threaded between two poles
/// or beside a wall, so they neither narrow a way nor are judged).
struct JudgedGrid<'a> {
    world: &'a World,
    gg: &'a GuideGrid,
    value: Vec<f64>,
    order: Vec<(u64, u32)>, // the grid's free cells by falling `value`, sorted once for every way asked for
    own: Vec<bool>,
    s: [usize; 2],
    g: [usize; 2],
}

impl<'a> JudgedGrid<'a> {
    fn new(world: &'a World, gg: &'a GuideGrid, start: [f64; 2], goal: [f64; 2]) -> Result<Self, CoreError> {
        let (s, g) = (gg.locate("start", start)?, gg.locate("goal", goal)?);
        let grid = &gg.grid;
        let reach = needed_width(world);
        let mut own = vec![false; grid.rows * grid.cols];
        for centre in [start, goal] {
            for i in cells_within(grid, centre, reach) {
                own[i] = true;
            }
        }
        let value: Vec<f64> = gg.distance.iter().zip(&own).map(|(&d, &o)| if o { f64::INFINITY } else { d }).collect();
        let order = falling_order(&grid.free(), &value);
        Ok(JudgedGrid { world, gg, value, order, own, s, g })
    }

    /// The widest way through `free`, a subset of the grid's free cells.
    fn widest(&self, free: &[bool]) -> Option<(f64, Vec<usize>)> {
        widest_way_in(free, &self.value, &self.order, self.gg.grid.rows, self.gg.grid.cols, self.s, self.g)
    }

    fn centre(&self, i: usize) -> [f64; 2] {
        self.gg.grid.cell_centre([i / self.gg.grid.cols, i % self.gg.grid.cols])
    }

    /// The way's cell of the smallest distance-map value (outside the pair's own places when it has any), measured.
    fn narrowest_cell(&self, cells: &[usize]) -> Narrowest {
        let d = &self.gg.distance;
        let judged = cells.iter().copied().filter(|&i| !self.own[i]);
        let at = judged.min_by(|a, b| d[*a].total_cmp(&d[*b])).unwrap_or(cells[0]);
        narrowest_place(self.world, self.centre(at), true)
    }

    /// Whether the pair passes the way `cells` of bottleneck `b`: certainly when `b` is at least the required
    /// clearance; otherwise each narrow place (a local minimum of the distance map along the way below the required
    /// clearance and within √2·res, two readings' error, of the bottleneck) is measured exactly, near duplicates
    /// dropped, and the way is wide enough when every one is wider than [`needed_width`].
    fn judge(&self, b: f64, cells: &[usize]) -> Verdict {
        let res = self.gg.grid.resolution;
        let required = required_clearance(self.world, res);
        if b >= required {
            return Verdict::Wide(self.narrowest_cell(cells));
        }
        let limit = required.min(b + SQRT_2 * res);
        let v = |k: usize| if self.own[cells[k]] { f64::INFINITY } else { self.gg.distance[cells[k]] };
        let mut places: Vec<Narrowest> = Vec::new();
        for k in 0..cells.len() {
            let here = v(k);
            let left = if k > 0 { v(k - 1) } else { f64::INFINITY };
            let right = if k + 1 < cells.len() { v(k + 1) } else { f64::INFINITY };
            if !(here < limit && here < left && here <= right) {
                continue; // not a narrow place (a flat minimum counts at its first cell)
            }
            let n = narrowest_place(self.world, self.centre(cells[k]), true);
            if places.iter().any(|p| (p.point[0] - n.point[0]).hypot(p.point[1] - n.point[1]) < res) {
                continue;
            }
            places.push(n);
            if places.len() >= MAX_PLACES {
                break;
            }
        }
        let narrow: Vec<Narrowest> = places
            .iter()
            .filter(|n| n.width <= n.needed_width) // as wide as the pair: it would touch both sides, a collision
            .map(|n| Narrowest { passable: false, ..*n })
            .collect();
        if !narrow.is_empty() {
            return Verdict::Narrow(narrow);
        }
        match places.into_iter().min_by(|a, b| a.width.total_cmp(&b.width)) {
            Some(n) => Verdict::Wide(n),
            None => Verdict::Wide(self.narrowest_cell(cells)),
        }
    }

    /// Closes the cells within `radius` of `point`: a way through there is no longer looked for.
    fn close(&self, free: &mut [bool], point: [f64; 2], radius: f64) {
        for i in cells_within(&self.gg.grid, point, radius) {
            if !self.own[i] {
                free[i] = false;
            }
        }
    }
}

/// The indices (row-major) of the grid's cells whose centres lie within `radius` of `point`; none when the point
/// is off the grid.
fn cells_within(grid: &OccupancyGrid, point: [f64; 2], radius: f64) -> Vec<usize> {
    let Some(cell) = grid.cell_of(point) else { return Vec::new() };
    let span = (radius / grid.resolution).ceil() as isize + 1;
    let rows =
        (cell[0] as isize - span).max(0) as usize..=((cell[0] as isize + span).max(0) as usize).min(grid.rows - 1);
    let cols =
        (cell[1] as isize - span).max(0) as usize..=((cell[1] as isize + span).max(0) as usize).min(grid.cols - 1);
    let mut out = Vec::new();
    for r in rows {
        for c in cols.clone() {
            let p = grid.cell_centre([r, c]);
            if (p[0] - point[0]).hypot(p[1] - point[1]) <= radius {
                out.push(r * grid.cols + c);
            }
        }
    }
    out
}

/// The bottleneck of the widest path from `s` to `g`: the largest `t` such that the cells with
/// `value ≥ t` (and free) connect them with the searches' moves (8-connected, a diagonal move needs both
/// side cells in the set too). `None` when `s` and `g` are not connected through free cells at all.
pub fn widest_bottleneck(
    free: &[bool],
    value: &[f64],
    rows: usize,
    cols: usize,
    s: [usize; 2],
    g: [usize; 2],
) -> Option<f64> {
    widest_way(free, value, rows, cols, s, g).map(|(b, _)| b)
}

/// [`widest_bottleneck`] and one widest path, as row-major cell indices from `s` to `g`.
///
/// The free cells join a union-find in order of falling value, each linked to its 4-neighbours already in; the
/// value at which `s` and `g` meet is the bottleneck (a diagonal move needs both side cells, which are 4-neighbours
/// of both its ends, so diagonals add no connection). Then a breadth-first search through the cells of at least
/// that value gives the path with fewest moves. O(N log N) for the sort, about 5x faster than a max-heap Dijkstra.
pub fn widest_way(
    free: &[bool],
    value: &[f64],
    rows: usize,
    cols: usize,
    s: [usize; 2],
    g: [usize; 2],
) -> Option<(f64, Vec<usize>)> {
    let at = |c: [usize; 2]| c[0] * cols + c[1];
    if !free[at(s)] || !free[at(g)] {
        return None;
    }
    widest_way_in(free, value, &falling_order(free, value), rows, cols, s, g)
}

/// The free cells in the order of falling `value`, as [`widest_way_in`] takes them: the values (distances) are
/// >= 0 or +inf, so their bits order like them; ties by cell index, so the order is one whatever the sort.
fn falling_order(free: &[bool], value: &[f64]) -> Vec<(u64, u32)> {
    let mut order: Vec<(u64, u32)> =
        (0..free.len()).filter(|&i| free[i]).map(|i| (value[i].max(0.0).to_bits(), i as u32)).collect();
    order.sort_unstable_by(|a, b| b.cmp(a));
    order
}

/// [`widest_way`] with the cells' [`falling_order`] made already, for a `free` set that only loses cells between
/// calls (the passage check closes the places it measured too narrow and asks again): cells of `order` no longer
/// free are skipped, so the result is the one of a fresh order.
fn widest_way_in(
    free: &[bool],
    value: &[f64],
    order: &[(u64, u32)],
    rows: usize,
    cols: usize,
    s: [usize; 2],
    g: [usize; 2],
) -> Option<(f64, Vec<usize>)> {
    let at = |c: [usize; 2]| c[0] * cols + c[1];
    let (start, goal) = (at(s), at(g));
    if !free[start] || !free[goal] {
        return None;
    }
    let mut parent: Vec<u32> = vec![u32::MAX; rows * cols]; // MAX: not in yet
    fn find(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            let up = parent[parent[i as usize] as usize];
            parent[i as usize] = up;
            i = up;
        }
        i
    }
    let mut bottleneck = None;
    for &(bits, i) in order {
        if !free[i as usize] {
            continue;
        }
        parent[i as usize] = i;
        let (r, c) = (i as usize / cols, i as usize % cols);
        let neighbours = [
            (r > 0).then(|| i - cols as u32),
            (r + 1 < rows).then(|| i + cols as u32),
            (c > 0).then(|| i - 1),
            (c + 1 < cols).then(|| i + 1),
        ];
        for n in neighbours.into_iter().flatten() {
            if parent[n as usize] != u32::MAX {
                let (a, b) = (find(&mut parent, i), find(&mut parent, n));
                if a != b {
                    parent[a as usize] = b;
                }
            }
        }
        if parent[start] != u32::MAX
            && parent[goal] != u32::MAX
            && find(&mut parent, start as u32) == find(&mut parent, goal as u32)
        {
            bottleneck = Some(f64::from_bits(bits));
            break;
        }
    }
    let b = bottleneck?;
    let inside = |i: usize| free[i] && value[i].max(0.0) >= b;
    let mut from = vec![usize::MAX; rows * cols];
    from[start] = start;
    let mut queue = std::collections::VecDeque::from([start]);
    while let Some(u) = queue.pop_front() {
        if u == goal {
            break;
        }
        let (r, c) = ((u / cols) as isize, (u % cols) as isize);
        let cell = |r: isize, c: isize| -> Option<usize> {
            (r >= 0 && c >= 0 && (r as usize) < rows && (c as usize) < cols)
                .then(|| r as usize * cols + c as usize)
                .filter(|&i| inside(i))
        };
        for (dr, dc) in super::search::MOVES {
            let Some(v) = cell(r + dr, c + dc) else { continue };
            if dr != 0 && dc != 0 && (cell(r + dr, c).is_none() || cell(r, c + dc).is_none()) {
                continue;
            }
            if from[v] == usize::MAX {
                from[v] = u;
                queue.push_back(v);
            }
        }
    }
    let mut cells = vec![goal];
    while *cells.last()? != start {
        cells.push(from[*cells.last()?]);
    }
    cells.reverse();
    Some((b.min(value[start]).min(value[goal]), cells))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::fixtures::FORMATION;
    use crate::world::{Obstacle, WorldSpec};

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Obstacle {
        Obstacle::Polygon(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    }

    /// A 40 × 20 room split by a wall at x 19..21 with a narrow gap (y 9..11) near the middle and a
    /// wide one (y 15.5..20) at the top.
    fn two_gaps() -> World {
        World::new(WorldSpec {
            border: vec![[0.0, 0.0], [40.0, 0.0], [40.0, 20.0], [0.0, 20.0]],
            obstacles: vec![rect(19.0, 0.0, 21.0, 9.0), rect(19.0, 11.0, 21.0, 15.5)],
            formation: FORMATION,
        })
        .unwrap()
    }

    fn run(w: &World, method: GuideMethod) -> GuidePath {
        guiding_path(w, [6.0, 10.0], [34.0, 10.0], &GuideOptions { method, resolution: 0.1 }).unwrap().path.unwrap()
    }

    #[test]
    fn astar_takes_the_short_gap_and_dijkstra_the_wide_one() {
        let w = two_gaps();
        let a = run(&w, GuideMethod::AStar);
        let d = run(&w, GuideMethod::Dijkstra);
        assert_eq!(a.points[0], [6.0, 10.0]);
        assert_eq!(*a.points.last().unwrap(), [34.0, 10.0]);
        assert_eq!(a.points.len(), a.cells.len());
        // Through the 2 m gap, nearly straight: at most the octile overhead of a straight line.
        assert!(a.length < 28.0 * 1.01, "{}", a.length);
        assert!(a.min_clearance >= required_clearance(&w, 0.1) - 1e-12);
        assert!(a.points.iter().any(|p| (19.0..21.0).contains(&p[0]) && (9.0..11.0).contains(&p[1])));
        // Dijkstra goes round through the 4.5 m gap, keeping more clearance.
        assert!(d.points.iter().any(|p| (19.0..21.0).contains(&p[0]) && p[1] > 15.5));
        assert!(d.min_clearance >= a.min_clearance, "{} < {}", d.min_clearance, a.min_clearance);
        assert!(d.length > a.length);
        // Every point of either path is really clear of obstacles by at least the pair's half width.
        for p in a.points.iter().chain(&d.points) {
            assert!(w.clearance(*p) >= 0.5, "{p:?}");
        }
    }

    /// A 20 × 10 room split at x 9..10 by a wall with one gap of `width` around y = 5.
    fn gap(width: f64) -> World {
        World::new(WorldSpec {
            border: vec![[0.0, 0.0], [20.0, 0.0], [20.0, 10.0], [0.0, 10.0]],
            obstacles: vec![rect(9.0, 0.0, 10.0, 5.0 - width / 2.0), rect(9.0, 5.0 + width / 2.0, 10.0, 10.0)],
            formation: FORMATION,
        })
        .unwrap()
    }

    #[test]
    fn gap_narrower_than_the_pair_gives_no_guide_and_says_where() {
        // 0.8 m: the pair needs 2 · uav_radius = 1 m even turned in line; the gap is the only way through.
        let w = gap(0.8);
        for method in [GuideMethod::AStar, GuideMethod::Dijkstra] {
            let found = guiding_path(&w, [3.0, 5.0], [17.0, 5.0], &GuideOptions { method, resolution: 0.1 }).unwrap();
            assert_eq!(found.path, None, "{method:?}");
            let n = found.narrowest.unwrap();
            assert!(!n.passable && n.needed_width == 1.0);
            assert!((9.0..=10.0).contains(&n.point[0]) && (n.point[1] - 5.0).abs() < 0.1, "{:?}", n.point);
            assert!((n.width - 0.8).abs() < 1e-3, "{}", n.width);
            assert!((n.point[1] - 5.0).abs() < 1e-3, "the middle of the gap: {:?}", n.point);
        }
    }

    #[test]
    fn gap_the_grid_cannot_certify_falls_back_to_the_widest_path() {
        // 1.1 m against the 1 m the pair needs: at 0.35 m the grid's required clearance (0.5 + 0.25) is not met,
        // but the fine check finds the gap wide enough, so the guide goes through it.
        let w = gap(1.1);
        let opts = GuideOptions { method: GuideMethod::AStar, resolution: 0.35 };
        let a = guiding_path(&w, [3.0, 5.0], [17.0, 5.0], &opts).unwrap();
        let path = a.path.unwrap();
        assert!(path.min_clearance < required_clearance(&w, 0.35));
        assert!(path.points.iter().any(|p| (9.0..10.0).contains(&p[0])));
        let d = guiding_path(&w, [3.0, 5.0], [17.0, 5.0], &GuideOptions { method: GuideMethod::Dijkstra, ..opts })
            .unwrap()
            .path
            .unwrap();
        assert!(d.min_clearance >= path.min_clearance);
        let n = narrowest_way(&w, [3.0, 5.0], [17.0, 5.0], None).unwrap().unwrap();
        assert!(n.passable && (n.width - 1.1).abs() < 1e-3, "{n:?}");
    }

    fn room(obstacles: Vec<Obstacle>) -> World {
        World::new(WorldSpec {
            border: vec![[0.0, 0.0], [20.0, 0.0], [20.0, 10.0], [0.0, 10.0]],
            obstacles,
            formation: FORMATION,
        })
        .unwrap()
    }

    /// A wall at x 9..9+thick with a door of `width` whose lower jamb is at `y0`.
    fn door(thick: f64, y0: f64, width: f64) -> Vec<Obstacle> {
        vec![rect(9.0, 0.0, 9.0 + thick, y0), rect(9.0, y0 + width, 9.0 + thick, 10.0)]
    }

    /// The rule at its boundary: doors a few millimetres either side of the 1 m the pair needs, in thick and in
    /// thin walls (where no grid cell lies inside the door and the jambs' chord decides), at offsets that put the
    /// grid's cells anywhere across the door: the verdict is the exact width against the needed one, the width the
    /// exact one to a micrometre, whether the guide's coarse grid is given or not.
    #[test]
    fn passage_verdict_is_the_exact_width_against_the_pairs() {
        for (k, width) in [0.95, 0.99, 0.997, 1.003, 1.01, 1.06].into_iter().enumerate() {
            for thick in [0.6, 0.3, 0.02] {
                let y0 = 4.0 + 0.013 * k as f64;
                let w = room(door(thick, y0, width));
                for coarse in [None, Some(GuideGrid::new(&w, 0.35).unwrap())] {
                    let n = narrowest_way(&w, [3.0, 5.0], [17.0, 5.0], coarse.as_ref()).unwrap().unwrap();
                    assert_eq!(n.passable, width >= 1.0, "{width} {thick} {n:?}");
                    assert!((n.width - width).abs() < 1e-9, "{width} {thick} {n:?}");
                    assert!((n.point[1] - (y0 + width / 2.0)).abs() < 1e-3, "{width} {thick} {n:?}");
                }
            }
        }
    }

    /// Two doors one after the other (the wider first): the narrow second one closes the way; side by side, the
    /// wide one opens it whatever the narrow one is; between two poles the gap is the segment between them.
    #[test]
    fn passage_judges_every_narrow_place_of_the_way() {
        let mut series = door(0.3, 2.0, 1.2);
        series.extend(vec![rect(14.0, 0.0, 14.3, 6.0), rect(14.0, 6.97, 14.3, 10.0)]);
        let n = narrowest_way(&room(series), [3.0, 5.0], [17.0, 5.0], None).unwrap().unwrap();
        assert!(!n.passable && (n.width - 0.97).abs() < 1e-5 && (14.0..=14.3).contains(&n.point[0]), "{n:?}");
        let parallel = vec![rect(9.0, 0.0, 9.3, 2.0), rect(9.0, 2.9, 9.3, 7.0), rect(9.0, 8.1, 9.3, 10.0)];
        let n = narrowest_way(&room(parallel), [3.0, 5.0], [17.0, 5.0], None).unwrap().unwrap();
        assert!(n.passable && (n.width - 1.1).abs() < 1e-5, "{n:?}");
        let poles = |gap: f64| {
            let mut wall = vec![rect(9.0, 0.0, 9.3, 3.0), rect(9.0, 7.0, 9.3, 10.0)];
            wall.push(Obstacle::Circle { center: [9.15, 5.0 - 0.5 - gap / 2.0], radius: 0.5 });
            wall.push(Obstacle::Circle { center: [9.15, 5.0 + 0.5 + gap / 2.0], radius: 0.5 });
            // poles that fill the wall's gap: 3..(4.5 - gap/2) and (5.5 + gap/2)..7 are closed by the circles and boxes
            wall.push(rect(8.9, 3.0, 9.4, 4.5 - gap / 2.0 - 0.2));
            wall.push(rect(8.9, 5.5 + gap / 2.0 + 0.2, 9.4, 7.0));
            room(wall)
        };
        for gap in [0.96, 1.04] {
            let n = narrowest_way(&poles(gap), [3.0, 5.0], [17.0, 5.0], None).unwrap().unwrap();
            assert_eq!(n.passable, gap >= 1.0, "{gap} {n:?}");
            assert!((n.width - gap).abs() < 1e-3, "{gap} {n:?}");
        }
    }

    /// A way that passes a room's inner corners and walls closely is not taken for a narrow one: the corner's two
    /// walls are no gap.
    #[test]
    fn passage_is_not_narrowed_by_corners_beside_the_way() {
        // An L-shaped room: the way turns round the inner corner, the door (1.02 m) is what decides.
        let mut obstacles = vec![rect(6.0, 4.0, 20.0, 10.0)];
        obstacles.extend(vec![rect(12.0, 0.0, 12.3, 1.5), rect(12.0, 2.52, 12.3, 4.0)]);
        let n = narrowest_way(&room(obstacles), [3.0, 6.0], [17.0, 2.0], None).unwrap().unwrap();
        assert!(n.passable && (n.width - 1.02).abs() < 1e-5, "{n:?}");
    }

    #[test]
    fn closed_wall_gives_no_path_and_bad_ends_are_errors() {
        let w = World::new(WorldSpec {
            border: vec![[0.0, 0.0], [20.0, 0.0], [20.0, 10.0], [0.0, 10.0]],
            obstacles: vec![rect(9.0, -1.0, 10.0, 11.0)],
            formation: FORMATION,
        })
        .unwrap();
        for method in [GuideMethod::AStar, GuideMethod::Dijkstra] {
            let opts = GuideOptions { method, resolution: 0.2 };
            assert_eq!(
                guiding_path(&w, [3.0, 5.0], [17.0, 5.0], &opts).unwrap(),
                GuideSearch { path: None, narrowest: None }
            );
            assert!(guiding_path(&w, [-3.0, 5.0], [17.0, 5.0], &opts).is_err());
            assert!(guiding_path(&w, [3.0, 5.0], [17.0, 5.0], &GuideOptions { method, resolution: 0.0 }).is_err());
        }
        assert!(GuideMethod::parse("rrt").is_err());
        assert_eq!(GuideMethod::parse("Dijkstra").unwrap(), GuideMethod::Dijkstra);
    }

    #[test]
    fn same_cell_start_and_goal() {
        let w = two_gaps();
        let p = guiding_path(&w, [6.03, 10.03], [6.04, 10.05], &GuideOptions::default()).unwrap().path.unwrap();
        assert_eq!(p.cells.len(), 1);
        assert_eq!(p.points, vec![[6.03, 10.03], [6.04, 10.05]]);
        assert!((p.length - 0.01f64.hypot(0.02)).abs() < 1e-12);
    }

    #[test]
    fn widest_bottleneck_small_cases() {
        // values: a high ridge row 0, a low row 1; diagonal moves need both sides.
        let free = vec![true; 6];
        let v = vec![5.0, 5.0, 5.0, 1.0, 1.0, 1.0];
        assert_eq!(widest_bottleneck(&free, &v, 2, 3, [0, 0], [0, 2]), Some(5.0));
        assert_eq!(widest_bottleneck(&free, &v, 2, 3, [0, 0], [1, 2]), Some(1.0));
        let blocked = vec![true, false, true, true, false, true];
        assert_eq!(widest_bottleneck(&blocked, &v, 2, 3, [0, 0], [0, 2]), None);
    }

    /// The union-find bottleneck against its definition (the largest threshold whose cells connect the ends, by a
    /// breadth-first search per distinct value) on seeded random grids, and its path: moves of the searches, every
    /// cell at least the bottleneck.
    #[test]
    fn widest_way_matches_its_definition_on_random_grids() {
        use rand::{RngExt, SeedableRng};
        let connected = |free: &[bool], v: &[f64], rows: usize, cols: usize, t: f64, s: usize, g: usize| {
            let inside = |r: isize, c: isize| {
                r >= 0 && c >= 0 && (r as usize) < rows && (c as usize) < cols && {
                    let i = r as usize * cols + c as usize;
                    free[i] && v[i] >= t
                }
            };
            let mut seen = vec![false; rows * cols];
            let mut stack = vec![s];
            seen[s] = inside((s / cols) as isize, (s % cols) as isize);
            if !seen[s] {
                return false;
            }
            while let Some(u) = stack.pop() {
                let (r, c) = ((u / cols) as isize, (u % cols) as isize);
                for (dr, dc) in crate::grid::search::MOVES {
                    let ok = inside(r + dr, c + dc) && (dr == 0 || dc == 0 || (inside(r + dr, c) && inside(r, c + dc)));
                    let w = ((r + dr) * cols as isize + c + dc) as usize;
                    if ok && !seen[w] {
                        seen[w] = true;
                        stack.push(w);
                    }
                }
            }
            seen[g]
        };
        for seed in 0..200u64 {
            let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
            let (rows, cols) = (rng.random_range(1..12usize), rng.random_range(1..12usize));
            let free: Vec<bool> = (0..rows * cols).map(|_| rng.random::<f64>() > 0.25).collect();
            let v: Vec<f64> = (0..rows * cols).map(|_| rng.random_range(0..6) as f64 * 0.5).collect();
            let (s, g) = (
                [rng.random_range(0..rows), rng.random_range(0..cols)],
                [rng.random_range(0..rows), rng.random_range(0..cols)],
            );
            let (si, gi) = (s[0] * cols + s[1], g[0] * cols + g[1]);
            let mut levels: Vec<f64> = v.clone();
            levels.sort_by(|a, b| b.total_cmp(a));
            levels.dedup();
            let expected = levels.into_iter().find(|&t| connected(&free, &v, rows, cols, t, si, gi));
            let found = widest_way(&free, &v, rows, cols, s, g);
            assert_eq!(found.as_ref().map(|w| w.0), expected, "seed {seed}");
            if let Some((b, cells)) = found {
                assert_eq!((cells[0], *cells.last().unwrap()), (si, gi), "seed {seed}");
                for w in cells.windows(2) {
                    let (dr, dc) = (
                        (w[1] / cols) as isize - (w[0] / cols) as isize,
                        (w[1] % cols) as isize - (w[0] % cols) as isize,
                    );
                    assert!(dr.abs() <= 1 && dc.abs() <= 1 && (dr, dc) != (0, 0), "seed {seed}");
                    if dr != 0 && dc != 0 {
                        let sides = [(w[0] as isize + dr * cols as isize) as usize, (w[0] as isize + dc) as usize];
                        assert!(sides.iter().all(|&i| free[i] && v[i] >= b), "seed {seed}: corner cut");
                    }
                }
                assert!(cells.iter().all(|&i| free[i] && v[i] >= b), "seed {seed}");
            }
        }
    }
}
