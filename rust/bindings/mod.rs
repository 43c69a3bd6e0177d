//! The one PyO3 binding module: numpy in, owned Rust data, compute with the interpreter released
//! (`py.detach`), numpy out; `CoreError` becomes a Python exception. Submodules per capability.

use pyo3::prelude::*;

use crate::CoreError;

mod convert;
mod flightlog;
mod formulas;
mod grid;
mod params;
mod planning;
mod simulation;
mod trajectory;
pub mod world;

pyo3::create_exception!(_core, CoreInputError, pyo3::exceptions::PyValueError);

impl From<CoreError> for PyErr {
    /// An unknown parameter or a value of the wrong type is a TypeError, as for a Python function's keyword
    /// arguments; everything else is a `CoreInputError` (a ValueError).
    fn from(err: CoreError) -> PyErr {
        match err {
            CoreError::UnknownParameter { .. } | CoreError::ParameterType { .. } => {
                pyo3::exceptions::PyTypeError::new_err(err.to_string())
            }
            _ => CoreInputError::new_err(err.to_string()),
        }
    }
}

#[pymodule]
#[pyo3(name = "_core")]
fn core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("CoreInputError", m.py().get_type::<CoreInputError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    flightlog::register(m)?;
    world::register(m)?;
    params::register(m)?;
    formulas::register(m)?;
    planning::register(m)?;
    grid::register(m)?;
    simulation::register(m)?;
    trajectory::register(m)?;
    Ok(())
}
