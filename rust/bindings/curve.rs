//! `_core.BodyCurve` (the pair's path as one curve in body coordinates, `world::curve`), the figures of a path
//! (`planning::quality::curve_figures`, `polyline_figures`) and the body-motion integrals smoothing uses.

use std::sync::Arc;

use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::convert::{body_motions, body_motions_to_py, row_pairs, rows, rows_to_py, triples_to_py};
use super::formulas::cost_kind;
use super::world::PyWorld;
use crate::{
    body_motion_integrals, coordinate_scale, curve_figures, curve_integrated_cost, polyline_figures,
    rounding_limits as limits_of, straight_body_integrals, uav_lengths, zero_if_rounding as zero_of, BlendOptions,
    Body, BodyCurve, Config, Figures, BODY_MAX_TURN, BODY_SPLITS, CLEARANCE_TOLERANCE, ROUNDING,
};

/// The figures as the dict every writer of `dualcarry` stores (docs/planning.md, "Path figures").
pub(crate) fn figures_dict<'py>(py: Python<'py>, f: &Figures) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("max_deviation", f.max_deviation)?;
    d.set_item("integrated_cost", f.integrated_cost)?;
    d.set_item("path_length", f.path_length)?;
    d.set_item("min_clearance", f.min_clearance)?;
    Ok(d)
}

/// `BlendOptions` from keywords; an unknown one is a TypeError, as for a Python function.
fn blend_options(given: Option<&Bound<'_, PyDict>>) -> PyResult<BlendOptions> {
    let mut options = BlendOptions::default();
    let Some(given) = given else { return Ok(options) };
    for (key, value) in given.iter() {
        let name: String = key.extract()?;
        match name.as_str() {
            "max_deviation" => options.max_deviation = value.extract()?,
            "shrink" => options.shrink = value.extract()?,
            "tries" => options.tries = value.extract()?,
            "short" => options.short = value.extract()?,
            _ => {
                return Err(PyTypeError::new_err(format!(
                    "blended() got an unexpected keyword argument {name:?} (max_deviation, shrink, tries, short)"
                )))
            }
        }
    }
    Ok(options)
}

/// Quadratic Bézier parts (M, 3, 4) and the interval each belongs to (M,).
type Parts<'py> = (Bound<'py, PyArray3<f64>>, Bound<'py, PyArray1<i64>>);
/// Both UAVs' lengths (N, 2) and the cost integrals (N,) of N motions.
type Integrals<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// A piece index and parameter per row, checked against the curve.
fn positions(
    curve: &BodyCurve,
    piece: &PyReadonlyArray1<'_, i64>,
    t: &PyReadonlyArray1<'_, f64>,
) -> PyResult<Vec<(usize, f64)>> {
    let (p, t) = (piece.as_array(), t.as_array());
    if p.len() != t.len() {
        return Err(PyValueError::new_err(format!("piece has {} values, t has {}", p.len(), t.len())));
    }
    p.iter()
        .zip(t.iter())
        .map(|(&k, &t)| match usize::try_from(k) {
            Ok(k) if k < curve.pieces.len() => Ok((k, t)),
            _ => Err(PyValueError::new_err(format!("no piece {k} in a curve of {}", curve.pieces.len()))),
        })
        .collect()
}

/// The pair's path as quadratic Bézier pieces in body coordinates `(cx, cy, θ, d)`, from start to goal
/// (`world::curve::BodyCurve`): straight body motions and, once `blended`, corner blends.
#[pyclass(name = "BodyCurve", module = "dualcarry._core", frozen)]
pub struct PyBodyCurve {
    pub inner: Arc<BodyCurve>,
}

fn wrap(curve: BodyCurve) -> PyBodyCurve {
    PyBodyCurve { inner: Arc::new(curve) }
}

#[pymethods]
impl PyBodyCurve {
    /// `BodyCurve.of_path(world, path, splits=16)`: the path's nodes ((K, 4), none repeating the one before)
    /// flown as straight body motions, each checked by `world`; a segment refused as a body motion is halved on its
    /// straight motion up to `splits` times. `CoreJobFailed` for a segment the pair cannot fly.
    #[staticmethod]
    #[pyo3(signature = (world, path, splits=BODY_SPLITS))]
    fn of_path(
        py: Python<'_>,
        world: PyRef<'_, PyWorld>,
        path: PyReadonlyArray2<'_, f64>,
        splits: usize,
    ) -> PyResult<Self> {
        let nodes: Vec<Config> = rows(&path, "path")?;
        let world = Arc::clone(&world.inner);
        let out = py.detach(move || BodyCurve::of_path(&world, &nodes, splits))?;
        Ok(wrap(out))
    }

