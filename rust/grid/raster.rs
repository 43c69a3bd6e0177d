//! Rasterisation of a collision world into a conservative occupancy grid.
//!
//! The grid covers the border's bounding box and one ring of cells around it (all outside the border,
//! so occupied: the distance map then measures the distance to the border too). `origin` is the
//! lower-left corner of cell (0, 0); row `r`, column `c` is the square `[x0 + c·res, x0 + (c+1)·res] × [y0 + r·res, y0 + (r+1)·res]` (rows grow with y). A cell
//! is occupied when an obstacle touches it or it is not wholly inside the border, so every free cell is
//! free in the world. Touching means overlapping by more than 1 nm: each cell is tested shrunk by
//! [`EDGE_SLACK`] on every side, so an obstacle edge lying exactly on a grid line does not also mark the
//! free cells beside it.

use crate::world::grid::{to_grid, to_world};
use crate::world::{GridFrame, World, MAX_GRID_CELLS};
use crate::CoreError;

/// Default grid resolution for guiding paths and distance maps (metres).
pub const DEFAULT_RESOLUTION: f64 = 0.1;
/// How much each cell is shrunk before it is tested against the world (metres).
pub const EDGE_SLACK: f64 = 1e-9;

/// A conservative occupancy grid of a world.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    /// Cell side (metres).
    pub resolution: f64,
    /// World coordinates of the lower-left corner of cell (0, 0).
    pub origin: [f64; 2],
    /// Rotation of the grid about `origin` (radians): 0 for rasterised polygon maps, the occupancy grid's
    /// yaw for grid maps. Cell `(r, c)` is the square at `origin + R(yaw)·(c·res, r·res)`.
    pub yaw: f64,
    pub rows: usize,
    pub cols: usize,
    /// Row-major, `true` = occupied.
    pub occupied: Vec<bool>,
}

