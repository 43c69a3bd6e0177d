//! Python face of `crate::simulation` for `dualcarry.simulation`: `MpcTracker`, `PairPlant` (the two UAVs and
//! the object), `ObjectRig` (the object's mechanics alone, for benches and closed-form checks),
//! `simulation_defaults()`, `object_geometry()`, `object_hang()` and `swing_angles()`.
//!
//! Parameters cross as flat dicts keyed by the core's field names (`typed_params!` in `simulation/mpc.rs`,
//! `simulation/plant.rs` and `simulation/load.rs`, the one place they are declared): each value goes through the
//! core's typed `set`, so an unknown key, a wrong type or a value out of range is refused with the core's message.

use numpy::ndarray::{Array1, Array2};
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::convert::rows;
use super::params::{param_value, plain_object};
use crate::{
    swing_angle, Command, CoreError, Event, LoadParams, Mechanics, MpcParams, ObjectBody as Body,
    ObjectFormation as Formation, ObjectGeometry as Geometry, ObjectSample, PairFlight, ParamValue, PlantParams,
    TimeScaling, Tracker, Trajectory, Wind, GRAVITY as G, GRIP_CAPTURE_RADIUS, GRIP_CONTACT_TOLERANCE,
};

type V3 = [f64; 3];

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

/// `{"tracker": {...}, "plant": {...}, "wind": {...}, "object": {...}}`: every parameter with its default; and
/// `"contact"`: `{"capture_radius", "tolerance"}`, where a gripper's magnets touch the object.
#[pyfunction]
fn simulation_defaults<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tracker", values_dict(py, MpcParams::default().values())?)?;
    d.set_item("plant", values_dict(py, PlantParams::default().values())?)?;
    d.set_item("wind", values_dict(py, Wind::default().values())?)?;
    d.set_item("object", values_dict(py, LoadParams::default().values())?)?;
    let contact = PyDict::new(py);
    contact.set_item("capture_radius", GRIP_CAPTURE_RADIUS)?;
    contact.set_item("tolerance", GRIP_CONTACT_TOLERANCE)?;
    d.set_item("contact", contact)?;
    Ok(d)
}

fn formation(f: (f64, f64, f64)) -> Formation {
    Formation { ideal: f.0, min: f.1, max: f.2 }
}

fn geometry_dict<'py>(py: Python<'py>, g: &Geometry) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("mass", g.mass)?;
    d.set_item("length", g.length)?;
    d.set_item("inertia", g.inertia)?;
    d.set_item("string_length", g.string_length)?;
    d.set_item("height", g.height)?;
    d.set_item("gripper_mass", g.gripper_mass)?;
    d.set_item("holding_force", g.holding_force)?;
    d.set_item("locked_length", g.locked_length)?;
    d.set_item("drag", g.drag)?;
    d.set_item("hanging_mass", g.hanging_mass())?;
    Ok(d)
}

/// The object's parameters (`params`, a dict of `LoadParams` fields) with every length decided for the
/// formation `(ideal, min, max)`: the given ones and the derived defaults. Raises with the core's reason when
/// the object cannot be flown (a value out of range, strings that cannot span the ideal distance).
#[pyfunction]
fn object_geometry<'py>(
    py: Python<'py>,
    params: &Bound<'_, PyDict>,
    formation: (f64, f64, f64),
) -> PyResult<Bound<'py, PyDict>> {
    let p = params_from!(LoadParams, params);
    geometry_dict(py, &p.geometry(&self::formation(formation))?)
}

/// The object's static symmetric hang between UAVs `distance` apart (level, at one height): `{"angle_deg",
/// "depth", "tension", "inward_pull", "vertical_pull"}`, or None when the strings cannot span the distance.
#[pyfunction]
fn object_hang<'py>(
    py: Python<'py>,
    params: &Bound<'_, PyDict>,
    formation: (f64, f64, f64),
    distance: f64,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let p = params_from!(LoadParams, params);
    let Some(h) = p.geometry(&self::formation(formation))?.hang(distance) else { return Ok(None) };
    let d = PyDict::new(py);
    d.set_item("angle_deg", h.angle_deg)?;
    d.set_item("depth", h.depth)?;
    d.set_item("tension", h.tension)?;
    d.set_item("inward_pull", h.inward_pull)?;
    d.set_item("vertical_pull", h.vertical_pull)?;
    Ok(Some(d))
}

