//! `_core.plan`, `_core.plan_defaults`: the planners of `crate::planning` for `dualcarry.planning`.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::bindings::world::PyWorld;
use std::time::Instant;

use crate::grid::guide::{guiding_path, GuideMethod, GuideOptions};
use crate::planning::{self, Algorithm, PlanOutcome, PlanParams, Problem, TransitionKind};

fn rows_to_array<'py, const K: usize>(py: Python<'py>, rows: &[[f64; K]]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = rows.iter().flat_map(|r| r.iter().copied()).collect();
    Ok(PyArray1::from_vec(py, flat).reshape([rows.len(), K])?.into_any())
}

fn params_dict<'py>(py: Python<'py>, p: &PlanParams) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("algorithm", p.algorithm.name())?;
    d.set_item("seed", p.seed)?;
    d.set_item("max_nodes", p.max_nodes)?;
    d.set_item("max_iterations", p.max_iterations)?;
    d.set_item("step", p.step)?;
    d.set_item("goal_tolerance", p.goal_tolerance)?;
    d.set_item("goal_bias", p.goal_bias)?;
    d.set_item("sample_distance_spread", p.sample_distance_spread)?;
    d.set_item("guide_radius", p.guide_radius)?;
    d.set_item("guide_tolerance", p.guide_tolerance)?;
    d.set_item("guide_yaw_tolerance", p.guide_yaw_tolerance)?;
    d.set_item("guide_spacing", p.guide_spacing)?;
    d.set_item("aligned_share", p.aligned_share)?;
    d.set_item("aligned_spread", p.aligned_spread)?;
    d.set_item("transition", p.transition.name())?;
    d.set_item("initial_temperature", p.initial_temperature)?;
    d.set_item("min_temperature", p.min_temperature)?;
    d.set_item("temperature_ratio", p.temperature_ratio)?;
    d.set_item("c_max", p.c_max)?;
    d.set_item("jaillet_k", p.jaillet_k)?;
    d.set_item("jaillet_max_fails", p.jaillet_max_fails)?;
    Ok(d)
}

fn outcome_dict<'py>(py: Python<'py>, out: &PlanOutcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("success", out.success)?;
    d.set_item("stop", out.stop.name())?;
    d.set_item("path", rows_to_array(py, &out.path)?)?;
    d.set_item("path_cost", out.path_cost)?;
    d.set_item("tree_nodes", rows_to_array(py, &out.tree_nodes)?)?;
    d.set_item("tree_parents", PyArray1::from_slice(py, &out.tree_parents))?;
    d.set_item("guide", rows_to_array(py, &out.guide)?)?;
    d.set_item("iterations", out.iterations)?;
    d.set_item("rejected_infeasible", out.rejected_infeasible)?;
    d.set_item("rejected_transition", out.rejected_transition)?;
    d.set_item("rejected_no_motion", out.rejected_no_motion)?;
    d.set_item("guide_index", out.guide_index)?;
    d.set_item("final_temperature", out.final_temperature)?;
    d.set_item("c_max", out.c_max)?;
    d.set_item("plan_time", out.plan_time)?;
    Ok(d)
}

/// The documented default parameters of `algorithm` (`c_max` None: `planning::default_c_max`).
#[pyfunction]
#[pyo3(signature = (algorithm="trrt-path"))]
fn plan_defaults<'py>(py: Python<'py>, algorithm: &str) -> PyResult<Bound<'py, PyDict>> {
    params_dict(py, &PlanParams::for_algorithm(Algorithm::parse(algorithm)?))
}

/// One planning run on `world` from `start` to `goal` (both `(4,)`), following `guide` (`(K, 2)` object-centre
/// points, required by the guided planners). Returns a dict of numpy arrays and statistics.
#[pyfunction]
#[pyo3(signature = (world, start, goal, guide, algorithm, transition, seed, max_nodes, max_iterations, step,
    goal_tolerance, goal_bias, sample_distance_spread, guide_radius, guide_tolerance, guide_yaw_tolerance, guide_spacing, aligned_share, aligned_spread, initial_temperature,
    min_temperature, temperature_ratio, c_max, jaillet_k, jaillet_max_fails))]
#[allow(clippy::too_many_arguments)]
fn plan<'py>(
    py: Python<'py>,
    world: PyRef<'py, PyWorld>,
    start: [f64; 4],
    goal: [f64; 4],
    guide: Option<Vec<[f64; 2]>>,
    algorithm: &str,
    transition: &str,
    seed: u64,
    max_nodes: usize,
    max_iterations: usize,
    step: f64,
    goal_tolerance: f64,
    goal_bias: f64,
    sample_distance_spread: f64,
    guide_radius: f64,
    guide_tolerance: f64,
    guide_yaw_tolerance: f64,
    guide_spacing: f64,
    aligned_share: f64,
    aligned_spread: f64,
    initial_temperature: f64,
    min_temperature: f64,
    temperature_ratio: f64,
    c_max: Option<f64>,
    jaillet_k: f64,
    jaillet_max_fails: u32,
) -> PyResult<Bound<'py, PyDict>> {
    let params = PlanParams {
        algorithm: Algorithm::parse(algorithm)?,
        transition: TransitionKind::parse(transition)?,
        seed,
        max_nodes,
        max_iterations,
        step,
        goal_tolerance,
        goal_bias,
        sample_distance_spread,
        guide_radius,
        guide_tolerance,
        guide_yaw_tolerance,
        guide_spacing,
        aligned_share,
        aligned_spread,
        initial_temperature,
        min_temperature,
        temperature_ratio,
        c_max,
        jaillet_k,
        jaillet_max_fails,
    };
    let world = world.inner.clone();
    let out = py.detach(move || {
        let problem = Problem::on_world(&world, start, goal);
        planning::plan(world.as_ref(), &problem, guide.as_deref(), &params)
    })?;
    outcome_dict(py, &out)
}

/// The grid layer's guiding path for the object centre, timed as Table 6.1's prepare time (distance map and
/// search): `((K, 2) points, {length, min_clearance, prepare_time})`, or None when the grid has no way.
#[pyfunction]
fn plan_guide<'py>(
    py: Python<'py>,
    world: PyRef<'py, PyWorld>,
    start: [f64; 2],
    goal: [f64; 2],
    method: &str,
    resolution: f64,
) -> PyResult<Option<(Bound<'py, PyAny>, Bound<'py, PyDict>)>> {
    let opts = GuideOptions { method: GuideMethod::from_name(method)?, resolution };
    let world = world.inner.clone();
    let (found, seconds) = py.detach(move || {
        let clock = Instant::now();
        let found = guiding_path(&world, start, goal, &opts);
        (found, clock.elapsed().as_secs_f64())
    });
    let Some(g) = found? else { return Ok(None) };
    let info = PyDict::new(py);
    info.set_item("length", g.length)?;
    info.set_item("min_clearance", g.min_clearance)?;
    info.set_item("prepare_time", seconds)?;
    Ok(Some((rows_to_array(py, &g.points)?, info)))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(plan_guide, m)?)?;
    m.add_function(wrap_pyfunction!(plan_defaults, m)?)?;
    Ok(())
}
