//! The two UAVs and the object, stepped together: each integration step, each UAV's controller and thrust
//! (`plant`), then one step of the coupled mechanics (`mechanics`). The grippers' magnets take hold of the object
//! where they touch it and let go when switched off or when the pull through them exceeds their holding force
//! (the object then comes off that gripper: `Event::Dropped`). Each control period leaves one `Sample`.

use super::load::{swing_angle, Geometry, G};
use super::mechanics::{Body, Joint, Link, Mechanics, V3};
use super::plant::{Command, Plant, PlantParams, Wind};
use crate::CoreError;

/// Within this of its grip point's height a gripper's magnets touch the object (m).
pub const CONTACT_TOLERANCE: f64 = 0.005;
/// A gripper's magnets touch the object within this horizontal distance of its grip point (m).
pub const CAPTURE_RADIUS: f64 = 0.15;

/// Something that happened in a control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event {
    /// The pull through gripper `uav`'s magnets (N, the period's mean) exceeded its holding force: the object came
    /// off that gripper.
    Dropped { uav: usize, force: f64 },
}

/// One control period's end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Per UAV: position, velocity, the acceleration its thrust commands (gravity aside).
    pub uav: [[f64; 9]; 2],
    /// Per UAV: the command followed (the tracker's model position, velocity, acceleration).
    pub command: [[f64; 9]; 2],
    /// Per UAV: its thrust over its largest thrust, the period's largest.
    pub thrust: [f64; 2],
    /// Per UAV: the force its string (or locked link) exerted on it (N), the period's mean; 0 when holding nothing.
    pub link_force: [V3; 2],
    /// Per UAV: the share of the period its string was slack while its gripper held the object (0 otherwise).
    pub slack: [f64; 2],
    /// Per UAV: its gripper holds the object.
    pub holding: [bool; 2],
    /// Per UAV: the pull through its magnets (N), the period's mean.
    pub magnet: [f64; 2],
    /// The object's grip points 1 and 2, positions then velocities (NaN without an object).
    pub object: [f64; 12],
    /// The object's swing (degrees; NaN unless both grippers hold it).
    pub swing: f64,
    /// Grip point i lies on the ground.
    pub grounded: [bool; 2],
}

pub struct PairFlight {
    plants: [Plant; 2],
    pub mech: Mechanics,
    geometry: Option<Geometry>,
    /// Each gripper's joint as its board set it (it applies when the gripper next takes hold).
    joints: [Joint; 2],
    pub history: Vec<Sample>,
    /// Position projections that stopped at their iteration cap (0 in every test).
    pub unconverged: usize,
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

impl PairFlight {
    /// Two UAVs hovering at `positions`; `object`: the object's geometry (None: no object, as before issue #24).
    pub fn new(
        params: PlantParams,
        wind: Wind,
        seeds: [u64; 2],
        positions: [V3; 2],
        object: Option<Geometry>,
    ) -> Result<PairFlight, CoreError> {
        if positions.iter().flatten().any(|v| !v.is_finite()) {
            return Err(CoreError::InvalidInput("plant start position is not finite".into()));
        }
        let plants = [Plant::new(params.clone(), wind.clone(), seeds[0])?, Plant::new(params.clone(), wind, seeds[1])?];
        if let Some(g) = &object {
            if g.gripper_mass >= params.mass {
                return Err(CoreError::InvalidInput(format!(
                    "the gripper's mass {} kg is not less than the UAV's mass {} kg (which includes it)",
                    g.gripper_mass, params.mass
                )));
            }
        }
        let mut mech = Mechanics::new([params.mass; 2], positions);
        mech.floor = [params.landing_height; 2];
        Ok(PairFlight { plants, mech, geometry: object, joints: [Joint::Free; 2], history: Vec::new(), unconverged: 0 })
    }

    pub fn geometry(&self) -> Option<&Geometry> {
        self.geometry.as_ref()
    }

    pub fn plant(&self, u: usize) -> &Plant {
        &self.plants[u]
    }

    fn need_object(&self) -> Result<Geometry, CoreError> {
        self.geometry.ok_or_else(|| CoreError::InvalidInput("this flight has no object".into()))
    }

    fn empty_body(g: &Geometry) -> Body {
        Body {
            mass: g.mass,
            length: g.length,
            inertia: g.inertia,
            end_mass: [0.0; 2],
            drag: g.drag,
            rest_height: g.height,
            links: [None; 2],
            pinned: [None; 2],
            taut: [false; 2],
        }
    }

