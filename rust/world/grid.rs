//! Worlds built from an occupancy grid (a map_server map): the occupied cells merged into few rectangles,
//! each one parry `Cuboid` in the world's one compound, so every check stays exact against the cells.
//!
//! Cells are row-major with row 0 at the bottom (the `nav_msgs/OccupancyGrid` order); cell `(r, c)` is the square
//! `[c·res, (c+1)·res] × [r·res, (r+1)·res]` of the grid's frame, whose origin is the lower-left corner of cell
//! (0, 0) placed at `origin` and turned by `yaw` (map_server's `origin: [x, y, yaw]`). The border is the grid's
//! extent; extra obstacles (the map file's `obstacles`) join the cells in the same compound.

use nalgebra::{Point2, Vector2};
use parry2d_f64::math::Isometry;
use parry2d_f64::query;
use parry2d_f64::shape::{Compound, Cuboid, SharedShape};

use super::spec::{check_formation, obstacle_pieces, Formation, Obstacle};
use super::World;
use crate::CoreError;

/// An occupancy grid as the world takes it.
#[derive(Debug, Clone, PartialEq)]
pub struct GridSpec {
    pub rows: usize,
    pub cols: usize,
    /// Cell side (metres).
    pub resolution: f64,
    /// `[x, y, yaw]`: the lower-left corner of cell (0, 0) and the grid's rotation (radians).
    pub origin: [f64; 3],
    /// Row-major, row 0 at the bottom; `true` = the pair may not touch the cell.
    pub blocked: Vec<bool>,
    /// Shapes added on top of the grid, in world coordinates.
    pub obstacles: Vec<Obstacle>,
    pub formation: Formation,
}

/// A rectangle of cells: rows `row..row + rows`, columns `col..col + cols`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellRect {
    pub row: usize,
    pub col: usize,
    pub rows: usize,
    pub cols: usize,
}

/// The grid a world was built from, kept for the grid layer (distance map and guide at the grid's resolution).
#[derive(Debug, Clone)]
pub struct GridFrame {
    pub rows: usize,
    pub cols: usize,
    pub resolution: f64,
    pub origin: [f64; 2],
    pub yaw: f64,
    pub blocked: Vec<bool>,
    pub rects: Vec<CellRect>,
    /// The extra obstacles alone, for rasterising them onto the grid (None without any).
    extra: Option<Compound>,
}

impl GridFrame {
    /// World coordinates of the grid-frame point `(u, v)` (metres along the grid's columns and rows).
    pub fn to_world(&self, u: f64, v: f64) -> [f64; 2] {
        to_world(self.origin, self.yaw, u, v)
    }

    /// Whether the square of cell `(row, col)`, shrunk by `slack` on every side, touches an extra obstacle.
    pub fn cell_touches_extra(&self, row: usize, col: usize, slack: f64) -> bool {
        let Some(extra) = &self.extra else { return false };
        let res = self.resolution;
        let centre = self.to_world((col as f64 + 0.5) * res, (row as f64 + 0.5) * res);
        let half = (res / 2.0 - slack).max(0.0);
        let cell = Cuboid::new(Vector2::new(half, half));
        let at = Isometry::new(Vector2::new(centre[0], centre[1]), self.yaw);
        query::intersection_test(&at, &cell, &Isometry::identity(), extra).unwrap_or(true)
    }

    /// The world-axis bounding box of the extra obstacles, None without any.
    pub fn extra_aabb(&self) -> Option<([f64; 2], [f64; 2])> {
        self.extra.as_ref().map(|c| {
            let b = c.local_aabb();
            ([b.mins.x, b.mins.y], [b.maxs.x, b.maxs.y])
        })
    }

    /// The exact distance from `p` to the extra obstacles (0 inside one; infinite without any).
    pub fn extra_distance(&self, p: [f64; 2]) -> f64 {
        use parry2d_f64::query::PointQuery;
        self.extra
            .as_ref()
            .map_or(f64::INFINITY, |c| c.distance_to_point(&Isometry::identity(), &Point2::new(p[0], p[1]), true))
    }

    /// Whether any extra obstacle was given.
    pub fn has_extra(&self) -> bool {
        self.extra.is_some()
    }
}

