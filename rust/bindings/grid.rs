//! Python bindings of the grid layer (`dualcarry._core.grid_*`); `dualcarry/grid.py` is the public face.

use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::time::Instant;

use super::convert::{grid, grid_to_py, rows_to_py};
use super::params::PyPlanParams;
use super::world::PyWorld;
use crate::{
    distance_transform, guiding_path as core_guiding_path, narrowest_place as core_narrowest_place,
    narrowest_way as core_narrowest_way, parse_movingai_map, parse_movingai_scen, CoreError, DtMethod, GridPath,
    GuideGrid, GuideOptions, Narrowest,
};

fn cell(c: (i64, i64), name: &str) -> Result<[usize; 2], CoreError> {
    if c.0 < 0 || c.1 < 0 {
        return Err(CoreError::InvalidInput(format!("{name} cell {c:?} has a negative index")));
    }
    Ok([c.0 as usize, c.1 as usize])
}

type PyPath<'py> = Option<(Bound<'py, PyArray2<i64>>, f64)>;

/// Grid cells `[row, col]` as an (N, 2) int64 array.
fn cells_to_py<'py>(py: Python<'py>, cells: &[[usize; 2]]) -> PyResult<Bound<'py, PyArray2<i64>>> {
    rows_to_py(py, &cells.iter().map(|c| c.map(|v| v as i64)).collect::<Vec<_>>())
}

fn path_to_py(py: Python<'_>, p: Option<GridPath>) -> PyResult<PyPath<'_>> {
    p.map(|p| Ok((cells_to_py(py, &p.cells)?, p.length))).transpose()
}

/// Distance transform of an (H, W) bool array (True = obstacle), in cells.
#[pyfunction]
#[pyo3(signature = (occupied, method="exact"))]
fn grid_distance_transform<'py>(
    py: Python<'py>,
    occupied: PyReadonlyArray2<'py, bool>,
    method: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let method = DtMethod::from_name(method)?;
    let (occ, rows, cols) = grid(&occupied);
    let d = py.detach(|| distance_transform(&occ, rows, cols, method))?;
    grid_to_py(py, rows, cols, d)
}

/// Optimal 8-connected A* (octile heuristic, no corner cutting) on an (H, W) bool array (True = free).
#[pyfunction]
fn grid_astar<'py>(
    py: Python<'py>,
    free: PyReadonlyArray2<'py, bool>,
    start: (i64, i64),
    goal: (i64, i64),
) -> PyResult<PyPath<'py>> {
    let (s, g) = (cell(start, "start")?, cell(goal, "goal")?);
    let (f, rows, cols) = grid(&free);
    let p = py.detach(|| crate::grid_astar(&f, rows, cols, s, g))?;
    path_to_py(py, p)
}

/// Dijkstra on the same graph; with `weights` (H, W) a move u -> v costs length · (w(u) + w(v)) / 2.
#[pyfunction]
#[pyo3(signature = (free, start, goal, weights=None))]
fn grid_dijkstra<'py>(
    py: Python<'py>,
    free: PyReadonlyArray2<'py, bool>,
    start: (i64, i64),
    goal: (i64, i64),
    weights: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<PyPath<'py>> {
    let (s, g) = (cell(start, "start")?, cell(goal, "goal")?);
    let (f, rows, cols) = grid(&free);
    let w = match &weights {
        None => None,
        Some(w) => {
            let (w, wr, wc) = grid(w);
            if (wr, wc) != (rows, cols) {
                return Err(CoreError::Shape(format!("weights are {wr} × {wc}, the grid {rows} × {cols}")).into());
            }
            Some(w)
        }
    };
    let p = py.detach(|| crate::grid_dijkstra(&f, rows, cols, s, g, w.as_deref()))?;
    path_to_py(py, p)
}

type PyDistanceMap<'py> = (Bound<'py, PyArray2<bool>>, Bound<'py, PyArray2<f64>>, (f64, f64));

/// The world's conservative occupancy grid and its distance map in metres at `resolution`:
/// `(occupied (H, W) bool, distance (H, W) float, (x0, y0))`, `(x0, y0)` the lower-left corner of cell (0, 0).
#[pyfunction]
fn grid_world_distance_map<'py>(
    py: Python<'py>,
    world: &Bound<'py, PyWorld>,
    resolution: f64,
) -> PyResult<PyDistanceMap<'py>> {
    let w = world.get().inner.clone();
    let gg = py.detach(move || GuideGrid::new(&w, resolution))?;
    let (rows, cols, origin) = (gg.grid.rows, gg.grid.cols, gg.grid.origin);
    let occ = grid_to_py(py, rows, cols, gg.grid.occupied)?;
    Ok((occ, grid_to_py(py, rows, cols, gg.distance)?, (origin[0], origin[1])))
}