    /// Lays the object on the ground centred at `centre`, grip point 1 → 2 along `yaw` (radians).
    pub fn place_object(&mut self, centre: [f64; 2], yaw: f64) -> Result<(), CoreError> {
        let g = self.need_object()?;
        for u in 0..2 {
            self.let_go(u);
        }
        let half = [0.5 * g.length * yaw.cos(), 0.5 * g.length * yaw.sin()];
        let ends = [
            [centre[0] - half[0], centre[1] - half[1], g.height],
            [centre[0] + half[0], centre[1] + half[1], g.height],
        ];
        let mut body = Self::empty_body(&g);
        body.pinned = ends.map(Some);
        self.mech.pos[2] = ends[0];
        self.mech.pos[3] = ends[1];
        self.mech.vel[2] = [0.0; 3];
        self.mech.vel[3] = [0.0; 3];
        self.mech.body = Some(body);
        Ok(())
    }

    /// The object hanging from both grippers at rest in its static equilibrium below the UAVs (level between
    /// them, its strings taut), each UAV's controller settled on the load (the carry mission's start).
    pub fn hang_object(&mut self) -> Result<(), CoreError> {
        let g = self.need_object()?;
        let (p1, p2) = (self.mech.pos[0], self.mech.pos[1]);
        let d = (p2[0] - p1[0]).hypot(p2[1] - p1[1]);
        let hang = g.hang(d).ok_or_else(|| {
            CoreError::InvalidInput(format!(
                "the object (length {} m, strings {} m) cannot hang between UAVs {d:.3} m apart",
                g.length, g.string_length
            ))
        })?;
        let joints_free = self.joints.iter().all(|j| *j == Joint::Free);
        if !joints_free {
            return Err(CoreError::InvalidInput("hanging the object needs both joints free".into()));
        }
        let dir = if d > 0.0 { [(p2[0] - p1[0]) / d, (p2[1] - p1[1]) / d] } else { [1.0, 0.0] };
        let mid = [0.5 * (p1[0] + p2[0]), 0.5 * (p1[1] + p2[1]), 0.5 * (p1[2] + p2[2]) - hang.depth];
        let half = 0.5 * g.length;
        let ends = [
            [mid[0] - half * dir[0], mid[1] - half * dir[1], mid[2]],
            [mid[0] + half * dir[0], mid[1] + half * dir[1], mid[2]],
        ];
        let body = Body::held(&g, g.height, [true; 2]);
        self.mech.pos[2] = ends[0];
        self.mech.pos[3] = ends[1];
        self.mech.vel = [[0.0; 3]; 4];
        self.mech.body = Some(body);
        let m = self.plants[0].params.mass;
        self.mech.uav_mass = [m - g.gripper_mass; 2];
        for (u, e) in ends.iter().enumerate() {
            // The string pulls UAV u towards its grip point with the static tension; the thrust holds it.
            let p = self.mech.pos[u];
            let chord = [e[0] - p[0], e[1] - p[1], e[2] - p[2]];
            let len = (chord[0] * chord[0] + chord[1] * chord[1] + chord[2] * chord[2]).sqrt();
            let pull = chord.map(|c| hang.tension * c / len);
            // m (a + g ẑ) − (m − m_g) g ẑ + pull = 0
            let a = [-pull[0] / m, -pull[1] / m, -(pull[2] + g.gripper_mass * G) / m];
            self.plants[u].settle(a);
        }
        Ok(())
    }

    /// How far below its UAV's centre gripper u's magnets hang (string or locked link).
    pub fn hang_depth(&self, u: usize) -> f64 {
        match (&self.geometry, self.joints[u]) {
            (Some(g), Joint::Locked) => g.locked_length,
            (Some(g), Joint::Free) => g.string_length,
            (None, _) => 0.0,
        }
    }

    pub fn holding(&self, u: usize) -> bool {
        self.mech.body.as_ref().is_some_and(|b| b.links[u].is_some())
    }

    /// Do gripper u's magnets touch the object (its grip point u) now?
    pub fn touches(&self, u: usize) -> bool {
        if self.holding(u) {
            return true;
        }
        if self.mech.body.is_none() {
            return false;
        }
        let (p, e) = (self.mech.pos[u], self.mech.pos[2 + u]);
        (p[0] - e[0]).hypot(p[1] - e[1]) <= CAPTURE_RADIUS && p[2] - self.hang_depth(u) <= e[2] + CONTACT_TOLERANCE
    }