/// `origin + R(yaw)·(u, v)`; exactly `origin + (u, v)` when the grid is not turned.
pub fn to_world(origin: [f64; 2], yaw: f64, u: f64, v: f64) -> [f64; 2] {
    if yaw == 0.0 {
        return [origin[0] + u, origin[1] + v];
    }
    let (s, c) = yaw.sin_cos();
    [origin[0] + c * u - s * v, origin[1] + s * u + c * v]
}

/// The grid-frame coordinates `(u, v)` of world point `p` (the inverse of [`to_world`]).
pub fn to_grid(origin: [f64; 2], yaw: f64, p: [f64; 2]) -> [f64; 2] {
    let (dx, dy) = (p[0] - origin[0], p[1] - origin[1]);
    if yaw == 0.0 {
        return [dx, dy];
    }
    let (s, c) = yaw.sin_cos();
    [c * dx + s * dy, -s * dx + c * dy]
}

/// Covers the blocked cells exactly with disjoint rectangles: scanning row by row, each cell not yet covered
/// starts a rectangle that takes the longest run of uncovered blocked cells to its right, then grows upwards
/// while the next row holds the same run. Linear in the number of cells plus the rectangles' areas.
pub fn merge_cells(blocked: &[bool], rows: usize, cols: usize) -> Vec<CellRect> {
    let mut covered = vec![false; rows * cols];
    let mut rects = Vec::new();
    let free_to_take = |covered: &[bool], i: usize| blocked[i] && !covered[i];
    for row in 0..rows {
        let mut col = 0;
        while col < cols {
            if !free_to_take(&covered, row * cols + col) {
                col += 1;
                continue;
            }
            let mut width = 1;
            while col + width < cols && free_to_take(&covered, row * cols + col + width) {
                width += 1;
            }
            let mut height = 1;
            while row + height < rows && (col..col + width).all(|c| free_to_take(&covered, (row + height) * cols + c)) {
                height += 1;
            }
            for r in row..row + height {
                covered[r * cols + col..r * cols + col + width].fill(true);
            }
            rects.push(CellRect { row, col, rows: height, cols: width });
            col += width;
        }
    }
    rects
}

/// The largest occupancy grid (cells) the core takes or builds: `World::from_grid`, the rasteriser
/// (`grid::raster`) and the map_server image reader (`dualcarry/maps/occupancy.py`, as `_core.MAX_GRID_CELLS`).
pub const MAX_GRID_CELLS: usize = 25_000_000;

