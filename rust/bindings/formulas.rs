//! The core's rules for Python, vectorized: the configuration cost (`distance_cost`), a path's formation figures
//! (`path_statistics`) and the cost integrated along straight motions (`segment_integrated_costs`), the exact
//! UAV-distance range of a straight motion (`segment_distance_range`), polygon area (`polygon_area`) and the
//! pair's body coordinates (`body_configs`, `path_bodies`, `body_curve`, `body_distance_range`; `world::body`),
//! so that no formula is written in Python again.

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayDyn, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
    PyReadonlyArrayDyn, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use super::convert::{body_motions, row_pairs, rows, rows_to_py};
use super::params::PyCostKind;
use crate::{
    bodies_of_path, config_of, distance_cost as cost, path_statistics as statistics, segment_integrated_cost,
    segment_min_distance, uav_distance, Body, Config, CostKind,
};

/// The cost kind a Python caller named (a `CostKind` or its name); eq. 6.1 when it named none.
fn cost_kind(kind: Option<&Bound<'_, PyAny>>) -> PyResult<CostKind> {
    let Some(kind) = kind else { return Ok(CostKind::Thesis) };
    if let Ok(k) = kind.cast::<PyCostKind>() {
        return Ok(k.get().0);
    }
    match kind.cast::<PyString>() {
        Ok(name) => Ok(CostKind::parse(&name.to_cow()?)?),
        Err(_) => Err(PyTypeError::new_err("kind must be a CostKind or its name")),
    }
}

/// The configuration cost of UAV distances `d` (any shape) for the ideal distance `ideal_distance`
/// (`planning::distance_cost`; `kind` "thesis", the default: equation 6.1, ((d − l)·10)⁴; "asymmetric": that for
/// d ≥ l, ((d − l)·5)⁴ for d < l). Same shape as `d`.
#[pyfunction]
#[pyo3(signature = (d, ideal_distance, kind=None))]
fn distance_cost<'py>(
    py: Python<'py>,
    d: PyReadonlyArrayDyn<'py, f64>,
    ideal_distance: f64,
    kind: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let kind = cost_kind(kind)?;
    let shape = d.shape().to_vec();
    let values: Vec<f64> = d.as_array().iter().copied().collect();
    let out: Vec<f64> = py.detach(move || values.iter().map(|&x| cost(x, ideal_distance, kind)).collect());
    let out = ArrayD::from_shape_vec(IxDyn(&shape), out).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(out.into_pyarray(py))
}

/// The formation figures of `path` ((K, 4), K ≥ 1, start to goal) under cost `kind` (default thesis):
/// `planning::path_statistics` as a dict of `path_cost`, `max_deviation`, `mean_deviation`, `length`,
/// `integrated_cost`, `cost_per_metre`.
#[pyfunction]
#[pyo3(signature = (path, ideal_distance, kind=None))]
fn path_statistics<'py>(
    py: Python<'py>,
    path: PyReadonlyArray2<'py, f64>,
    ideal_distance: f64,
    kind: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = cost_kind(kind)?;
    let nodes: Vec<Config> = rows(&path, "path")?;
    let s = py.detach(move || statistics(&nodes, ideal_distance, kind))?;
    let d = PyDict::new(py);
    d.set_item("path_cost", s.path_cost)?;
    d.set_item("max_deviation", s.max_deviation)?;
    d.set_item("mean_deviation", s.mean_deviation)?;
    d.set_item("length", s.length)?;
    d.set_item("integrated_cost", s.integrated_cost)?;
    d.set_item("cost_per_metre", s.cost_per_metre)?;
    Ok(d)
}

/// The cost under `kind` (default thesis) integrated along each straight motion `a[i] -> b[i]` ((N, 4) each) over
/// the mean of the two UAVs' travelled distances (`planning::segment_integrated_cost`): (N,).
#[pyfunction]
#[pyo3(signature = (a, b, ideal_distance, kind=None))]
fn segment_integrated_costs<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    ideal_distance: f64,
    kind: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let kind = cost_kind(kind)?;
    let (starts, ends): (Vec<Config>, Vec<Config>) = row_pairs(&a, &b)?;
    let out: Vec<f64> = py.detach(move || {
        starts.iter().zip(&ends).map(|(s, e)| segment_integrated_cost(s, e, ideal_distance, kind)).collect()
    });
    Ok(PyArray1::from_vec(py, out))
}