    /// The board switched gripper u's joint (locked: a rigid link); it applies when the gripper next takes hold.
    pub fn set_joint(&mut self, u: usize, locked: bool) {
        self.joints[u] = if locked { Joint::Locked } else { Joint::Free };
    }

    pub fn joint_locked(&self, u: usize) -> bool {
        self.joints[u] == Joint::Locked
    }

    /// Gripper u's magnets take hold of the object if they touch it; returns whether it holds now.
    pub fn attach(&mut self, u: usize) -> bool {
        if self.holding(u) {
            return true;
        }
        if !self.touches(u) {
            return false;
        }
        let Some(g) = self.geometry else { return false };
        let length = self.hang_depth(u);
        let joint = self.joints[u];
        let uav_velocity = self.mech.vel[u];
        let body = self.mech.body.as_mut().expect("touches() saw the object");
        // The gripper (moving with its UAV) joins the object: momentum kept, per axis B' v' = B v + m_g v_uav e_u.
        let (a, b, d) = body.mass_matrix();
        body.end_mass[u] = g.gripper_mass;
        body.links[u] = Some(Link { joint, length });
        body.taut[u] = false;
        let (na, nd) = (a + if u == 0 { g.gripper_mass } else { 0.0 }, d + if u == 1 { g.gripper_mass } else { 0.0 });
        let det = na * nd - b * b;
        for (k, w) in uav_velocity.iter().enumerate() {
            let (v1, v2) = (self.mech.vel[2][k], self.mech.vel[3][k]);
            let mut m1 = a * v1 + b * v2;
            let mut m2 = b * v1 + d * v2;
            if u == 0 {
                m1 += g.gripper_mass * w;
            } else {
                m2 += g.gripper_mass * w;
            }
            if body.pinned[0].is_some() && body.pinned[1].is_some() {
                continue; // lying on the ground: it stays at rest
            }
            self.mech.vel[2][k] = (nd * m1 - b * m2) / det;
            self.mech.vel[3][k] = (-b * m1 + na * m2) / det;
        }
        self.mech.uav_mass[u] -= g.gripper_mass;
        true
    }

    /// Gripper u lets go of the object (magnets off, or overpowered): its mass rejoins its UAV, momentum kept.
    pub fn let_go(&mut self, u: usize) {
        if !self.holding(u) {
            return;
        }
        let g = self.geometry.expect("holding implies an object");
        let body = self.mech.body.as_mut().expect("holding implies a body");
        body.links[u] = None;
        body.end_mass[u] = 0.0;
        body.taut[u] = false;
        let (mu, mg) = (self.mech.uav_mass[u], g.gripper_mass);
        let end = self.mech.vel[2 + u];
        for (v, e) in self.mech.vel[u].iter_mut().zip(end) {
            *v = (mu * *v + mg * e) / (mu + mg);
        }
        self.mech.uav_mass[u] = mu + mg;
    }

    /// Each UAV's floor: the surface under it plus its landing gear (a locked gripper is a rigid leg); over its
    /// grip point of an object lying on the ground, the object's top.
    fn update_floors(&mut self) {
        let landing = self.plants[0].params.landing_height;
        for u in 0..2 {
            let leg = if self.joints[u] == Joint::Locked { self.hang_depth(u) } else { 0.0 };
            let mut surface = 0.0;
            if let Some(b) = &self.mech.body {
                let (p, e) = (self.mech.pos[u], self.mech.pos[2 + u]);
                if b.pinned[u].is_some() && (p[0] - e[0]).hypot(p[1] - e[1]) <= CAPTURE_RADIUS {
                    surface = e[2];
                }
            }
            self.mech.floor[u] = surface + landing.max(leg);
        }
    }

