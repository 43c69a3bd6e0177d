//! `_core.World`: the collision world behind `dualcarry.maps.Map`.

use std::sync::Arc;

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use super::convert::{bezier_motions, body_motions, grid, row_pairs, rows, rows_to_py};
use crate::{Config, Formation, GridSpec, Infeasibility, Margin, Obstacle, World, WorldSpec, Zone};

/// `World.grid_frame`: (rows, cols, resolution, (x, y, yaw)).
type GridFrameTuple = (usize, usize, f64, (f64, f64, f64));

/// `World.explain`'s answer: (kind, part, obstacle index, distance); for "occupied_cells" the index is the
/// rectangle's in `cell_rectangles`.
type Explanation = (&'static str, Option<&'static str>, Option<usize>, Option<f64>);

#[pyclass(name = "World", module = "dualcarry._core", frozen)]
pub struct PyWorld {
    pub inner: Arc<World>,
}

/// The obstacles in map order from the `(index, points)` polygons and `(index, centre, radius)` circles.
fn in_map_order(
    polygons: Vec<(usize, Vec<[f64; 2]>)>,
    circles: Vec<(usize, [f64; 2], f64)>,
) -> PyResult<Vec<Obstacle>> {
    let count = polygons.len() + circles.len();
    let mut slots: Vec<Option<Obstacle>> = vec![None; count];
    let placed = polygons
        .into_iter()
        .map(|(i, points)| (i, Obstacle::Polygon(points)))
        .chain(circles.into_iter().map(|(i, center, radius)| (i, Obstacle::Circle { center, radius })));
    for (index, obstacle) in placed {
        match slots.get_mut(index) {
            Some(slot @ None) => *slot = Some(obstacle),
            _ => return Err(PyValueError::new_err(format!("obstacle index {index} is repeated or out of range"))),
        }
    }
    Ok(slots.into_iter().map(|s| s.expect("every slot was filled")).collect())
}

fn formation_of(values: [f64; 5]) -> Formation {
    let [ideal_distance, min_distance, max_distance, uav_radius, object_width] = values;
    Formation { ideal_distance, min_distance, max_distance, uav_radius, object_width }
}

#[pymethods]
impl PyWorld {
    /// `World(border, polygons, circles, formation)`: `polygons` and `circles` carry each obstacle's index
    /// in map order, `(index, points)` and `(index, (cx, cy), radius)`; `formation` is
    /// `(ideal, min, max, uav_radius, object_width)`.
    #[new]
    fn new(
        py: Python<'_>,
        border: Vec<[f64; 2]>,
        polygons: Vec<(usize, Vec<[f64; 2]>)>,
        circles: Vec<(usize, [f64; 2], f64)>,
        formation: [f64; 5],
    ) -> PyResult<Self> {
        let spec =
            WorldSpec { border, obstacles: in_map_order(polygons, circles)?, formation: formation_of(formation) };
        let world = py.detach(move || World::new(spec))?;
        Ok(PyWorld { inner: Arc::new(world) })
    }

    /// `World.from_grid(blocked, resolution, origin, *, polygons, circles, formation)`: the world of an occupancy
    /// grid. `blocked` (H, W) bool, row 0 at the bottom (nav_msgs order), True = the pair may not touch the cell;
    /// `origin` `(x, y, yaw)` of cell (0, 0)'s lower-left corner; the other arguments as for `World(...)`.
    #[staticmethod]
    #[pyo3(signature = (blocked, resolution, origin, *, polygons, circles, formation))]
    fn from_grid(
        py: Python<'_>,
        blocked: PyReadonlyArray2<'_, bool>,
        resolution: f64,
        origin: [f64; 3],
        polygons: Vec<(usize, Vec<[f64; 2]>)>,
        circles: Vec<(usize, [f64; 2], f64)>,
        formation: [f64; 5],
    ) -> PyResult<Self> {
        let (cells, rows, cols) = grid(&blocked);
        let spec = GridSpec {
            rows,
            cols,
            resolution,
            origin,
            blocked: cells,
            obstacles: in_map_order(polygons, circles)?,
            formation: formation_of(formation),
        };
        let world = py.detach(move || World::from_grid(spec))?;
        Ok(PyWorld { inner: Arc::new(world) })
    }