    /// `BodyCurve.straight(path)`: the straight body motions between the path's nodes, unchecked.
    #[staticmethod]
    fn straight(path: PyReadonlyArray2<'_, f64>) -> PyResult<Self> {
        let nodes: Vec<Config> = rows(&path, "path")?;
        Ok(wrap(BodyCurve::straight(&nodes)?))
    }

    /// This curve with its corners blended on `world` (docs/trajectories.md, "Corner blending"), with the options
    /// of `world::curve::BlendOptions` by keyword: `shrink` (0.6) the leg's factor per refused try, up to `tries`
    /// (14); kinks beside segments shorter than `short` (0.25 m) dropped first; `max_deviation` bounds every blend's
    /// |d − l| (default: the curve's own).
    #[pyo3(signature = (world, ideal_distance, **options))]
    fn blended(
        &self,
        py: Python<'_>,
        world: PyRef<'_, PyWorld>,
        ideal_distance: f64,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let options = blend_options(options)?;
        let (world, me) = (Arc::clone(&world.inner), Arc::clone(&self.inner));
        Ok(wrap(py.detach(move || me.blended(&world, ideal_distance, &options))))
    }

    /// (P, 3, 4): start, control point and end of each piece in body coordinates.
    #[getter]
    fn control<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        body_motions_to_py(py, &self.inner.pieces)
    }

    /// (P,): each piece's span of the path parameter (m).
    #[getter]
    fn spans<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.spans)
    }

    /// (P,) bool: the pair passes the end of the piece at rest.
    #[getter]
    fn stop<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_slice(py, &self.inner.stops)
    }

    /// (P,) bool: the piece is a corner blend.
    #[getter]
    fn blend<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_slice(py, &self.inner.blends)
    }

    /// (2, 4): the exact start and goal configurations.
    #[getter]
    fn ends<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows_to_py(py, &self.inner.ends)
    }

    /// (K, 4): the nodes the curve runs through (a blended curve: its corners), as configurations.
    #[getter]
    fn nodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows_to_py(py, &self.inner.nodes)
    }

    /// (K, 4): the same nodes in body coordinates, headings unwrapped.
    #[getter]
    fn bodies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows_to_py(py, &self.inner.bodies)
    }

    /// Nodes `of_path` added by halving refused segments.
    #[getter]
    fn segments_split(&self) -> usize {
        self.inner.segments_split
    }

    /// The blending counts (corners, blended, shrunk, grown, raw, kinks_dropped, segments_split,
    /// max_deviation_path, max_deviation_bound: those that apply to how the curve was made).
    #[getter]
    fn blending<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner.blending;
        let d = PyDict::new(py);
        let counts = [
            ("corners", s.corners),
            ("blended", s.blended),
            ("shrunk", s.shrunk),
            ("grown", s.grown),
            ("raw", s.raw),
            ("kinks_dropped", s.kinks_dropped),
            ("segments_split", s.segments_split),
        ];
        for (name, value) in counts {
            if let Some(v) = value {
                d.set_item(name, v)?;
            }
        }
        for (name, value) in
            [("max_deviation_path", s.max_deviation_path), ("max_deviation_bound", s.max_deviation_bound)]
        {
            if let Some(v) = value {
                d.set_item(name, v)?;
            }
        }
        Ok(d)
    }

    fn __len__(&self) -> usize {
        self.inner.pieces.len()
    }

    /// (N, 4): the configurations at parameters `t` (N,) of pieces `piece` (N,).
    fn at<'py>(
        &self,
        py: Python<'py>,
        piece: PyReadonlyArray1<'py, i64>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let at: Vec<Config> = positions(&self.inner, &piece, &t)?.iter().map(|&(k, t)| self.inner.at(k, t)).collect();
        rows_to_py(py, &at)
    }

    /// (N, 3, 4): the configurations at `t` of pieces `piece` and their first and second derivatives with respect
    /// to the path parameter.
    fn derivatives<'py>(
        &self,
        py: Python<'py>,
        piece: PyReadonlyArray1<'py, i64>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let at = positions(&self.inner, &piece, &t)?;
        let d: Vec<[Config; 3]> = at.iter().map(|&(k, t)| self.inner.derivatives(k, t)).collect();
        triples_to_py(py, &d)
    }

    /// (N, 4): the configurations at path parameters `s` (N,) (0 at the start, `span` at the goal).
    fn sample<'py>(&self, py: Python<'py>, s: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let at: Vec<Config> = s.as_array().iter().map(|&s| self.inner.sample(s)).collect();
        rows_to_py(py, &at)
    }

    /// The path parameter's whole span (m).
    #[getter]
    fn span(&self) -> f64 {
        self.inner.span()
    }

    /// `(UAV1, UAV2)`: both UAVs' path lengths along the curve (m).
    fn uav_lengths(&self) -> (f64, f64) {
        let [a, b] = self.inner.uav_lengths();
        (a, b)
    }

    /// `(d_min, d_max)`: the exact smallest and largest UAV distance along the curve.
    fn distance_range(&self) -> (f64, f64) {
        self.inner.distance_range()
    }

    /// ∫ c dσ along the curve under cost `kind` (default eq. 6.1), `planning::quality::curve_integrated_cost`.
    #[pyo3(signature = (ideal_distance, kind=None))]
    fn integrated_cost(&self, ideal_distance: f64, kind: Option<&Bound<'_, PyAny>>) -> PyResult<f64> {
        Ok(curve_integrated_cost(&self.inner, ideal_distance, cost_kind(kind)?))
    }

    /// The curve's figures on `world` under cost `kind`: a dict of `max_deviation`, `integrated_cost`,
    /// `path_length`, `min_clearance` (`planning::quality::curve_figures`; zero up to rounding is 0).
    #[pyo3(signature = (world, ideal_distance, kind=None))]
    fn figures<'py>(
        &self,
        py: Python<'py>,
        world: PyRef<'py, PyWorld>,
        ideal_distance: f64,
        kind: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let kind = cost_kind(kind)?;
        let (world, me) = (Arc::clone(&world.inner), Arc::clone(&self.inner));
        let f = py.detach(move || curve_figures(&world, &me, ideal_distance, kind));
        figures_dict(py, &f)
    }

    /// (P,) bool: each piece checked continuously by `world`.
    fn feasible<'py>(&self, py: Python<'py>, world: PyRef<'py, PyWorld>) -> Bound<'py, PyArray1<bool>> {
        let (world, me) = (Arc::clone(&world.inner), Arc::clone(&self.inner));
        let out = py.detach(move || world.curve_feasible(&me));
        PyArray1::from_vec(py, out)
    }

    /// The curve between consecutive positions `(piece[i], t[i])` (sorted along the curve) as quadratic Bézier
    /// parts: `(control (M, 3, 4), owner (M,))`, `owner` the interval each part belongs to.
    fn intervals<'py>(
        &self,
        py: Python<'py>,
        piece: PyReadonlyArray1<'py, i64>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Parts<'py>> {
        let at = positions(&self.inner, &piece, &t)?;
        let (mut parts, mut owner) = (vec![], vec![]);
        for (i, w) in at.windows(2).enumerate() {
            for part in self.inner.between(w[0], w[1]) {
                parts.push(part);
                owner.push(i as i64);
            }
        }
        Ok((body_motions_to_py(py, &parts)?, PyArray1::from_vec(py, owner)))
    }

    /// The first interval between consecutive positions `(piece[i], t[i])` whose path is not a feasible motion on
    /// `world` (each part checked continuously), or None.
    fn first_infeasible_interval(
        &self,
        py: Python<'_>,
        world: PyRef<'_, PyWorld>,
        piece: PyReadonlyArray1<'_, i64>,
        t: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Option<usize>> {
        let at = positions(&self.inner, &piece, &t)?;
        let (world, me) = (Arc::clone(&world.inner), Arc::clone(&self.inner));
        Ok(py.detach(move || {
            at.windows(2).position(|w| !me.between(w[0], w[1]).iter().all(|m| world.body_motion_feasible(m)))
        }))
    }

    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "BodyCurve({} pieces, {} blends, span {:.3} m)",
            c.pieces.len(),
            c.blends.iter().filter(|b| **b).count(),
            c.span()
        )
    }
}