    /// Flies `duration` seconds following `commands` (a stalled tracker keeps sending its last one: the
    /// controller goes on following it, feed-forward included, as an autopilot does with its last setpoint).
    pub fn step(&mut self, commands: &[Command; 2], duration: f64) -> Vec<Event> {
        let h0 = self.plants[0].params.integration_step;
        let steps = (duration / h0).round().max(1.0) as usize;
        let h = duration / steps as f64;
        self.update_floors();
        let start_end_velocity = [self.mech.vel[2], self.mech.vel[3]];
        let mut link_sum = [[0.0; 3]; 2];
        let mut slack_steps = [0usize; 2];
        let mut thrust_peak = [0.0f64; 2];
        for _ in 0..steps {
            let mut forces = [[0.0; 3]; 4];
            for u in 0..2 {
                let resting = self.mech.on_floor[u];
                let (p, v) = (self.mech.pos[u], self.mech.vel[u]);
                let f = self.plants[u].actuate(&commands[u], p, v, resting, h);
                forces[u] = [f[0], f[1], f[2] - self.mech.uav_mass[u] * G];
                let t = self.plants[u].thrust();
                let ratio = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt() / self.plants[u].max_thrust();
                thrust_peak[u] = thrust_peak[u].max(ratio);
            }
            // The object meets the mean of the air around the two UAVs (their gusts are each their own).
            let (a1, a2) = (self.plants[0].air(), self.plants[1].air());
            let air = [0.5 * (a1[0] + a2[0]), 0.5 * (a1[1] + a2[1]), 0.0];
            let body_forces = self.mech.body_forces(air);
            forces[2] = body_forces[0];
            forces[3] = body_forces[1];
            let out = self.mech.step(&forces, h);
            if out.unconverged {
                self.unconverged += 1;
            }
            for u in 0..2 {
                link_sum[u] = add(link_sum[u], out.link_on_uav[u]);
                if out.slack[u] {
                    slack_steps[u] += 1;
                }
            }
        }
        let n = steps as f64;
        let link_force = link_sum.map(|f| f.map(|c| c / n));
        let mut events = Vec::new();
        let mut magnet = [0.0; 2];
        if let Some(g) = self.geometry {
            for u in 0..2 {
                if !self.holding(u) {
                    continue;
                }
                // The magnets hold the gripper to the object: F = −(link on UAV) − m_g (g ẑ + the grip point's
                // mean acceleration).
                let acc: V3 = [0, 1, 2].map(|k| (self.mech.vel[2 + u][k] - start_end_velocity[u][k]) / duration);
                let f: V3 =
                    [0, 1, 2].map(|k| -link_force[u][k] - g.gripper_mass * (acc[k] + if k == 2 { G } else { 0.0 }));
                magnet[u] = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
                if magnet[u] > g.holding_force {
                    events.push(Event::Dropped { uav: u, force: magnet[u] });
                }
            }
            for e in &events {
                let Event::Dropped { uav, .. } = *e;
                self.let_go(uav);
            }
        }
        self.record(commands, thrust_peak, link_force, slack_steps.map(|s| s as f64 / n), magnet);
        events
    }

    fn record(
        &mut self,
        commands: &[Command; 2],
        thrust: [f64; 2],
        link_force: [V3; 2],
        slack: [f64; 2],
        magnet: [f64; 2],
    ) {
        let mut uav = [[0.0; 9]; 2];
        let mut command = [[0.0; 9]; 2];
        for u in 0..2 {
            uav[u][0..3].copy_from_slice(&self.mech.pos[u]);
            uav[u][3..6].copy_from_slice(&self.mech.vel[u]);
            uav[u][6..9].copy_from_slice(&self.plants[u].acceleration);
            command[u][0..3].copy_from_slice(&commands[u].position);
            command[u][3..6].copy_from_slice(&commands[u].velocity);
            command[u][6..9].copy_from_slice(&commands[u].acceleration);
        }
        let holding = [self.holding(0), self.holding(1)];
        let mut object = [f64::NAN; 12];
        let mut grounded = [false; 2];
        if let Some(b) = &self.mech.body {
            object[0..3].copy_from_slice(&self.mech.pos[2]);
            object[3..6].copy_from_slice(&self.mech.pos[3]);
            object[6..9].copy_from_slice(&self.mech.vel[2]);
            object[9..12].copy_from_slice(&self.mech.vel[3]);
            grounded = [b.pinned[0].is_some(), b.pinned[1].is_some()];
        }
        let swing = if holding[0] && holding[1] {
            swing_angle(self.mech.pos[0], self.mech.pos[1], self.mech.centre())
        } else {
            f64::NAN
        };
        let link_force = [0, 1].map(|u| if holding[u] { link_force[u] } else { [0.0; 3] });
        let slack = [0, 1].map(|u| if holding[u] { slack[u] } else { 0.0 });
        self.history.push(Sample { uav, command, thrust, link_force, slack, holding, magnet, object, swing, grounded });
    }
}