type Ranges<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// The smallest and largest UAV distance anywhere on each straight motion `a[i] -> b[i]` ((N, 4) each), exactly
/// (`world::segment_min_distance`; the largest is at an end): `(d_min (N,), d_max (N,))`.
#[pyfunction]
fn segment_distance_range<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
) -> PyResult<Ranges<'py>> {
    let (starts, ends): (Vec<Config>, Vec<Config>) = row_pairs(&a, &b)?;
    let (lo, hi): (Vec<f64>, Vec<f64>) = py.detach(move || {
        starts
            .iter()
            .zip(&ends)
            .map(|(s, e)| (segment_min_distance(s, e), uav_distance(s).max(uav_distance(e))))
            .unzip()
    });
    Ok((PyArray1::from_vec(py, lo), PyArray1::from_vec(py, hi)))
}

/// The area enclosed by a polygon (either winding; `polygon::area`).
#[pyfunction]
fn polygon_area(points: Vec<[f64; 2]>) -> f64 {
    crate::polygon_area(&points)
}

/// (N, 4) body coordinates `(cx, cy, θ, d)` -> (N, 4) configurations `(x1, y1, x2, y2)` (`world::body::config_of`).
#[pyfunction]
fn body_configs<'py>(py: Python<'py>, body: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let b: Vec<Body> = rows(&body, "body")?;
    rows_to_py(py, &b.iter().map(config_of).collect::<Vec<_>>())
}

/// (K, 4) configurations of a path -> (K, 4) body coordinates, the headings unwrapped along the path
/// (`world::body::bodies_of_path`).
#[pyfunction]
fn path_bodies<'py>(py: Python<'py>, path: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let q: Vec<Config> = rows(&path, "path")?;
    rows_to_py(py, &bodies_of_path(&q))
}

/// Motions in body coordinates ((N, 4) start, control and end each) at parameters `t` (N,) -> (N, 3, 4): the
/// configuration and its first and second derivatives with respect to t (`BodyMotion::derivatives`).
#[pyfunction]
fn body_curve<'py>(
    py: Python<'py>,
    start: PyReadonlyArray2<'py, f64>,
    control: PyReadonlyArray2<'py, f64>,
    end: PyReadonlyArray2<'py, f64>,
    t: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let motions = body_motions(&start, &control, &end)?;
    let t: Vec<f64> = t.as_array().iter().copied().collect();
    if t.len() != motions.len() {
        return Err(PyValueError::new_err(format!("t has {} values for {} motions", t.len(), motions.len())));
    }
    let n = motions.len();
    let flat: Vec<f64> =
        py.detach(move || motions.iter().zip(&t).flat_map(|(m, &t)| m.derivatives(t).into_iter().flatten()).collect());
    PyArray1::from_vec(py, flat).reshape([n, 3, 4])
}

/// Motions in body coordinates ((N, 4) start, control and end each) -> (N, 2): the exact smallest and largest
/// UAV distance along each (`BodyMotion::distance_range`).
#[pyfunction]
fn body_distance_range<'py>(
    py: Python<'py>,
    start: PyReadonlyArray2<'py, f64>,
    control: PyReadonlyArray2<'py, f64>,
    end: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let motions = body_motions(&start, &control, &end)?;
    let ranges: Vec<[f64; 2]> = motions
        .iter()
        .map(|m| {
            let (lo, hi) = m.distance_range();
            [lo, hi]
        })
        .collect();
    rows_to_py(py, &ranges)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(distance_cost, m)?)?;
    m.add_function(wrap_pyfunction!(path_statistics, m)?)?;
    m.add_function(wrap_pyfunction!(segment_integrated_costs, m)?)?;
    m.add_function(wrap_pyfunction!(segment_distance_range, m)?)?;
    m.add_function(wrap_pyfunction!(polygon_area, m)?)?;
    m.add_function(wrap_pyfunction!(body_configs, m)?)?;
    m.add_function(wrap_pyfunction!(path_bodies, m)?)?;
    m.add_function(wrap_pyfunction!(body_curve, m)?)?;
    m.add_function(wrap_pyfunction!(body_distance_range, m)?)?;
    Ok(())
}