impl OccupancyGrid {
    /// Rasterises `world` at `resolution` metres. Whole blocks of cells are tested at once and split
    /// only where they touch something, so the cost grows with the length of the obstacle and border
    /// outlines rather than with the area.
    pub fn from_world(world: &World, resolution: f64) -> Result<OccupancyGrid, CoreError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(CoreError::InvalidInput(format!(
                "grid resolution must be a positive number of metres, got {resolution}"
            )));
        }
        if let Some(frame) = world.grid_frame() {
            return Ok(OccupancyGrid::from_grid_frame(frame));
        }
        let [xmin, ymin, xmax, ymax] = world.bounds();
        let cols = ((xmax - xmin) / resolution - 1e-9).ceil().max(1.0) + 2.0;
        let rows = ((ymax - ymin) / resolution - 1e-9).ceil().max(1.0) + 2.0;
        let cells = rows * cols; // finite: the bounds and the resolution are
        if cells.is_nan() || cells > MAX_GRID_CELLS as f64 {
            return Err(CoreError::InvalidInput(format!(
                "a {resolution} m grid of this map would have {rows} × {cols} cells, more than {MAX_GRID_CELLS}; use a coarser resolution"
            )));
        }
        let (rows, cols) = (rows as usize, cols as usize);
        let mut grid = OccupancyGrid {
            resolution,
            origin: [xmin - resolution, ymin - resolution],
            yaw: 0.0,
            rows,
            cols,
            occupied: vec![false; rows * cols],
        };
        grid.fill(world, 0, rows, 0, cols);
        Ok(grid)
    }

    /// A grid map's own grid, at its own resolution: its blocked cells, the cells an extra obstacle touches
    /// (each cell tested shrunk by [`EDGE_SLACK`]), and one ring of occupied cells around it (outside the
    /// border), as for rasterised maps.
    fn from_grid_frame(frame: &GridFrame) -> OccupancyGrid {
        let (rows, cols) = (frame.rows + 2, frame.cols + 2);
        let res = frame.resolution;
        let mut occupied = vec![true; rows * cols];
        for r in 0..frame.rows {
            for c in 0..frame.cols {
                let blocked = frame.blocked[r * frame.cols + c]
                    || (frame.has_extra() && frame.cell_touches_extra(r, c, EDGE_SLACK));
                occupied[(r + 1) * cols + c + 1] = blocked;
            }
        }
        OccupancyGrid { resolution: res, origin: frame.to_world(-res, -res), yaw: frame.yaw, rows, cols, occupied }
    }

    /// Marks the blocked cells of the block rows r0..r1 × cols c0..c1.
    fn fill(&mut self, world: &World, r0: usize, r1: usize, c0: usize, c1: usize) {
        let (lo, hi) = self.block_box(r0, r1, c0, c1);
        if !world.box_blocked(lo, hi) {
            return;
        }
        if r1 - r0 == 1 && c1 - c0 == 1 {
            self.occupied[r0 * self.cols + c0] = true;
            return;
        }
        let rm = (r0 + r1).div_ceil(2);
        let cm = (c0 + c1).div_ceil(2);
        for (a, b) in [(r0, rm), (rm, r1)] {
            for (c, d) in [(c0, cm), (cm, c1)] {
                if a < b && c < d {
                    self.fill(world, a, b, c, d);
                }
            }
        }
    }

    fn block_box(&self, r0: usize, r1: usize, c0: usize, c1: usize) -> ([f64; 2], [f64; 2]) {
        let res = self.resolution;
        let [x0, y0] = self.origin;
        (
            [x0 + c0 as f64 * res + EDGE_SLACK, y0 + r0 as f64 * res + EDGE_SLACK],
            [x0 + c1 as f64 * res - EDGE_SLACK, y0 + r1 as f64 * res - EDGE_SLACK],
        )
    }

    /// World coordinates of the centre of cell `[row, col]`.
    pub fn cell_centre(&self, cell: [usize; 2]) -> [f64; 2] {
        to_world(
            self.origin,
            self.yaw,
            (cell[1] as f64 + 0.5) * self.resolution,
            (cell[0] as f64 + 0.5) * self.resolution,
        )
    }

    /// The cell `[row, col]` containing point `p`, or `None` outside the grid.
    pub fn cell_of(&self, p: [f64; 2]) -> Option<[usize; 2]> {
        let [u, v] = to_grid(self.origin, self.yaw, p);
        let c = (u / self.resolution).floor();
        let r = (v / self.resolution).floor();
        if !(r >= 0.0 && c >= 0.0 && r < self.rows as f64 && c < self.cols as f64) {
            return None;
        }
        Some([r as usize, c as usize])
    }

    /// The free cells (`true` = passable), the form the searches take.
    pub fn free(&self) -> Vec<bool> {
        self.occupied.iter().map(|&o| !o).collect()
    }

    /// Distance from every cell centre to the nearest occupied cell centre, in metres (exact EDT).
    /// It is within `resolution / √2` of the true clearance of the cell centre.
    pub fn distance_map(&self) -> Result<Vec<f64>, CoreError> {
        let mut d = crate::edt::exact_edt(&self.occupied, self.rows, self.cols)?;
        for v in &mut d {
            *v *= self.resolution;
        }
        Ok(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::fixtures::FORMATION;
    use crate::world::{Obstacle, WorldSpec};
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64Mcg;

    fn world() -> World {
        World::new(WorldSpec {
            border: vec![[0.0, 0.0], [12.0, 0.0], [12.0, 8.0], [0.0, 8.0]],
            obstacles: vec![
                Obstacle::Polygon(vec![[5.0, 0.0], [6.0, 0.0], [6.0, 3.5], [5.0, 3.5]]),
                Obstacle::Polygon(vec![[2.0, 5.0], [4.0, 6.2], [2.3, 7.1]]),
                Obstacle::Circle { center: [9.0, 5.0], radius: 0.37 },
            ],
            formation: FORMATION,
        })
        .unwrap()
    }

    #[test]
    fn raster_is_conservative_and_tight() {
        let w = world();
        let g = OccupancyGrid::from_world(&w, 0.1).unwrap();
        assert_eq!((g.rows, g.cols), (82, 122));
        // Every cell agrees with a direct box test (the block subdivision loses nothing).
        for r in 0..g.rows {
            for c in 0..g.cols {
                let (lo, hi) = g.block_box(r, r + 1, c, c + 1);
                assert_eq!(g.occupied[r * g.cols + c], w.box_blocked(lo, hi), "cell {r},{c}");
            }
        }
        // Free cells have no obstacle point inside: random points in free cells are clear.
        let mut rng = Pcg64Mcg::seed_from_u64(2);
        for _ in 0..20000 {
            let r = rng.random_range(0..g.rows);
            let c = rng.random_range(0..g.cols);
            let p = [
                g.origin[0] + (c as f64 + rng.random_range(0.0..1.0)) * 0.1,
                g.origin[1] + (r as f64 + rng.random_range(0.0..1.0)) * 0.1,
            ];
            if !g.occupied[r * g.cols + c] {
                assert!(w.clearance(p) > 0.0, "free cell {r},{c} holds blocked point {p:?}");
            }
        }
        // The ring around the border is occupied; the wall's edges on grid lines do not spread.
        assert!(g.occupied[..g.cols].iter().all(|&o| o));
        let wall_free_beside = g.cell_of([6.05, 1.0]).unwrap();
        assert!(!g.occupied[wall_free_beside[0] * g.cols + wall_free_beside[1]]);
        let wall = g.cell_of([5.95, 1.0]).unwrap();
        assert!(g.occupied[wall[0] * g.cols + wall[1]]);
    }

    #[test]
    fn distance_map_is_within_its_bound_of_the_true_clearance() {
        let w = world();
        let g = OccupancyGrid::from_world(&w, 0.1).unwrap();
        let d = g.distance_map().unwrap();
        let bound = 0.1 / std::f64::consts::SQRT_2 + 1e-9;
        for r in 0..g.rows {
            for c in 0..g.cols {
                if g.occupied[r * g.cols + c] {
                    continue;
                }
                let truth = w.clearance(g.cell_centre([r, c]));
                let est = d[r * g.cols + c];
                assert!((truth - est).abs() <= bound, "cell {r},{c}: clearance {truth}, distance map {est}");
            }
        }
    }

    #[test]
    fn bad_resolutions_are_errors() {
        let w = world();
        for res in [0.0, -0.1, f64::NAN, f64::INFINITY, 1e-5] {
            assert!(OccupancyGrid::from_world(&w, res).is_err(), "{res}");
        }
        let g = OccupancyGrid::from_world(&w, 0.5).unwrap();
        assert_eq!(g.cell_of([-1.0, 2.0]), None);
        assert_eq!(g.cell_of([0.01, 0.01]), Some([1, 1]));
        assert_eq!(g.cell_centre([1, 1]), [0.25, 0.25]);
    }
}
