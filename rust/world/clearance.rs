//! The clearance lattice: exact clearances sampled on a lattice, whose bounds settle most feasibility checks
//! far from obstacles (accept) or deep inside them (reject) without touching the BVH, and the lower bounds on
//! the pair's clearance that conservative advancement steps by.

use super::grid::{to_grid, GridFrame};
use super::spec::{length, uav_distance, Config};
use super::World;
use crate::error::CoreError;

/// Exact clearances sampled on a lattice. The clearance is 1-Lipschitz, so the value at the node nearest to
/// `p` bounds the clearance at `p` from both sides; the bounds settle most queries far from obstacles (accept)
/// or deep inside them (reject) without touching the BVH. Polygon maps sample a coarse lattice of the world's
/// exact clearance; grid maps take the grid's own cell corners (`World::from_grid`), turned with the grid.
#[derive(Clone)]
pub(super) struct ClearanceGrid {
    origin: [f64; 2],
    /// The lattice's rotation about `origin` (the grid's yaw; 0 for polygon maps).
    yaw: f64,
    spacing: f64,
    cols: usize,
    rows: usize,
    values: Vec<f64>,
}

impl ClearanceGrid {
    /// Lattice nodes over `bounds`, about `TARGET_NODES` of them, at least 0.25 m apart.
    const TARGET_NODES: f64 = 20_000.0;

    pub(super) fn new(bounds: [f64; 4], exact: impl Fn([f64; 2]) -> f64) -> Self {
        let (w, h) = (bounds[2] - bounds[0], bounds[3] - bounds[1]);
        let spacing = (w * h / Self::TARGET_NODES).sqrt().max(0.25);
        let cols = (w / spacing).ceil() as usize + 1;
        let rows = (h / spacing).ceil() as usize + 1;
        let origin = [bounds[0], bounds[1]];
        let values = (0..rows * cols)
            .map(|k| exact([origin[0] + (k % cols) as f64 * spacing, origin[1] + (k / cols) as f64 * spacing]))
            .collect();
        ClearanceGrid { origin, yaw: 0.0, spacing, cols, rows, values }
    }

    /// `(value at the nearest node, distance from p to that node)`; None outside the lattice.
    fn nearest(&self, p: [f64; 2]) -> Option<(f64, f64)> {
        let [u, v] = to_grid(self.origin, self.yaw, p);
        let fx = (u / self.spacing).round();
        let fy = (v / self.spacing).round();
        if !(fx >= 0.0 && fy >= 0.0 && (fx as usize) < self.cols && (fy as usize) < self.rows) {
            return None;
        }
        let (i, j) = (fx as usize, fy as usize);
        Some((self.values[j * self.cols + i], length(u - i as f64 * self.spacing, v - j as f64 * self.spacing)))
    }

    /// A lower bound on the clearance at `p` (0 when nothing is known).
    pub(super) fn lower_bound(&self, p: [f64; 2]) -> f64 {
        self.nearest(p).map_or(0.0, |(value, offset)| (value - offset).max(0.0))
    }

    /// An upper bound on the clearance at `p` (infinite when nothing is known).
    pub(super) fn upper_bound(&self, p: [f64; 2]) -> f64 {
        self.nearest(p).map_or(f64::INFINITY, |(value, offset)| value + offset)
    }
}

/// Slack that keeps the coarse bounds from deciding a case that rounding could tip either way.
pub(super) const BOUND_MARGIN: f64 = 1e-7;

impl World {
    /// The clearance lattice, built on first use for a polygon world (about `ClearanceGrid::TARGET_NODES` exact
    /// clearances); a grid world's is built with the world.
    pub(super) fn coarse(&self) -> &ClearanceGrid {
        self.coarse.get_or_init(|| ClearanceGrid::new(self.bounds, |p| self.clearance(p)))
    }

