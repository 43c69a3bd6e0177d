//! The one place numpy arrays become owned Rust data and back. Input is copied before the computation (which
//! then runs inside `py.detach`, the interpreter released); output arrays are built from the owned result.
//! Every binding module converts through these.

use numpy::ndarray::Array2;
use numpy::{Element, IntoPyArray, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::{BezierMotion, BodyMotion, Config, CoreError};

/// Copies an (N, K) float array into owned rows; another column count is a `ValueError` naming `name`.
pub(crate) fn rows<const K: usize>(array: &PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<Vec<[f64; K]>> {
    let shape = array.shape();
    if shape[1] != K {
        return Err(PyValueError::new_err(format!("{name} must have shape (N, {K}), got {shape:?}")));
    }
    let view = array.as_array();
    Ok(view.outer_iter().map(|row| std::array::from_fn(|i| row[i])).collect())
}

/// The rows of two arrays that pair up row by row.
type RowPairs<const K: usize> = (Vec<[f64; K]>, Vec<[f64; K]>);

/// Rows of `a` and `b` (named so in the message), which must have as many rows as each other.
pub(crate) fn row_pairs<const K: usize>(
    a: &PyReadonlyArray2<'_, f64>,
    b: &PyReadonlyArray2<'_, f64>,
) -> PyResult<RowPairs<K>> {
    let (starts, ends) = (rows(a, "a")?, rows(b, "b")?);
    if starts.len() != ends.len() {
        return Err(PyValueError::new_err(format!("a has {} rows, b has {}", starts.len(), ends.len())));
    }
    Ok((starts, ends))
}

/// Rows of start, control and end configurations as curved motions (all three of the same length).
pub(crate) fn bezier_motions(
    start: &PyReadonlyArray2<'_, f64>,
    control: &PyReadonlyArray2<'_, f64>,
    end: &PyReadonlyArray2<'_, f64>,
) -> PyResult<Vec<BezierMotion>> {
    let (s, c, e): (Vec<Config>, Vec<Config>, Vec<Config>) =
        (rows(start, "start")?, rows(control, "control")?, rows(end, "end")?);
    if s.len() != c.len() || s.len() != e.len() {
        return Err(PyValueError::new_err(format!(
            "start, control and end have {}, {} and {} rows",
            s.len(),
            c.len(),
            e.len()
        )));
    }
    Ok(s.into_iter().zip(c).zip(e).map(|((start, control), end)| BezierMotion { start, control, end }).collect())
}

/// Rows of start, control and end body coordinates `(cx, cy, θ, d)` as motions in body coordinates.
pub(crate) fn body_motions(
    start: &PyReadonlyArray2<'_, f64>,
    control: &PyReadonlyArray2<'_, f64>,
    end: &PyReadonlyArray2<'_, f64>,
) -> PyResult<Vec<BodyMotion>> {
    Ok(bezier_motions(start, control, end)?
        .into_iter()
        .map(|m| BodyMotion { start: m.start, control: m.control, end: m.end })
        .collect())
}

/// Copies a 2-D array into an owned row-major Vec with its `(rows, cols)` (one copy when it is C-contiguous).
pub(crate) fn grid<T: Element + Copy>(array: &PyReadonlyArray2<'_, T>) -> (Vec<T>, usize, usize) {
    let shape = array.shape();
    let values = match array.as_slice() {
        Ok(s) => s.to_vec(),
        Err(_) => array.as_array().iter().copied().collect(),
    };
    (values, shape[0], shape[1])
}

/// Row-major `values` as a `(rows, cols)` array (without copying them).
pub(crate) fn grid_to_py<T: Element>(
    py: Python<'_>,
    rows: usize,
    cols: usize,
    values: Vec<T>,
) -> PyResult<Bound<'_, PyArray2<T>>> {
    let a = Array2::from_shape_vec((rows, cols), values).map_err(|e| CoreError::Shape(e.to_string()))?;
    Ok(a.into_pyarray(py))
}

/// Rows as an (N, K) array.
pub(crate) fn rows_to_py<'py, T: Element + Copy, const K: usize>(
    py: Python<'py>,
    rows: &[[T; K]],
) -> PyResult<Bound<'py, PyArray2<T>>> {
    grid_to_py(py, rows.len(), K, rows.iter().flatten().copied().collect())
}