/// The figures of sampled configurations `samples` ((N, 4), N ≥ 1) and the straight motions between them on
/// `world` under cost `kind` (the flown trajectory; `planning::quality::polyline_figures`): a dict of
/// `max_deviation`, `integrated_cost`, `path_length`, `min_clearance`.
#[pyfunction]
#[pyo3(name = "polyline_figures", signature = (world, samples, ideal_distance, kind=None))]
fn polyline_figures_of<'py>(
    py: Python<'py>,
    world: PyRef<'py, PyWorld>,
    samples: PyReadonlyArray2<'py, f64>,
    ideal_distance: f64,
    kind: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = cost_kind(kind)?;
    let q: Vec<Config> = rows(&samples, "samples")?;
    if q.is_empty() {
        return Err(PyValueError::new_err("polyline figures need at least one sample"));
    }
    let world = Arc::clone(&world.inner);
    let f = py.detach(move || polyline_figures(&world, &q, ideal_distance, kind));
    figures_dict(py, &f)
}

/// Along each straight body motion `a[i] -> b[i]` ((N, 4) body coordinates each): both UAVs' path lengths (N, 2)
/// and the configuration cost under `kind` integrated over σ (N,) (`planning::quality::straight_body_integrals`).
#[pyfunction]
#[pyo3(name = "straight_body_integrals", signature = (a, b, ideal_distance, kind=None))]
fn straight_body_integrals_of<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    ideal_distance: f64,
    kind: Option<&Bound<'py, PyAny>>,
) -> PyResult<Integrals<'py>> {
    let kind = cost_kind(kind)?;
    let (a, b): (Vec<Body>, Vec<Body>) = row_pairs(&a, &b)?;
    let (lengths, costs): (Vec<[f64; 2]>, Vec<f64>) =
        py.detach(move || a.iter().zip(&b).map(|(a, b)| straight_body_integrals(a, b, ideal_distance, kind)).unzip());
    Ok((rows_to_py(py, &lengths)?, PyArray1::from_vec(py, costs)))
}