fn narrowest_dict<'py>(py: Python<'py>, n: &Narrowest) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("point", (n.point[0], n.point[1]))?;
    d.set_item("clearance", n.clearance)?;
    d.set_item("width", n.width)?;
    d.set_item("needed_width", n.needed_width)?;
    d.set_item("passable", n.passable)?;
    Ok(d)
}

/// The one guiding-path binding (`dualcarry.grid.guide_search`, which `plan` and `map show --guide` both call):
/// the object centre's guide from `start` to `goal` with `params.guide` and `params.guide_resolution`, timed as
/// Table 6.1's prepare time. A dict: `cells` (K, 2) and `points` (K', 2) (None without a guide), `length`,
/// `min_clearance`, `narrowest_point` (where the guide's clearance is smallest), `prepare_time` (s) and
/// `narrowest` (without a guide: the widest way's narrowest place, None when nothing connects start and goal).
#[pyfunction]
fn guiding_path<'py>(
    py: Python<'py>,
    world: &Bound<'py, PyWorld>,
    start: [f64; 2],
    goal: [f64; 2],
    params: PyRef<'py, PyPlanParams>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = GuideOptions { method: params.inner.guide, resolution: params.inner.guide_resolution };
    let w = world.get().inner.clone();
    let (found, seconds) = py.detach(move || {
        let clock = Instant::now();
        let found = core_guiding_path(&w, start, goal, &opts);
        (found, clock.elapsed().as_secs_f64())
    });
    let found = found?;
    let out = PyDict::new(py);
    out.set_item("prepare_time", seconds)?;
    out.set_item("narrowest", found.narrowest.as_ref().map(|n| narrowest_dict(py, n)).transpose()?)?;
    match found.path {
        None => {
            for key in ["cells", "points", "length", "min_clearance", "narrowest_point"] {
                out.set_item(key, py.None())?;
            }
        }
        Some(p) => {
            out.set_item("cells", cells_to_py(py, &p.cells)?)?;
            out.set_item("points", rows_to_py(py, &p.points)?)?;
            out.set_item("length", p.length)?;
            out.set_item("min_clearance", p.min_clearance)?;
            out.set_item("narrowest_point", (p.narrowest[0], p.narrowest[1]))?;
        }
    }
    Ok(out)
}

/// The way's narrowest place at `point` (a guide's `narrowest_point`): the middle of the free space across it
/// there, its width and the pair's (`grid::guide::narrowest_place`).
#[pyfunction]
fn narrowest_place<'py>(py: Python<'py>, world: &Bound<'py, PyWorld>, point: [f64; 2]) -> PyResult<Bound<'py, PyDict>> {
    let w = world.get().inner.clone();
    let n = py.detach(move || core_narrowest_place(&w, point, true));
    narrowest_dict(py, &n)
}

/// The narrowest place of the widest way from `start` to `goal` (`grid::guide::narrowest_way`, at its check
/// resolution), as `guiding_path`'s `narrowest`, or None when nothing connects them.
#[pyfunction]
fn narrowest_way<'py>(
    py: Python<'py>,
    world: &Bound<'py, PyWorld>,
    start: [f64; 2],
    goal: [f64; 2],
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let w = world.get().inner.clone();
    let found = py.detach(move || core_narrowest_way(&w, start, goal, None))?;
    found.as_ref().map(|n| narrowest_dict(py, n)).transpose()
}

/// The passable grid and the scenario rows.
type MovingAiArrays<'py> = (Bound<'py, PyArray2<bool>>, Bound<'py, PyArray2<f64>>);

/// The Moving AI benchmark files, parsed by the core's own reader: `(free (H, W) bool, scenarios (N, 5)
/// float of start row, start col, goal row, goal col, optimal length)`.
#[pyfunction]
fn grid_read_movingai<'py>(py: Python<'py>, map_text: &str, scen_text: &str) -> PyResult<MovingAiArrays<'py>> {
    let map = parse_movingai_map(map_text)?;
    let scenarios = parse_movingai_scen(scen_text)?;
    let table: Vec<[f64; 5]> = scenarios
        .iter()
        .map(|s| [s.start[0] as f64, s.start[1] as f64, s.goal[0] as f64, s.goal[1] as f64, s.optimal])
        .collect();
    Ok((grid_to_py(py, map.height, map.width, map.free)?, rows_to_py(py, &table)?))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(grid_read_movingai, m)?)?;
    m.add_function(wrap_pyfunction!(grid_world_distance_map, m)?)?;
    m.add_function(wrap_pyfunction!(guiding_path, m)?)?;
    m.add_function(wrap_pyfunction!(narrowest_way, m)?)?;
    m.add_function(wrap_pyfunction!(narrowest_place, m)?)?;
    m.add_function(wrap_pyfunction!(grid_distance_transform, m)?)?;
    m.add_function(wrap_pyfunction!(grid_astar, m)?)?;
    m.add_function(wrap_pyfunction!(grid_dijkstra, m)?)?;
    Ok(())
}
