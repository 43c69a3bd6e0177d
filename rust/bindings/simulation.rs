//! Python face of `crate::simulation` for `dualcarry.simulation`: `MpcTracker`, `UavPlant` and
//! `simulation_defaults()`.
//!
//! Parameters cross as flat dicts keyed by the core's field names (`typed_params!` in `simulation/mpc.rs` and
//! `simulation/plant.rs`, the one place they are declared): each value goes through the core's typed `set`, so
//! an unknown key, a wrong type or a value out of range is refused with the core's message.

use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::convert::{rows, rows_to_py};
use super::params::{param_value, plain_object};
use crate::{Command, MpcParams, ParamValue, Plant, PlantParams, Tracker, Trajectory, Wind};

/// A parameter set from a flat dict, each value set (and checked) by the core. A macro rather than a generic
/// function: the parameter sets share their methods by declaration, not by a trait.
macro_rules! params_from {
    ($ty:ty, $dict:expr) => {{
        let mut p = <$ty>::default();
        for (key, value) in $dict.iter() {
            let name: String = key.extract()?;
            p.set(&name, &param_value(&value)?)?;
        }
        p.validate()?;
        p
    }};
}

fn values_dict<'py>(py: Python<'py>, values: Vec<(&'static str, ParamValue)>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, value) in values {
        d.set_item(name, plain_object(py, &value)?)?;
    }
    Ok(d)
}

/// `{"tracker": {...}, "plant": {...}, "wind": {...}}`: every parameter with its default.
#[pyfunction]
fn simulation_defaults<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tracker", values_dict(py, MpcParams::default().values())?)?;
    d.set_item("plant", values_dict(py, PlantParams::default().values())?)?;
    d.set_item("wind", values_dict(py, Wind::default().values())?)?;
    Ok(d)
}

fn point(p: (f64, f64, f64)) -> [f64; 3] {
    [p.0, p.1, p.2]
}

/// The MPC tracker of one UAV (`crate::simulation::mpc`) with the trajectory it follows.
#[pyclass(name = "MpcTracker", module = "dualcarry._core")]
struct PyTracker {
    inner: Tracker,
    trajectory: Trajectory,
}

#[pymethods]
impl PyTracker {
    /// A tracker whose model hovers at `position`, holding that point until given a trajectory.
    #[new]
    fn new(params: &Bound<'_, PyDict>, position: (f64, f64, f64)) -> PyResult<Self> {
        let p = params_from!(MpcParams, params);
        let dt = p.horizon_step;
        let inner = Tracker::new(p, point(position))?;
        Ok(PyTracker { inner, trajectory: Trajectory::hold(dt, point(position))? })
    }

    /// Follow `points` ((K, 3) setpoints every `dt` seconds) from now on.
    fn set_trajectory(&mut self, points: PyReadonlyArray2<'_, f64>, dt: f64) -> PyResult<()> {
        self.trajectory = Trajectory::new(dt, rows(&points, "trajectory points")?)?;
        Ok(())
    }

    /// One control step at trajectory time `tau`; with `hold` the whole horizon holds the setpoint at `tau`
    /// (hover). Returns `(solved, iterations)`: solved is False when any axis missed OSQP's "solved" status.
    #[pyo3(signature = (tau, hold=false))]
    fn step(&mut self, py: Python<'_>, tau: f64, hold: bool) -> (bool, u32) {
        let (inner, trajectory) = (&mut self.inner, &self.trajectory);
        let out = py.detach(|| inner.step_with(trajectory, tau, hold));
        (out.solved, out.iterations)
    }

    fn position(&self) -> (f64, f64, f64) {
        let p = self.inner.position();
        (p[0], p[1], p[2])
    }

    fn velocity(&self) -> (f64, f64, f64) {
        let v = self.inner.velocity();
        (v[0], v[1], v[2])
    }

    fn acceleration(&self) -> (f64, f64, f64) {
        let a = self.inner.acceleration();
        (a[0], a[1], a[2])
    }

    /// The trajectory's setpoint `index` (clamped to its ends).
    fn setpoint(&self, index: usize) -> (f64, f64, f64) {
        let p = self.trajectory.point(index);
        (p[0], p[1], p[2])
    }

    /// Number of setpoints of the trajectory followed.
    fn trajectory_length(&self) -> usize {
        self.trajectory.len()
    }

    /// `{"solves", "failures", "iterations", "max_iterations"}` over the tracker's life.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.stats;
        let d = PyDict::new(py);
        d.set_item("solves", s.solves)?;
        d.set_item("failures", s.failures)?;
        d.set_item("iterations", s.iterations)?;
        d.set_item("max_iterations", s.max_iterations)?;
        Ok(d)
    }
}

/// Columns of `UavPlant.history()`.
const HISTORY_COLUMNS: usize = 18;

/// One UAV (`crate::simulation::plant`); every step is recorded: its state and the command it followed.
#[pyclass(name = "UavPlant", module = "dualcarry._core")]
struct PyPlant {
    inner: Plant,
    history: Vec<[f64; HISTORY_COLUMNS]>,
}

#[pymethods]
impl PyPlant {
    #[new]
    fn new(
        params: &Bound<'_, PyDict>,
        wind: &Bound<'_, PyDict>,
        seed: u64,
        position: (f64, f64, f64),
    ) -> PyResult<Self> {
        let inner = Plant::new(params_from!(PlantParams, params), params_from!(Wind, wind), seed, point(position))?;
        Ok(PyPlant { inner, history: Vec::new() })
    }

    /// Flies `duration` seconds following `tracker`'s model state (a tracker not stepped, its computer stalled,
    /// keeps its last command). Appends one row to the history.
    fn step(&mut self, py: Python<'_>, tracker: PyRef<'_, PyTracker>, duration: f64) {
        let t = &tracker.inner;
        let command = Command { position: t.position(), velocity: t.velocity(), acceleration: t.acceleration() };
        let (inner, history) = (&mut self.inner, &mut self.history);
        py.detach(|| {
            inner.step(&command, duration);
            let mut row = [0.0; HISTORY_COLUMNS];
            row[0..3].copy_from_slice(&inner.position);
            row[3..6].copy_from_slice(&inner.velocity);
            row[6..9].copy_from_slice(&inner.acceleration);
            row[9..12].copy_from_slice(&command.position);
            row[12..15].copy_from_slice(&command.velocity);
            row[15..18].copy_from_slice(&command.acceleration);
            history.push(row);
        });
    }

    fn set_floor(&mut self, z: f64) {
        self.inner.set_floor(z);
    }

    fn on_floor(&self) -> bool {
        self.inner.on_floor()
    }

    fn position(&self) -> (f64, f64, f64) {
        let p = self.inner.position;
        (p[0], p[1], p[2])
    }

    fn velocity(&self) -> (f64, f64, f64) {
        let v = self.inner.velocity;
        (v[0], v[1], v[2])
    }

    /// Every step from ``start`` on (all by default), (N, 18): position, velocity, acceleration, then the
    /// command's position, velocity and acceleration (the tracker's model state). A log written while the
    /// simulation runs takes the steps since its last batch.
    #[pyo3(signature = (start=0))]
    fn history<'py>(&self, py: Python<'py>, start: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows_to_py(py, &self.history[start.min(self.history.len())..])
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTracker>()?;
    m.add_class::<PyPlant>()?;
    m.add_function(wrap_pyfunction!(simulation_defaults, m)?)?;
    Ok(())
}