/// Motions in body coordinates ((N, 4) start, control and end each) -> (N, 2): both UAVs' path lengths along each
/// (16-point Gauss–Legendre, `world::curve::uav_lengths`).
#[pyfunction]
fn body_motion_lengths<'py>(
    py: Python<'py>,
    start: PyReadonlyArray2<'py, f64>,
    control: PyReadonlyArray2<'py, f64>,
    end: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let motions = body_motions(&start, &control, &end)?;
    let out: Vec<[f64; 2]> = py.detach(move || motions.iter().map(uav_lengths).collect());
    rows_to_py(py, &out)
}

/// Motions in body coordinates ((N, 4) start, control and end each) -> ((N, 2) UAV lengths, (N,) cost integrals)
/// under `kind` (`planning::quality::body_motion_integrals`).
#[pyfunction]
#[pyo3(name = "body_motion_integrals", signature = (start, control, end, ideal_distance, kind=None))]
fn body_motion_integrals_of<'py>(
    py: Python<'py>,
    start: PyReadonlyArray2<'py, f64>,
    control: PyReadonlyArray2<'py, f64>,
    end: PyReadonlyArray2<'py, f64>,
    ideal_distance: f64,
    kind: Option<&Bound<'py, PyAny>>,
) -> PyResult<Integrals<'py>> {
    let kind = cost_kind(kind)?;
    let motions = body_motions(&start, &control, &end)?;
    let (lengths, costs): (Vec<[f64; 2]>, Vec<f64>) =
        py.detach(move || motions.iter().map(|m| body_motion_integrals(m, ideal_distance, kind)).unzip());
    Ok((rows_to_py(py, &lengths)?, PyArray1::from_vec(py, costs)))
}

/// `(length, cost)`: what is zero up to rounding for a problem with ideal distance `ideal_distance` and the
/// configurations `configs` ((N, 4), their largest coordinate the scale) under cost `kind`: lengths up to
/// `length` metres, costs up to `cost` per metre or per node (`planning::quality::rounding_limits`).
#[pyfunction]
#[pyo3(signature = (ideal_distance, configs, kind=None))]
fn rounding_limits(
    ideal_distance: f64,
    configs: PyReadonlyArray2<'_, f64>,
    kind: Option<&Bound<'_, PyAny>>,
) -> PyResult<(f64, f64)> {
    let q: Vec<Config> = rows(&configs, "configs")?;
    let limits = limits_of(ideal_distance, coordinate_scale(&q), cost_kind(kind)?);
    Ok((limits.length, limits.cost))
}

/// `value`, or 0.0 when its magnitude is at most `limit` (zero up to rounding, `planning::quality::zero_if_rounding`).
#[pyfunction]
fn zero_if_rounding(value: f64, limit: f64) -> f64 {
    zero_of(value, limit)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rounding_limits, m)?)?;
    m.add_function(wrap_pyfunction!(zero_if_rounding, m)?)?;
    m.add("BODY_MAX_TURN", BODY_MAX_TURN)?;
    m.add("CLEARANCE_TOLERANCE", CLEARANCE_TOLERANCE)?;
    m.add("ROUNDING", ROUNDING)?;
    m.add_class::<PyBodyCurve>()?;
    m.add_function(wrap_pyfunction!(polyline_figures_of, m)?)?;
    m.add_function(wrap_pyfunction!(straight_body_integrals_of, m)?)?;
    m.add_function(wrap_pyfunction!(body_motion_lengths, m)?)?;
    m.add_function(wrap_pyfunction!(body_motion_integrals_of, m)?)?;
    Ok(())
}
