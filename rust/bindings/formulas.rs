//! The core's rules for Python, vectorized: the configuration cost (`distance_cost`), a path's formation figures
//! (`path_statistics`) and the cost integrated along straight motions (`segment_integrated_costs`), the exact
//! UAV-distance range of a straight motion (`segment_distance_range`) and polygon area (`polygon_area`), so that
//! no formula is written in Python again.

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{IntoPyArray, PyArray1, PyArrayDyn, PyReadonlyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use super::params::PyCostKind;
use super::world::rows;
use crate::planning::{distance_cost as cost, path_statistics as statistics, segment_integrated_cost, CostKind};
use crate::world::{segment_min_distance, uav_distance, Config};

fn cost_kind(kind: &Bound<'_, PyAny>) -> PyResult<CostKind> {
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
    let kind = kind.map(cost_kind).transpose()?.unwrap_or(CostKind::Thesis);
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
    let kind = kind.map(cost_kind).transpose()?.unwrap_or(CostKind::Thesis);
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
    let kind = kind.map(cost_kind).transpose()?.unwrap_or(CostKind::Thesis);
    let starts: Vec<Config> = rows(&a, "a")?;
    let ends: Vec<Config> = rows(&b, "b")?;
    if starts.len() != ends.len() {
        return Err(PyValueError::new_err(format!("a has {} rows, b has {}", starts.len(), ends.len())));
    }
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
    let starts: Vec<Config> = rows(&a, "a")?;
    let ends: Vec<Config> = rows(&b, "b")?;
    if starts.len() != ends.len() {
        return Err(PyValueError::new_err(format!("a has {} rows, b has {}", starts.len(), ends.len())));
    }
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
    crate::polygon::area(&points)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(distance_cost, m)?)?;
    m.add_function(wrap_pyfunction!(path_statistics, m)?)?;
    m.add_function(wrap_pyfunction!(segment_integrated_costs, m)?)?;
    m.add_function(wrap_pyfunction!(segment_distance_range, m)?)?;
    m.add_function(wrap_pyfunction!(polygon_area, m)?)?;
    Ok(())
}