fn rows3(a: &numpy::ndarray::ArrayView2<'_, f64>, what: &str) -> Result<Vec<V3>, CoreError> {
    if a.ncols() != 3 {
        return Err(CoreError::Shape(format!("{what} must be (N, 3), got {:?}", a.shape())));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// The object's swing (degrees) at each row of the UAV positions `uav1`, `uav2` and the object's centre
/// `centre`, all (N, 3): the angle between the vertical and the line from the UAVs' midpoint to the centre.
#[pyfunction]
fn swing_angles<'py>(
    py: Python<'py>,
    uav1: PyReadonlyArray2<'_, f64>,
    uav2: PyReadonlyArray2<'_, f64>,
    centre: PyReadonlyArray2<'_, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (a, b, c) =
        (rows3(&uav1.as_array(), "uav1")?, rows3(&uav2.as_array(), "uav2")?, rows3(&centre.as_array(), "centre")?);
    if a.len() != b.len() || a.len() != c.len() {
        return Err(CoreError::Shape(format!("{} / {} / {} rows", a.len(), b.len(), c.len())).into());
    }
    let out: Vec<f64> = py.detach(|| a.iter().zip(&b).zip(&c).map(|((p, q), r)| swing_angle(*p, *q, *r)).collect());
    Ok(Array1::from(out).into_pyarray(py))
}

/// The trajectory time gone by `after` seconds from now when it runs at `rate` now and its rate grows by 1 / `ramp`
/// per second up to 1 (`ramp` 0: it stays at `rate`): where `MpcTracker.step` samples its horizon.
#[pyfunction]
fn time_scaling_advance(rate: f64, ramp: f64, after: f64) -> PyResult<f64> {
    Ok(TimeScaling::new(rate, ramp)?.advance(after))
}

fn point(p: (f64, f64, f64)) -> [f64; 3] {
    [p.0, p.1, p.2]
}

/// The MPC tracker of one UAV (the core's `simulation::mpc`) with the trajectory it follows.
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
    /// (hover). The trajectory time runs at `rate` (trajectory seconds per second) now and grows by 1 / `ramp` per
    /// second up to 1 (the handshake's time scaling; `ramp` 0: it stays at `rate`): the horizon samples the
    /// trajectory at the times that predicts (the default: as planned). Returns `(solved, iterations)`: solved is
    /// False when any axis missed OSQP's "solved" status.
    #[pyo3(signature = (tau, hold=false, rate=1.0, ramp=0.0))]
    fn step(&mut self, py: Python<'_>, tau: f64, hold: bool, rate: f64, ramp: f64) -> PyResult<(bool, u32)> {
        let scaling = TimeScaling::new(rate, ramp)?;
        let (inner, trajectory) = (&mut self.inner, &self.trajectory);
        let out = py.detach(|| inner.step_scaled(trajectory, tau, hold, scaling));
        Ok((out.solved, out.iterations))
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

/// The two UAVs and the object (the core's `simulation::pair`); each control period is recorded.
#[pyclass(name = "PairPlant", module = "dualcarry._core")]
struct PyPair {
    inner: PairFlight,
}

fn command_of(t: &Tracker) -> Command {
    Command { position: t.position(), velocity: t.velocity(), acceleration: t.acceleration() }
}

/// A point as Python sees it.
type Point3 = (f64, f64, f64);

fn triple(p: V3) -> Point3 {
    (p[0], p[1], p[2])
}

fn check_uav(u: usize) -> PyResult<()> {
    if u > 1 {
        return Err(CoreError::InvalidInput(format!("UAV index {u} (0 or 1)")).into());
    }
    Ok(())
}

#[pymethods]
impl PyPair {
    /// Two UAVs hovering at `positions`, each with the plant parameters `params` and the wind `wind` (its
    /// gusts seeded by `seeds[u]`); with `object` (a dict of object parameters) and `formation` (ideal, min,
    /// max) the object is simulated as a body (placed with `place_object` or `hang_object`).
    #[new]
    #[pyo3(signature = (params, wind, seeds, positions, *, object=None, formation=None))]
    fn new(
        params: &Bound<'_, PyDict>,
        wind: &Bound<'_, PyDict>,
        seeds: (u64, u64),
        positions: ((f64, f64, f64), (f64, f64, f64)),
        object: Option<&Bound<'_, PyDict>>,
        formation: Option<(f64, f64, f64)>,
    ) -> PyResult<Self> {
        let geometry = match (object, formation) {
            (Some(o), Some(f)) => Some(params_from!(LoadParams, o).geometry(&self::formation(f))?),
            (None, _) => None,
            (Some(_), None) => return Err(CoreError::InvalidInput("an object needs the formation".into()).into()),
        };
        let inner = PairFlight::new(
            params_from!(PlantParams, params),
            params_from!(Wind, wind),
            [seeds.0, seeds.1],
            [point(positions.0), point(positions.1)],
            geometry,
        )?;
        Ok(PyPair { inner })
    }

    /// Flies `duration` seconds, each UAV following its tracker's model state (a tracker not stepped, its
    /// computer stalled, keeps its last command). Returns the grippers the object came off, as
    /// `[(uav, pull_newtons)]`.
    fn step(
        &mut self,
        py: Python<'_>,
        tracker1: PyRef<'_, PyTracker>,
        tracker2: PyRef<'_, PyTracker>,
        duration: f64,
    ) -> Vec<(usize, f64)> {
        let commands = [command_of(&tracker1.inner), command_of(&tracker2.inner)];
        let inner = &mut self.inner;
        let events = py.detach(|| inner.step(&commands, duration));
        events
            .into_iter()
            .map(|e| match e {
                Event::Dropped { uav, force } => (uav, force),
            })
            .collect()
    }

    /// Lays the object on the ground, centred at `centre` (x, y), grip point 1 → 2 along `yaw` (radians).
    fn place_object(&mut self, centre: (f64, f64), yaw: f64) -> PyResult<()> {
        Ok(self.inner.place_object([centre.0, centre.1], yaw)?)
    }

    /// Hangs the object from both grippers at rest below the UAVs, their controllers settled on the load.
    fn hang_object(&mut self) -> PyResult<()> {
        Ok(self.inner.hang_object()?)
    }

    /// Gripper `uav`'s magnets take hold of the object if they touch it; whether it holds now.
    fn attach(&mut self, uav: usize) -> PyResult<bool> {
        check_uav(uav)?;
        Ok(self.inner.attach(uav))
    }

    /// Gripper `uav` lets go of the object.
    fn let_go(&mut self, uav: usize) -> PyResult<()> {
        check_uav(uav)?;
        self.inner.let_go(uav);
        Ok(())
    }

    /// Whether gripper `uav`'s magnets touch the object now (holding it included).
    fn touches(&self, uav: usize) -> PyResult<bool> {
        check_uav(uav)?;
        Ok(self.inner.touches(uav))
    }

    fn holding(&self, uav: usize) -> PyResult<bool> {
        check_uav(uav)?;
        Ok(self.inner.holding(uav))
    }

    /// Gripper `uav`'s joint as its board set it (locked: a rigid link); it applies when the gripper next takes
    /// hold.
    fn set_joint(&mut self, uav: usize, locked: bool) -> PyResult<()> {
        check_uav(uav)?;
        self.inner.set_joint(uav, locked);
        Ok(())
    }

    /// How far below its UAV's centre gripper `uav`'s magnets hang (its string or locked link; 0 without object).
    fn hang_depth(&self, uav: usize) -> PyResult<f64> {
        check_uav(uav)?;
        Ok(self.inner.hang_depth(uav))
    }

    /// Sets UAV `uav`'s floor (only for a flight without object; with one the floors follow the object).
    fn set_floor(&mut self, uav: usize, z: f64) -> PyResult<()> {
        check_uav(uav)?;
        if self.inner.geometry().is_some() {
            return Err(CoreError::InvalidInput("with an object the floors follow it".into()).into());
        }
        self.inner.mech.floor[uav] = z;
        Ok(())
    }

    fn on_floor(&self, uav: usize) -> PyResult<bool> {
        check_uav(uav)?;
        Ok(self.inner.mech.on_floor[uav])
    }

    fn position(&self, uav: usize) -> PyResult<(f64, f64, f64)> {
        check_uav(uav)?;
        Ok(triple(self.inner.mech.pos[uav]))
    }

    fn velocity(&self, uav: usize) -> PyResult<(f64, f64, f64)> {
        check_uav(uav)?;
        Ok(triple(self.inner.mech.vel[uav]))
    }

    /// The object's grip points 1 and 2 now, or None without an object.
    fn grip_points(&self) -> Option<(Point3, Point3)> {
        self.inner.mech.body.as_ref().map(|_| (triple(self.inner.mech.pos[2]), triple(self.inner.mech.pos[3])))
    }

    /// A UAV's largest thrust (N).
    fn max_thrust(&self) -> f64 {
        self.inner.plant(0).max_thrust()
    }

    /// Position projections that ended at their iteration cap (0 in every test).
    fn unconverged(&self) -> usize {
        self.inner.unconverged
    }

    /// Every control period so far: `uav1`, `uav2` (N, 9: position, velocity, the acceleration the thrust
    /// commands), `command1`, `command2` (N, 9: the tracker's model state followed), `thrust` (N, 2: thrust over
    /// its limit, the period's largest), `link_force` (N, 2, 3: the string's force on each UAV, N, the period's
    /// mean), `slack` (N, 2: share of the period a holding gripper's string was slack), `holding` (N, 2),
    /// `magnet` (N, 2: the pull through each gripper's magnets, N), `object` (N, 12: grip points 1 and 2,
    /// positions then velocities; NaN without object), `swing` (N: degrees, NaN unless both hold it),
    /// `grounded` (N, 2: a grip point on the ground). From control period `start` on (all by default): a log
    /// written while the simulation runs takes the periods since its last batch.
    #[pyo3(signature = (start=0))]
    fn history<'py>(&self, py: Python<'py>, start: usize) -> PyResult<Bound<'py, PyDict>> {
        let all = &self.inner.history;
        let h = &all[start.min(all.len())..];
        let n = h.len();
        let shape = |e: numpy::ndarray::ShapeError| CoreError::Shape(e.to_string());
        let d = PyDict::new(py);
        for u in 0..2 {
            let flat: Vec<f64> = h.iter().flat_map(|s| s.uav[u]).collect();
            d.set_item(format!("uav{}", u + 1), Array2::from_shape_vec((n, 9), flat).map_err(shape)?.into_pyarray(py))?;
            let flat: Vec<f64> = h.iter().flat_map(|s| s.command[u]).collect();
            d.set_item(
                format!("command{}", u + 1),
                Array2::from_shape_vec((n, 9), flat).map_err(shape)?.into_pyarray(py),
            )?;
        }
        let pairs = |f: &dyn Fn(&ObjectSample) -> [f64; 2]| -> PyResult<Bound<'py, PyArray2<f64>>> {
            let flat: Vec<f64> = h.iter().flat_map(f).collect();
            Ok(Array2::from_shape_vec((n, 2), flat).map_err(shape)?.into_pyarray(py))
        };
        d.set_item("thrust", pairs(&|s| s.thrust)?)?;
        d.set_item("slack", pairs(&|s| s.slack)?)?;
        d.set_item("magnet", pairs(&|s| s.magnet)?)?;
        d.set_item("holding", pairs(&|s| s.holding.map(f64::from))?)?;
        d.set_item("grounded", pairs(&|s| s.grounded.map(f64::from))?)?;
        let flat: Vec<f64> = h.iter().flat_map(|s| s.link_force.into_iter().flatten()).collect();
        d.set_item(
            "link_force",
            numpy::ndarray::Array3::from_shape_vec((n, 2, 3), flat).map_err(shape)?.into_pyarray(py),
        )?;
        let flat: Vec<f64> = h.iter().flat_map(|s| s.object).collect();
        d.set_item("object", Array2::from_shape_vec((n, 12), flat).map_err(shape)?.into_pyarray(py))?;
        d.set_item("swing", Array1::from(h.iter().map(|s| s.swing).collect::<Vec<_>>()).into_pyarray(py))?;
        Ok(d)
    }
}

