//! `_core.plan`: the planners of `crate::planning` for `dualcarry.planning`.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::convert::rows_to_py;
use super::params::PyPlanParams;
use super::world::PyWorld;
use crate::{PlanOutcome, Problem};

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

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    Ok(())
}