impl World {
    /// The world of an occupancy grid: the border is the grid's extent, the blocked cells (merged by
    /// [`merge_cells`]) and `spec.obstacles` are the obstacles.
    pub fn from_grid(spec: GridSpec) -> Result<World, CoreError> {
        check_formation(&spec.formation)?;
        let GridSpec { rows, cols, resolution, origin, blocked, obstacles, formation } = spec;
        if rows == 0 || cols == 0 || rows.saturating_mul(cols) > MAX_GRID_CELLS {
            return Err(CoreError::InvalidInput(format!(
                "an occupancy grid needs 1 to {MAX_GRID_CELLS} cells, got {rows} × {cols}"
            )));
        }
        if blocked.len() != rows * cols {
            return Err(CoreError::Shape(format!("{} cell values for a {rows} × {cols} grid", blocked.len())));
        }
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(CoreError::InvalidInput(format!("grid resolution must be positive, got {resolution}")));
        }
        if !origin.iter().all(|v| v.is_finite()) {
            return Err(CoreError::InvalidInput("grid origin has a non-finite value".into()));
        }
        let (xy, yaw) = ([origin[0], origin[1]], origin[2]);
        let (w, h) = (cols as f64 * resolution, rows as f64 * resolution);
        let border: Vec<Point2<f64>> =
            [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)].iter().map(|&(u, v)| to_world(xy, yaw, u, v).into()).collect();

        let rects = merge_cells(&blocked, rows, cols);
        let cells = rects
            .iter()
            .map(|r| {
                let (hw, hh) = (r.cols as f64 * resolution / 2.0, r.rows as f64 * resolution / 2.0);
                let centre = to_world(xy, yaw, r.col as f64 * resolution + hw, r.row as f64 * resolution + hh);
                (Isometry::new(Vector2::new(centre[0], centre[1]), yaw), SharedShape::cuboid(hw, hh))
            })
            .collect();
        let pieces = obstacle_pieces(&obstacles)?;
        let extra_shapes: Vec<(Isometry<f64>, SharedShape)> = pieces.iter().flatten().cloned().collect();
        let extra = (!extra_shapes.is_empty()).then(|| Compound::new(extra_shapes));
        let frame = GridFrame { rows, cols, resolution, origin: xy, yaw, blocked, rects, extra };
        World::assemble(formation, border, cells, pieces, Some(frame))
    }

    /// The occupancy grid this world was built from, `None` for polygon maps.
    pub fn grid_frame(&self) -> Option<&GridFrame> {
        self.grid.as_ref()
    }

    /// The rectangles the blocked cells were merged into (empty for polygon maps).
    pub fn cell_rectangles(&self) -> &[CellRect] {
        self.grid.as_ref().map_or(&[], |g| g.rects.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Config, Infeasibility, Part};
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64Mcg;

    const FORMATION: Formation =
        Formation { ideal_distance: 2.0, min_distance: 1.6, max_distance: 2.4, uav_radius: 0.3, object_width: 0.2 };

    fn random_grid(rng: &mut Pcg64Mcg, rows: usize, cols: usize, share: f64) -> Vec<bool> {
        // Blobs rather than noise, so the merge has real rectangles to find.
        let mut g = vec![false; rows * cols];
        for _ in 0..(rows * cols) as f64 as usize / 40 {
            let (r, c) = (rng.random_range(0..rows), rng.random_range(0..cols));
            let (h, w) = (rng.random_range(1..6), rng.random_range(1..6));
            if rng.random_range(0.0..1.0) < share {
                for rr in r..(r + h).min(rows) {
                    for cc in c..(c + w).min(cols) {
                        g[rr * cols + cc] = true;
                    }
                }
            }
        }
        g
    }

    #[test]
    fn rectangles_cover_the_blocked_cells_exactly_once() {
        let mut rng = Pcg64Mcg::seed_from_u64(5);
        for case in 0..200 {
            let (rows, cols) = (rng.random_range(1..40), rng.random_range(1..40));
            let g = random_grid(&mut rng, rows, cols, 0.5 + (case % 3) as f64 * 0.2);
            let rects = merge_cells(&g, rows, cols);
            let mut count = vec![0u8; rows * cols];
            for r in &rects {
                for rr in r.row..r.row + r.rows {
                    for cc in r.col..r.col + r.cols {
                        count[rr * cols + cc] += 1;
                    }
                }
            }
            for i in 0..rows * cols {
                assert_eq!(count[i], g[i] as u8, "case {case} cell {i}");
            }
        }
        assert!(merge_cells(&[true; 12], 3, 4) == vec![CellRect { row: 0, col: 0, rows: 3, cols: 4 }]);
    }

    fn grid_world(g: &[bool], rows: usize, cols: usize, origin: [f64; 3]) -> World {
        World::from_grid(GridSpec {
            rows,
            cols,
            resolution: 0.1,
            origin,
            blocked: g.to_vec(),
            obstacles: vec![],
            formation: FORMATION,
        })
        .unwrap()
    }

    /// Distance from `p` (grid frame) to the nearest blocked cell square, brute force.
    fn distance_to_cells(g: &[bool], rows: usize, cols: usize, res: f64, p: [f64; 2]) -> f64 {
        let mut best = f64::INFINITY;
        for r in 0..rows {
            for c in 0..cols {
                if g[r * cols + c] {
                    let dx = (c as f64 * res - p[0]).max(p[0] - (c + 1) as f64 * res).max(0.0);
                    let dy = (r as f64 * res - p[1]).max(p[1] - (r + 1) as f64 * res).max(0.0);
                    best = best.min(dx.hypot(dy));
                }
            }
        }
        best
    }

    #[test]
    fn uav_discs_agree_with_the_cells_in_a_turned_grid() {
        let mut rng = Pcg64Mcg::seed_from_u64(9);
        let (rows, cols) = (60, 80);
        let g = random_grid(&mut rng, rows, cols, 0.6);
        for origin in [[0.0, 0.0, 0.0], [-3.0, 2.5, 0.7], [10.0, -4.0, -2.9]] {
            let w = grid_world(&g, rows, cols, origin);
            let frame = w.grid_frame().unwrap();
            let mut checked = 0;
            while checked < 3000 {
                // A pair well inside the grid, so only the cells decide.
                let u = rng.random_range(1.4..6.6);
                let v = rng.random_range(1.4..4.6);
                let a = rng.random_range(0.0..std::f64::consts::TAU);
                let (du, dv) = (a.cos(), a.sin());
                let p1 = [u - du, v - dv];
                let p2 = [u + du, v + dv];
                let mut nearest = f64::INFINITY;
                for p in [p1, p2] {
                    nearest = nearest.min(distance_to_cells(&g, rows, cols, 0.1, p));
                }
                if (nearest - 0.3).abs() < 1e-6 {
                    continue; // too close to call either way
                }
                let q1 = frame.to_world(p1[0], p1[1]);
                let q2 = frame.to_world(p2[0], p2[1]);
                let q = [q1[0], q1[1], q2[0], q2[1]];
                let why = w.explain(&q);
                let uav_hit = matches!(why, Some(Infeasibility::OccupiedCells { part: Part::Uav1 | Part::Uav2, .. }));
                if nearest < 0.3 {
                    assert!(!w.config_feasible(&q), "{origin:?} {q:?} disc within {nearest} of a cell");
                    assert!(uav_hit, "{origin:?} {q:?}: {why:?}");
                } else {
                    assert!(!uav_hit, "{origin:?} {q:?}: discs {nearest} from the cells, yet {why:?}");
                    assert_eq!(w.config_feasible(&q), why.is_none());
                }
                checked += 1;
            }
        }
    }

    #[test]
    fn the_corner_lattice_never_changes_a_verdict_and_motions_stay_safe() {
        // `explain` tests every part against every piece exactly, without the lattice.
        let mut rng = Pcg64Mcg::seed_from_u64(12);
        let (rows, cols) = (60, 80);
        let g = random_grid(&mut rng, rows, cols, 0.5);
        let w = grid_world(&g, rows, cols, [2.0, -1.0, 0.3]);
        let frame = w.grid_frame().unwrap();
        let random_config = |rng: &mut Pcg64Mcg| {
            let (u, v, a) = (
                rng.random_range(-0.5..8.5),
                rng.random_range(-0.5..6.5),
                rng.random_range(0.0..std::f64::consts::TAU),
            );
            let d = rng.random_range(1.5..2.5) / 2.0;
            let p1 = frame.to_world(u - d * a.cos(), v - d * a.sin());
            let p2 = frame.to_world(u + d * a.cos(), v + d * a.sin());
            [p1[0], p1[1], p2[0], p2[1]]
        };
        let mut feasible = 0;
        for _ in 0..40_000 {
            let q = random_config(&mut rng);
            let exact = w.explain(&q).is_none();
            assert_eq!(w.config_feasible(&q), exact, "{q:?}");
            feasible += exact as usize;
        }
        assert!(feasible > 800, "{feasible}");
        // A motion called feasible passes no infeasible configuration (checked on 201 samples).
        let mut checked = 0;
        while checked < 1_500 {
            let a = random_config(&mut rng);
            if !w.config_feasible(&a) {
                continue;
            }
            let b: Config = std::array::from_fn(|i| a[i] + rng.random_range(-0.4..0.4));
            if w.motion_feasible(&a, &b) {
                for k in 0..=200 {
                    assert!(w.explain(&crate::world::lerp(&a, &b, k as f64 / 200.0)).is_none(), "{a:?} -> {b:?}");
                }
            }
            checked += 1;
        }
    }

    #[test]
    fn border_is_the_grid_extent_and_bad_grids_are_errors() {
        let w = grid_world(&[false; 200], 10, 20, [1.0, 2.0, 0.0]);
        assert_eq!(w.bounds(), [1.0, 2.0, 3.0, 3.0]);
        assert!(w.inside_border([2.0, 2.5]) && !w.inside_border([0.9, 2.5]));
        assert!(w.cell_rectangles().is_empty());
        let spec = |rows, cols, blocked: Vec<bool>, resolution| GridSpec {
            rows,
            cols,
            resolution,
            origin: [0.0; 3],
            blocked,
            obstacles: vec![],
            formation: FORMATION,
        };
        assert!(World::from_grid(spec(0, 5, vec![], 0.1)).is_err());
        assert!(World::from_grid(spec(2, 2, vec![false; 3], 0.1)).is_err());
        assert!(World::from_grid(spec(2, 2, vec![false; 4], -0.1)).is_err());
        assert!(World::from_grid(spec(2, 2, vec![false; 4], f64::NAN)).is_err());
    }
}