/// The object's mechanics alone (the core's `simulation::mechanics`): two UAVs as point masses driven by given
/// thrusts, the object held by both grippers on free strings. For the RotorTM bench and closed-form checks.
#[pyclass(name = "ObjectRig", module = "dualcarry._core")]
struct PyRig {
    inner: Mechanics,
}

fn rows4(a: PyReadonlyArray2<'_, f64>, what: &str) -> Result<[V3; 4], CoreError> {
    let v = rows3(&a.as_array(), what)?;
    if v.len() != 4 {
        return Err(CoreError::Shape(format!("{what} must be (4, 3): UAV 1, UAV 2, grip point 1, grip point 2")));
    }
    if v.iter().flatten().any(|x| !x.is_finite()) {
        return Err(CoreError::InvalidInput(format!("{what} is not finite")));
    }
    Ok([v[0], v[1], v[2], v[3]])
}

fn array43<'py>(py: Python<'py>, a: &[V3; 4]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = a.iter().flatten().copied().collect();
    Ok(Array2::from_shape_vec((4, 3), flat).map_err(|e| CoreError::Shape(e.to_string()))?.into_pyarray(py))
}

#[pymethods]
impl PyRig {
    /// `object`: object parameters, `formation`: (ideal, min, max) for its derived lengths; `uav_masses`: each
    /// UAV's mass (its gripper not included: that moves with the object); `positions` (4, 3): UAV 1, UAV 2,
    /// grip point 1, grip point 2, at rest.
    #[new]
    fn new(
        object: &Bound<'_, PyDict>,
        formation: (f64, f64, f64),
        uav_masses: (f64, f64),
        positions: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Self> {
        let g = params_from!(LoadParams, object).geometry(&self::formation(formation))?;
        if !(uav_masses.0 > 0.0 && uav_masses.1 > 0.0) {
            return Err(CoreError::InvalidInput("UAV masses must be positive".into()).into());
        }
        let pos = rows4(positions, "positions")?;
        let mut inner = Mechanics::new([uav_masses.0, uav_masses.1], [pos[0], pos[1]]);
        inner.pos = pos;
        let taut = inner.strings_at_length(g.string_length);
        inner.body = Some(Body::held(&g, f64::NEG_INFINITY, taut));
        Ok(PyRig { inner })
    }

    /// Sets the velocities (4, 3).
    fn set_velocities(&mut self, velocities: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        self.inner.vel = rows4(velocities, "velocities")?;
        Ok(())
    }

    /// One step of `h` seconds with each UAV's thrust `thrust` ((2, 3) N, constant over the step; gravity is
    /// added). Returns each string's mean force on its UAV over the step, (2, 3) N.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        thrust: PyReadonlyArray2<'_, f64>,
        h: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let t = rows3(&thrust.as_array(), "thrust")?;
        if t.len() != 2 || !(h > 0.0 && h.is_finite()) {
            return Err(CoreError::InvalidInput("thrust must be (2, 3) and h positive".into()).into());
        }
        let m = &mut self.inner;
        let out = py.detach(|| {
            let body = m.body_forces([0.0; 3]);
            let uav = [0, 1].map(|u| [t[u][0], t[u][1], t[u][2] - m.uav_mass[u] * G]);
            m.step(&[uav[0], uav[1], body[0], body[1]], h)
        });
        let flat: Vec<f64> = out.link_on_uav.iter().flatten().copied().collect();
        Ok(Array2::from_shape_vec((2, 3), flat).map_err(|e| CoreError::Shape(e.to_string()))?.into_pyarray(py))
    }

    /// Positions (4, 3): UAV 1, UAV 2, grip point 1, grip point 2.
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array43(py, &self.inner.pos)
    }

    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array43(py, &self.inner.vel)
    }

    /// Kinetic and gravitational energy (J).
    fn energy(&self) -> f64 {
        self.inner.energy()
    }

    /// Each string taut.
    fn taut(&self) -> (bool, bool) {
        let t = self.inner.body.as_ref().map_or([false; 2], |b| b.taut);
        (t[0], t[1])
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTracker>()?;
    m.add_class::<PyPair>()?;
    m.add_class::<PyRig>()?;
    m.add_function(wrap_pyfunction!(simulation_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(object_geometry, m)?)?;
    m.add_function(wrap_pyfunction!(object_hang, m)?)?;
    m.add_function(wrap_pyfunction!(swing_angles, m)?)?;
    m.add_function(wrap_pyfunction!(time_scaling_advance, m)?)?;
    Ok(())
}