    /// The rectangles the occupied cells of a grid world were merged into, `(R, 4)` int64 rows of
    /// `(row, col, rows, cols)` (row 0 at the bottom); empty for polygon maps.
    fn cell_rectangles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let rects: Vec<[i64; 4]> =
            self.inner.cell_rectangles().iter().map(|r| [r.row, r.col, r.rows, r.cols].map(|v| v as i64)).collect();
        rows_to_py(py, &rects)
    }

    /// `(rows, cols, resolution, (x, y, yaw))` of a grid world's grid, None for polygon maps.
    #[getter]
    fn grid_frame(&self) -> Option<GridFrameTuple> {
        self.inner.grid_frame().map(|g| (g.rows, g.cols, g.resolution, (g.origin[0], g.origin[1], g.yaw)))
    }

    /// `(xmin, ymin, xmax, ymax)` of the border.
    #[getter]
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let [a, b, c, d] = self.inner.bounds();
        (a, b, c, d)
    }

    fn obstacles_outside_border(&self) -> Vec<usize> {
        self.inner.obstacles_outside_border().to_vec()
    }

    fn piece_count(&self, index: usize) -> usize {
        self.inner.piece_count(index)
    }

    fn inside_obstacle(&self, index: usize, x: f64, y: f64) -> PyResult<bool> {
        if index >= self.inner.obstacle_count() {
            return Err(PyValueError::new_err(format!("no obstacle {index}")));
        }
        Ok(self.inner.inside_obstacle(index, [x, y]))
    }

    /// (N, 4) configurations -> (N,) bool.
    fn feasible<'py>(&self, py: Python<'py>, q: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let configs: Vec<Config> = rows(&q, "q")?;
        let world = Arc::clone(&self.inner);
        let out: Vec<bool> = py.detach(move || configs.iter().map(|c| world.config_feasible(c)).collect());
        Ok(PyArray1::from_vec(py, out))
    }

    /// (N, 4), (N, 4) -> (N,) bool: each straight motion a[i] -> b[i], checked continuously.
    fn motion_feasible<'py>(
        &self,
        py: Python<'py>,
        a: PyReadonlyArray2<'py, f64>,
        b: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let (starts, ends): (Vec<Config>, Vec<Config>) = row_pairs(&a, &b)?;
        let world = Arc::clone(&self.inner);
        let out: Vec<bool> =
            py.detach(move || starts.iter().zip(&ends).map(|(s, e)| world.motion_feasible(s, e)).collect());
        Ok(PyArray1::from_vec(py, out))
    }

    /// (N, 4) start, control and end configurations -> (N,) bool: each quadratic Bézier motion of the pair,
    /// checked continuously.
    fn bezier_motion_feasible<'py>(
        &self,
        py: Python<'py>,
        start: PyReadonlyArray2<'py, f64>,
        control: PyReadonlyArray2<'py, f64>,
        end: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let motions = bezier_motions(&start, &control, &end)?;
        let world = Arc::clone(&self.inner);
        let out: Vec<bool> = py.detach(move || motions.iter().map(|m| world.bezier_motion_feasible(m)).collect());
        Ok(PyArray1::from_vec(py, out))
    }

    /// (N, 4) start, control and end body coordinates `(cx, cy, θ, d)` -> (N,) bool: each motion of the pair
    /// along a quadratic Bézier in body coordinates (`world::body`), checked continuously.
    fn body_motion_feasible<'py>(
        &self,
        py: Python<'py>,
        start: PyReadonlyArray2<'py, f64>,
        control: PyReadonlyArray2<'py, f64>,
        end: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let motions = body_motions(&start, &control, &end)?;
        let world = Arc::clone(&self.inner);
        let out: Vec<bool> = py.detach(move || motions.iter().map(|m| world.body_motion_feasible(m)).collect());
        Ok(PyArray1::from_vec(py, out))
    }

    /// (N, 4) start, control and end configurations -> (N, 2): the smallest and largest UAV distance along each
    /// quadratic Bézier motion, exact.
    fn bezier_distance_range<'py>(
        &self,
        py: Python<'py>,
        start: PyReadonlyArray2<'py, f64>,
        control: PyReadonlyArray2<'py, f64>,
        end: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let motions = bezier_motions(&start, &control, &end)?;
        let ranges: Vec<[f64; 2]> = py.detach(move || {
            motions
                .iter()
                .map(|m| {
                    let (lo, hi) = m.distance_range();
                    [lo, hi]
                })
                .collect()
        });
        rows_to_py(py, &ranges)
    }

    /// (N, 4) configurations -> (N,) exact metres from the pair (discs and object) to the nearest obstacle or
    /// border edge, 0 where a part touches one.
    fn pair_distance<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let configs: Vec<Config> = rows(&q, "q")?;
        let world = Arc::clone(&self.inner);
        let out: Vec<f64> = py.detach(move || configs.iter().map(|c| world.pair_distance(c)).collect());
        Ok(PyArray1::from_vec(py, out))
    }

    /// The same world keeping a clearance margin (`world::margin`): `base` metres everywhere, less at the narrowed
    /// places `zones`, each `(x, y, radius, margin)`. A negative or non-finite value is a `CoreInputError`.
    #[pyo3(signature = (base, zones=Vec::new()))]
    fn with_margin(&self, base: f64, zones: Vec<(f64, f64, f64, f64)>) -> PyResult<Self> {
        let zones = zones.into_iter().map(|(x, y, radius, margin)| Zone { point: [x, y], radius, margin }).collect();
        Ok(PyWorld { inner: Arc::new(self.inner.with_margin(Margin { base, zones })?) })
    }

    /// The margin this world keeps: `(base, [(x, y, radius, margin), ...])`.
    #[getter]
    fn margin(&self) -> (f64, Vec<(f64, f64, f64, f64)>) {
        let m = self.inner.margin();
        (m.base, m.zones.iter().map(|z| (z.point[0], z.point[1], z.radius, z.margin)).collect())
    }

    /// (N, 4) configurations -> (N,) the margin the world asks for at each (metres).
    fn margin_at<'py>(&self, py: Python<'py>, q: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let configs: Vec<Config> = rows(&q, "q")?;
        let out: Vec<f64> = configs.iter().map(|c| self.inner.margin().at(c)).collect();
        Ok(PyArray1::from_vec(py, out))
    }

    /// (N, 2) points -> (N,) metres to the nearest obstacle or border edge.
    fn clearance<'py>(&self, py: Python<'py>, p: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let points: Vec<[f64; 2]> = rows(&p, "p")?;
        let world = Arc::clone(&self.inner);
        let out: Vec<f64> = py.detach(move || points.iter().map(|pt| world.clearance(*pt)).collect());
        Ok(PyArray1::from_vec(py, out))
    }

    /// How many cell centres `(xs[i], ys[j])` of a grid `resolution` apart, its first cell's lower-left corner at
    /// `origin`, have a positive clearance (`World::free_cells`; `Map.free_area`).
    fn free_cells(
        &self,
        py: Python<'_>,
        xs: PyReadonlyArray1<'_, f64>,
        ys: PyReadonlyArray1<'_, f64>,
        origin: [f64; 2],
        resolution: f64,
    ) -> PyResult<u64> {
        let (xs, ys) = (xs.as_slice()?.to_vec(), ys.as_slice()?.to_vec());
        let world = Arc::clone(&self.inner);
        Ok(py.detach(move || world.free_cells(&xs, &ys, origin, resolution)))
    }

    /// Why configuration `q` is infeasible, as `(kind, part, obstacle, distance)`, or None when it is
    /// feasible. `kind` is "too_close", "too_far", "outside_border" or "collision".
    fn explain(&self, q: [f64; 4]) -> Option<Explanation> {
        self.inner.explain(&q).map(|why| match why {
            Infeasibility::TooClose { distance } => ("too_close", None, None, Some(distance)),
            Infeasibility::TooFar { distance } => ("too_far", None, None, Some(distance)),
            Infeasibility::OutsideBorder { part } => ("outside_border", Some(part.name()), None, None),
            Infeasibility::Collision { part, obstacle } => ("collision", Some(part.name()), Some(obstacle), None),
            Infeasibility::OccupiedCells { part, rect } => ("occupied_cells", Some(part.name()), Some(rect), None),
        })
    }

    /// Times `config_feasible` over every row of `q`, or with `motions` `motion_feasible` over the row pairs
    /// (0→1, 2→3, ...), in Rust on one thread: returns (seconds, how many were feasible). For benches.
    fn bench_checks(&self, py: Python<'_>, q: PyReadonlyArray2<'_, f64>, motions: bool) -> PyResult<(f64, usize)> {
        let configs: Vec<Config> = rows(&q, "q")?;
        let world = Arc::clone(&self.inner);
        Ok(py.detach(move || {
            let started = std::time::Instant::now();
            let feasible = if motions {
                configs.chunks_exact(2).filter(|w| world.motion_feasible(&w[0], &w[1])).count()
            } else {
                configs.iter().filter(|c| world.config_feasible(c)).count()
            };
            (started.elapsed().as_secs_f64(), feasible)
        }))
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyWorld>()?;
    m.add("MAX_GRID_CELLS", crate::MAX_GRID_CELLS)?;
    m.add("CHORD_ALLOWANCE", crate::CHORD_ALLOWANCE)?;
    m.add_function(wrap_pyfunction!(polygon_self_intersection, m)?)
}

/// The first pair of edges `(i, j)` of a polygon that meet although they should not, or None.
#[pyfunction]
fn polygon_self_intersection(points: Vec<[f64; 2]>) -> Option<(usize, usize)> {
    crate::polygon_self_intersection(&points)
}