    /// A lower bound, from the lattice alone, on the distance from every part of the pair at `q` to the
    /// obstacles and the border: each UAV disc is its centre's bound less `uav_radius`; the object rectangle
    /// (length d, width w) lies within `ρ = √((s/2)² + (w/2)²)` of the points spaced `s ≤ w` along its axis, so
    /// it is at least their smallest bound less `ρ` away. Negative when the lattice cannot tell.
    pub(super) fn parts_lower_bound(&self, lattice: &ClearanceGrid, q: &Config) -> f64 {
        let f = &self.formation;
        let mut bound = (lattice.lower_bound([q[0], q[1]]).min(lattice.lower_bound([q[2], q[3]]))) - f.uav_radius;
        if bound <= 0.0 {
            return bound;
        }
        let d = uav_distance(q);
        let pieces = (d / f.object_width).ceil().max(1.0);
        let s = d / pieces;
        let rho = length(s / 2.0, f.object_width / 2.0);
        let n = pieces as usize;
        for k in 0..n {
            let t = (k as f64 + 0.5) / pieces;
            let c = [q[0] + (q[2] - q[0]) * t, q[1] + (q[3] - q[1]) * t];
            bound = bound.min(lattice.lower_bound(c) - rho);
            if bound <= 0.0 {
                return bound;
            }
        }
        bound
    }

    /// The clearance lattice of a grid world: the exact distance from each cell corner to the occupied cells
    /// (the nearest point of a cell square to a corner is itself a corner, so the exact distance transform of
    /// the corners that touch an occupied cell is exact), to the border, and to the extra obstacles (exact
    /// queries, only where the extras' bounding box is nearer than the rest). At most `MAX_LATTICE` nodes:
    /// larger grids take every k-th corner.
    pub(super) fn grid_lattice(&self, frame: &GridFrame) -> Result<ClearanceGrid, CoreError> {
        const MAX_LATTICE: usize = 4_000_000;
        let (rows, cols) = (frame.rows + 1, frame.cols + 1);
        let mut corners = vec![false; rows * cols];
        for r in 0..frame.rows {
            for c in 0..frame.cols {
                if frame.blocked[r * frame.cols + c] {
                    for (dr, dc) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                        corners[(r + dr) * cols + c + dc] = true;
                    }
                }
            }
        }
        // On a private one-thread pool: building a world must not start rayon's global pool, which a process
        // forked afterwards (the benchmark's workers) would inherit without its threads and deadlock on.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .map_err(|e| CoreError::InvalidInput(format!("cannot start the distance transform: {e}")))?;
        let cells = pool.install(|| crate::edt::exact_edt(&corners, rows, cols))?;
        let stride = ((rows * cols) as f64 / MAX_LATTICE as f64).sqrt().ceil().max(1.0) as usize;
        let (lrows, lcols) = ((rows - 1) / stride + 1, (cols - 1) / stride + 1);
        let res = frame.resolution;
        let extra_box = frame.extra_aabb();
        let mut values = Vec::with_capacity(lrows * lcols);
        for j in 0..lrows {
            for i in 0..lcols {
                let (r, c) = (j * stride, i * stride);
                let border = (r.min(c).min(frame.rows - r.min(frame.rows)).min(frame.cols - c.min(frame.cols))) as f64;
                let mut value = (cells[r * cols + c].min(border)) * res;
                if let Some((lo, hi)) = extra_box {
                    let p = frame.to_world(c as f64 * res, r as f64 * res);
                    let outside =
                        length((lo[0] - p[0]).max(p[0] - hi[0]).max(0.0), (lo[1] - p[1]).max(p[1] - hi[1]).max(0.0));
                    if outside < value {
                        value = value.min(frame.extra_distance(p));
                    }
                }
                values.push(value);
            }
        }
        Ok(ClearanceGrid {
            origin: frame.origin,
            yaw: frame.yaw,
            spacing: res * stride as f64,
            cols: lcols,
            rows: lrows,
            values,
        })
    }

    /// How far the pair at UAV distance `d` reaches from the object's centre.
    pub(super) fn reach(&self, d: f64) -> f64 {
        let f = &self.formation;
        (d / 2.0 + f.uav_radius).max(length(d / 2.0, f.object_width / 2.0))
    }

    /// A lower bound on the distance from any part of the pair at `q` to any obstacle or border edge: the
    /// coarse bound where it is informative, the exact distance otherwise.
    /// `above`: the margin the caller will subtract; the coarse bounds are taken only when they clear it by half
    /// a lattice spacing (with `above` 0, as without a margin).
    pub(super) fn pair_clearance(&self, q: &Config, above: f64) -> f64 {
        let centre = [(q[0] + q[2]) / 2.0, (q[1] + q[3]) / 2.0];
        let lattice = self.coarse();
        let coarse = lattice.lower_bound(centre) - self.reach(uav_distance(q));
        if coarse > above + 0.5 * lattice.spacing {
            return coarse;
        }
        let parts = self.parts_lower_bound(lattice, q);
        if parts > above + 0.5 * lattice.spacing {
            return parts;
        }
        self.pair_distance(q)
    }
}
