//! `_core.time_optimal`: the time-optimal profile of `crate::trajectory` for a path given on grid points.

use numpy::{PyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use super::convert::rows;
use crate::{time_optimal as core_time_optimal, Limits, PathPoint};

/// `time_optimal(points, max_speed, max_acceleration)`: `points` is (N, 10) with columns `step, cap,
/// p1'x, p1'y, p2'x, p2'y, p1''x, p1''y, p2''x, p2''y` (derivatives with respect to the path parameter);
/// returns (N,) `ṡ²` at every point, at rest at both ends.
#[pyfunction]
fn time_optimal<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    max_speed: f64,
    max_acceleration: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let grid: Vec<PathPoint> = rows::<10>(&points, "points")?
        .into_iter()
        .map(|r| PathPoint {
            step: r[0],
            cap: r[1],
            tangent: [[r[2], r[3]], [r[4], r[5]]],
            curvature: [[r[6], r[7]], [r[8], r[9]]],
        })
        .collect();
    let limits = Limits { max_speed, max_acceleration };
    let x = py.detach(move || core_time_optimal(&grid, &limits))?;
    Ok(PyArray1::from_vec(py, x))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(time_optimal, m)?)
}
