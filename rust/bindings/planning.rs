//! `_core.plan`: the planners of `crate::planning` for `dualcarry.planning`.

use numpy::{PyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::convert::{rows, rows_to_py};
use super::params::PyPlanParams;
use super::world::PyWorld;
use crate::{path_statistics, refinement_objective, Config, PlanOutcome, Problem};

fn outcome_dict<'py>(py: Python<'py>, out: &PlanOutcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("success", out.success)?;
    d.set_item("stop", out.stop.name())?;
    d.set_item("path", rows_to_py(py, &out.path)?)?;
    d.set_item("path_cost", out.path_cost)?;
    d.set_item("tree_nodes", rows_to_py(py, &out.tree_nodes)?)?;
    d.set_item("tree_parents", PyArray1::from_slice(py, &out.tree_parents))?;
    d.set_item("guide", rows_to_py(py, &out.guide)?)?;
    d.set_item("iterations", out.iterations)?;
    d.set_item("rejected_infeasible", out.rejected_infeasible)?;
    d.set_item("rejected_transition", out.rejected_transition)?;
    d.set_item("rejected_no_motion", out.rejected_no_motion)?;
    d.set_item("guide_index", out.guide_index)?;
    d.set_item("final_temperature", out.final_temperature)?;
    d.set_item("c_max", out.c_max)?;
    d.set_item("plan_time", out.plan_time)?;
    d.set_item("first_deviation", out.first_deviation)?;
    d.set_item("tightening_rounds", out.tightening_rounds)?;
    d.set_item("tightening_floor", out.tightening_floor)?;
    d.set_item("relaxed_moves", out.relaxed_moves)?;
    d.set_item("refine_rounds", out.refine_rounds)?;
    let progress: Vec<[f64; 5]> =
        out.progress.iter().map(|p| [p.time, p.objective, p.length, p.integrated_cost, p.max_deviation]).collect();
    d.set_item("progress", rows_to_py(py, &progress)?)?;
    Ok(d)
}

/// One planning run on `world` from `start` to `goal` (both `(4,)`) with `params`, following `guide` (`(K, 2)`
/// object-centre points, required by the guided planners). Returns a dict of numpy arrays and statistics.
#[pyfunction]
fn plan<'py>(
    py: Python<'py>,
    world: PyRef<'py, PyWorld>,
    start: [f64; 4],
    goal: [f64; 4],
    guide: Option<Vec<[f64; 2]>>,
    params: PyRef<'py, PyPlanParams>,
) -> PyResult<Bound<'py, PyDict>> {
    let params = params.inner.clone();
    let world = world.inner.clone();
    let out = py.detach(move || {
        let problem = Problem::on_world(&world, start, goal);
        crate::plan(world.as_ref(), &problem, guide.as_deref(), &params)
    })?;
    outcome_dict(py, &out)
}

/// The anytime refinement's objective of `path` ((K, 4), start to goal) for the ideal distance `ideal_distance`
/// under `params` (its `cost` and `integrated_cost_weight`): J = length + λ · ∫ c dσ (m), as
/// `planning::refine::objective` gives it for the plan's `objective` and `best_cost_progress`.
#[pyfunction]
fn path_objective<'py>(
    py: Python<'py>,
    path: PyReadonlyArray2<'py, f64>,
    ideal_distance: f64,
    params: PyRef<'py, PyPlanParams>,
) -> PyResult<f64> {
    let nodes: Vec<Config> = rows(&path, "path")?;
    let (kind, weight) = (params.inner.cost, params.inner.integrated_cost_weight);
    let stats = py.detach(move || path_statistics(&nodes, ideal_distance, kind))?;
    Ok(refinement_objective(&stats, weight))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(path_objective, m)?)?;
    Ok(())
}
