//! The mechanics of the pair and the object: two UAVs (point masses driven by their thrust), the object's two
//! grip points (a rigid bar: a 2 × 2 mass matrix per axis), and the constraints between them, integrated with
//! RATTLE (velocity Verlet with holonomic constraints; Andersen 1983, Leimkuhler & Skeel 1994).
//!
//! Coordinates: UAV 1, UAV 2, grip point 1, grip point 2 (3-D each). The bar's kinetic energy in its grip
//! points g₁, g₂ (its centre c = (g₁ + g₂)/2 its centre of mass, L = |g₂ − g₁|): ½ m |ċ|² + ½ (I / L²) |ġ₂ − ġ₁|²
//! with I its moment of inertia about c across its length, plus ½ e_i |ġ_i|² for a gripper of mass e_i holding
//! grip point i: T = ½ Σ_axes vᵀ B v, B = [[m/4 + I/L² + e₁, m/4 − I/L²], [m/4 − I/L², m/4 + I/L² + e₂]] (for a
//! uniform thin bar, I = mL²/12: [[m/3, m/6], [m/6, m/3]]). Its rotation about its own axis carries no energy.
//!
//! Constraints (rows, each `c(x) = 0` while active; force −∇c·λ):
//! - the bar: |g₂ − g₁| = L;
//! - a gripper with a free joint: its string |p_u − g_u| ≤ s (unilateral: taut or slack; the tension λ ≥ 0);
//! - a gripper with a locked joint: g_u = p_u − h ẑ (a rigid link, 3 rows);
//! - a grip point on the ground: it stays where it touched down (3 rows, sticking), lifted when the ground
//!   would have to pull it down;
//! - a UAV on its floor: p_z ≥ floor (unilateral).
//!
//! A step: half a kick with the forces, a drift, the positions projected onto the active constraints (SHAKE,
//! Newton on the multipliers), the second half-kick, the velocities projected onto the constraints' tangent
//! space. An inactive unilateral constraint found violated after the drift becomes active: the projection is a
//! perfectly inelastic impact (the relative velocity along the string is removed, as RotorTM's slack-to-taut
//! collision does), so a slack → taut transition never gains energy. An active one whose multiplier turns
//! negative (a string that would push, a ground that would pull) is released. Without impacts and with
//! conservative forces RATTLE is symplectic: the energy error stays bounded, O(h²), and does not drift.

use super::load::Geometry;
pub use super::load::G;

pub type V3 = [f64; 3];

/// UAV 1, UAV 2, grip point 1, grip point 2.
pub const COORDS: usize = 4;
const ROWS: usize = 16;
const POSITION_TOLERANCE: f64 = 1e-10;
const NEWTON_ITERATIONS: usize = 30;
const ACTIVE_SET_PASSES: usize = 8;

/// How a holding gripper hangs below its UAV.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Joint {
    /// On its string through the free joint (thesis §4.3).
    Free,
    /// The string wound up, the cone in its tube: a rigid link.
    Locked,
}

/// Gripper u holding grip point u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    pub joint: Joint,
    /// The string's length (free) or the UAV-centre-to-magnet distance (locked).
    pub length: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Row {
    Bar,
    String(usize),
    Lock(usize, usize),
    Pin(usize, usize),
    Floor(usize),
}

impl Row {
    fn unilateral(self) -> bool {
        matches!(self, Row::String(_) | Row::Floor(_) | Row::Pin(_, 2))
    }
}

/// The bar and what it rests on.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub mass: f64,
    pub length: f64,
    /// About its centre, across its length (kg·m²).
    pub inertia: f64,
    /// A holding gripper's mass at each grip point (0 when that gripper does not hold it).
    pub end_mass: [f64; 2],
    /// Linear drag per unit mass (1/s).
    pub drag: f64,
    /// The grip points' height when the object lies on the ground.
    pub rest_height: f64,
    /// Gripper u's link to grip point u, None when it does not hold it.
    pub links: [Option<Link>; 2],
    /// Where each grip point touched the ground, None while it is off the ground.
    pub pinned: [Option<V3>; 2],
    /// Each free-joint string taut now.
    pub taut: [bool; 2],
}

impl Body {
    /// The object of `g` held by both grippers on free strings of its string length, each gripper's mass at its
    /// grip point, off the ground; `rest_height`: its grip points' height when it lies on the ground; `taut`:
    /// each string taut now (`Mechanics::strings_at_length`).
    pub fn held(g: &Geometry, rest_height: f64, taut: [bool; 2]) -> Body {
        Body {
            mass: g.mass,
            length: g.length,
            inertia: g.inertia,
            end_mass: [g.gripper_mass; 2],
            drag: g.drag,
            rest_height,
            links: [Some(Link { joint: Joint::Free, length: g.string_length }); 2],
            pinned: [None; 2],
            taut,
        }
    }

    /// The per-axis mass matrix B of the grip points: (B₁₁, B₁₂, B₂₂).
    pub fn mass_matrix(&self) -> (f64, f64, f64) {
        let (quarter, spin) = (0.25 * self.mass, self.inertia / (self.length * self.length));
        (quarter + spin + self.end_mass[0], quarter - spin, quarter + spin + self.end_mass[1])
    }

    /// The inverse of B.
    fn inverse_mass(&self) -> [[f64; 2]; 2] {
        let (a, b, d) = self.mass_matrix();
        let det = a * d - b * b;
        [[d / det, -b / det], [-b / det, a / det]]
    }

    /// The weight at each grip point (N): half the bar's and its gripper's.
    pub fn end_weight(&self, i: usize) -> f64 {
        (0.5 * self.mass + self.end_mass[i]) * G
    }

    pub fn total_mass(&self) -> f64 {
        self.mass + self.end_mass[0] + self.end_mass[1]
    }
}

/// What one step's constraints did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepForces {
    /// The force each gripper's link exerts on its UAV (N), the step's mean: −(its pull on the object).
    pub link_on_uav: [V3; 2],
    /// Each string slack (a free joint holding the object, not taut) at the end of the step.
    pub slack: [bool; 2],
    /// Newton iterations of the position projection (all passes).
    pub iterations: usize,
    /// The projection stopped at its iteration cap above the tolerance.
    pub unconverged: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Mechanics {
    pub pos: [V3; COORDS],
    pub vel: [V3; COORDS],
    /// Each UAV's mass as it flies now (its gripper included while the gripper holds nothing).
    pub uav_mass: [f64; 2],
    /// Each UAV's lowest altitude.
    pub floor: [f64; 2],
    pub on_floor: [bool; 2],
    pub body: Option<Body>,
}

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

type Grad = [V3; COORDS];

fn unit(k: usize) -> V3 {
    let mut e = [0.0; 3];
    e[k] = 1.0;
    e
}

/// Solves the m × m system `a x = b` in place (Gaussian elimination, partial pivoting). A pivot that vanishes
/// against the matrix's scale marks a redundant row: its unknown is left 0.
fn solve(a: &mut [[f64; ROWS]; ROWS], b: &mut [f64; ROWS], m: usize) -> [f64; ROWS] {
    let scale = (0..m).map(|i| a[i][i].abs()).fold(0.0, f64::max).max(1e-300);
    let mut pivot_of = [usize::MAX; ROWS];
    let mut used = [false; ROWS];
    for col in 0..m {
        let mut best = None;
        let mut size = 1e-12 * scale;
        for r in 0..m {
            if !used[r] && a[r][col].abs() > size {
                size = a[r][col].abs();
                best = Some(r);
            }
        }
        let Some(p) = best else { continue };
        used[p] = true;
        pivot_of[col] = p;
        for r in 0..m {
            if r != p && a[r][col] != 0.0 {
                let f = a[r][col] / a[p][col];
                let pivot_row = a[p];
                for (x, y) in a[r][col..m].iter_mut().zip(&pivot_row[col..m]) {
                    *x -= f * y;
                }
                b[r] -= f * b[p];
            }
        }
    }
    let mut x = [0.0; ROWS];
    for col in 0..m {
        let p = pivot_of[col];
        if p != usize::MAX {
            x[col] = b[p] / a[p][col];
        }
    }
    x
}

impl Mechanics {
    /// Two UAVs at rest, no object.
    pub fn new(uav_mass: [f64; 2], positions: [V3; 2]) -> Mechanics {
        Mechanics {
            pos: [positions[0], positions[1], [0.0; 3], [0.0; 3]],
            vel: [[0.0; 3]; COORDS],
            uav_mass,
            floor: [f64::NEG_INFINITY; 2],
            on_floor: [false; 2],
            body: None,
        }
    }

    /// Centre of the object (the midpoint of its grip points).
    pub fn centre(&self) -> V3 {
        let (a, b) = (self.pos[2], self.pos[3]);
        [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])]
    }

    /// Kinetic plus gravitational potential energy of everything (J; the thrust's work is external).
    pub fn energy(&self) -> f64 {
        let mut e = 0.0;
        for u in 0..2 {
            e += self.uav_mass[u] * (0.5 * dot(self.vel[u], self.vel[u]) + G * self.pos[u][2]);
        }
        if let Some(b) = &self.body {
            let (m1, m12, m2) = b.mass_matrix();
            for k in 0..3 {
                let (v1, v2) = (self.vel[2][k], self.vel[3][k]);
                e += 0.5 * (m1 * v1 * v1 + 2.0 * m12 * v1 * v2 + m2 * v2 * v2);
            }
            e += b.end_weight(0) * self.pos[2][2] + b.end_weight(1) * self.pos[3][2];
        }
        e
    }

    /// `W f`: generalized forces to accelerations (the inverse mass matrix).
    fn inverse_mass_times(&self, f: &Grad) -> Grad {
        let mut out = [[0.0; 3]; COORDS];
        for u in 0..2 {
            for k in 0..3 {
                out[u][k] = f[u][k] / self.uav_mass[u];
            }
        }
        if let Some(b) = &self.body {
            let w = b.inverse_mass();
            for k in 0..3 {
                out[2][k] = w[0][0] * f[2][k] + w[0][1] * f[3][k];
                out[3][k] = w[1][0] * f[2][k] + w[1][1] * f[3][k];
            }
        }
        out
    }

    fn value(&self, row: Row, x: &[V3; COORDS]) -> f64 {
        let b = self.body.as_ref();
        match row {
            Row::Bar => {
                let l = b.map_or(1.0, |b| b.length);
                let r = sub(x[3], x[2]);
                (dot(r, r) - l * l) / (2.0 * l)
            }
            Row::String(u) => {
                let s = b.and_then(|b| b.links[u]).map_or(1.0, |l| l.length);
                let d = sub(x[u], x[2 + u]);
                (dot(d, d) - s * s) / (2.0 * s)
            }
            Row::Lock(u, k) => {
                let h = b.and_then(|b| b.links[u]).map_or(0.0, |l| l.length);
                x[2 + u][k] - x[u][k] + if k == 2 { h } else { 0.0 }
            }
            Row::Pin(i, k) => {
                let p = b.and_then(|b| b.pinned[i]).unwrap_or([0.0; 3]);
                if k == 2 {
                    p[2] - x[2 + i][2]
                } else {
                    x[2 + i][k] - p[k]
                }
            }
            Row::Floor(u) => self.floor[u] - x[u][2],
        }
    }

    fn grad(&self, row: Row, x: &[V3; COORDS]) -> Grad {
        let mut g = [[0.0; 3]; COORDS];
        let b = self.body.as_ref();
        match row {
            Row::Bar => {
                let l = b.map_or(1.0, |b| b.length);
                let r = sub(x[3], x[2]);
                for k in 0..3 {
                    g[3][k] = r[k] / l;
                    g[2][k] = -r[k] / l;
                }
            }
            Row::String(u) => {
                let s = b.and_then(|b| b.links[u]).map_or(1.0, |l| l.length);
                let d = sub(x[u], x[2 + u]);
                for k in 0..3 {
                    g[u][k] = d[k] / s;
                    g[2 + u][k] = -d[k] / s;
                }
            }
            Row::Lock(u, k) => {
                g[2 + u][k] = 1.0;
                g[u][k] = -1.0;
            }
            Row::Pin(i, k) => g[2 + i] = if k == 2 { [0.0, 0.0, -1.0] } else { unit(k) },
            Row::Floor(u) => g[u][2] = -1.0,
        }
        g
    }

    /// The rows active now (from the stored taut / pinned / floor states).
    fn active_rows(&self) -> Vec<Row> {
        let mut rows = Vec::with_capacity(ROWS);
        for u in 0..2 {
            if self.on_floor[u] {
                rows.push(Row::Floor(u));
            }
        }
        if let Some(b) = &self.body {
            let both_pinned = b.pinned[0].is_some() && b.pinned[1].is_some();
            if !both_pinned {
                rows.push(Row::Bar); // two pinned grip points already fix the bar's length
            }
            for u in 0..2 {
                match b.links[u] {
                    Some(Link { joint: Joint::Free, .. }) if b.taut[u] => rows.push(Row::String(u)),
                    Some(Link { joint: Joint::Locked, .. }) => rows.extend((0..3).map(|k| Row::Lock(u, k))),
                    _ => {}
                }
                if b.pinned[u].is_some() {
                    rows.extend((0..3).map(|k| Row::Pin(u, k)));
                }
            }
        }
        rows
    }

    /// Positions projected onto `rows` from the drift `predicted` (SHAKE). Returns them and the multipliers
    /// `Λ` (the correction is −W Σ ∇c_k(x_n) Λ_k), and the Newton iterations used.
    fn project_positions(&self, rows: &[Row], predicted: &[V3; COORDS]) -> ([V3; COORDS], [f64; ROWS], usize, bool) {
        let m = rows.len();
        let mut lambda = [0.0; ROWS];
        let mut x = *predicted;
        if m == 0 {
            return (x, lambda, 0, false);
        }
        let start: Vec<Grad> = rows.iter().map(|&r| self.inverse_mass_times(&self.grad(r, &self.pos))).collect();
        for it in 0..NEWTON_ITERATIONS {
            let mut c = [0.0; ROWS];
            let mut worst: f64 = 0.0;
            for (k, &r) in rows.iter().enumerate() {
                c[k] = self.value(r, &x);
                worst = worst.max(c[k].abs());
            }
            if worst < POSITION_TOLERANCE {
                return (x, lambda, it, false);
            }
            let mut j = [[0.0; ROWS]; ROWS];
            for (k, &r) in rows.iter().enumerate() {
                let g = self.grad(r, &x);
                for (l, wg) in start.iter().enumerate() {
                    j[k][l] = (0..COORDS).map(|q| dot(g[q], wg[q])).sum();
                }
            }
            let step = solve(&mut j, &mut c, m);
            for l in 0..m {
                lambda[l] += step[l];
            }
            x = *predicted;
            for (l, wg) in start.iter().enumerate() {
                for q in 0..COORDS {
                    for k in 0..3 {
                        x[q][k] -= wg[q][k] * lambda[l];
                    }
                }
            }
        }
        (x, lambda, NEWTON_ITERATIONS, true)
    }

    /// Velocities projected onto the tangent space of `rows` at `x`: returns them and the multipliers `μ̃`
    /// (the correction is −W Σ ∇c_k(x) μ̃_k).
    fn project_velocities(&self, rows: &[Row], x: &[V3; COORDS], v: &[V3; COORDS]) -> ([V3; COORDS], [f64; ROWS]) {
        let m = rows.len();
        let mut out = *v;
        if m == 0 {
            return (out, [0.0; ROWS]);
        }
        let grads: Vec<Grad> = rows.iter().map(|&r| self.grad(r, x)).collect();
        let wgs: Vec<Grad> = grads.iter().map(|g| self.inverse_mass_times(g)).collect();
        let mut k_mat = [[0.0; ROWS]; ROWS];
        let mut b = [0.0; ROWS];
        for k in 0..m {
            b[k] = (0..COORDS).map(|q| dot(grads[k][q], v[q])).sum();
            for l in 0..m {
                k_mat[k][l] = (0..COORDS).map(|q| dot(grads[k][q], wgs[l][q])).sum();
            }
        }
        let mu = solve(&mut k_mat, &mut b, m);
        for (l, wg) in wgs.iter().enumerate() {
            for q in 0..COORDS {
                for k in 0..3 {
                    out[q][k] -= wg[q][k] * mu[l];
                }
            }
        }
        (out, mu)
    }

    /// Sets the stored state of a unilateral row (and a new pin's contact point).
    fn set_active(&mut self, row: Row, on: bool) {
        match row {
            Row::String(u) => {
                if let Some(b) = &mut self.body {
                    b.taut[u] = on;
                }
            }
            Row::Floor(u) => self.on_floor[u] = on,
            Row::Pin(i, _) => {
                let here = self.pos[2 + i];
                if let Some(b) = &mut self.body {
                    b.pinned[i] = if on { Some([here[0], here[1], b.rest_height]) } else { None };
                }
            }
            _ => {}
        }
    }

    /// The unilateral rows that are inactive now but could become active.
    fn candidates(&self) -> Vec<Row> {
        let mut out = Vec::new();
        for u in 0..2 {
            if !self.on_floor[u] && self.floor[u].is_finite() {
                out.push(Row::Floor(u));
            }
        }
        if let Some(b) = &self.body {
            for u in 0..2 {
                if matches!(b.links[u], Some(Link { joint: Joint::Free, .. })) && !b.taut[u] {
                    out.push(Row::String(u));
                }
                if b.pinned[u].is_none() {
                    out.push(Row::Pin(u, 2));
                }
            }
        }
        out
    }

    /// The value a candidate row would have at `x` (a pin's: the grip point below its rest height).
    fn violation(&self, row: Row, x: &[V3; COORDS]) -> f64 {
        match row {
            Row::Pin(i, _) => self.body.as_ref().map_or(f64::NEG_INFINITY, |b| b.rest_height - x[2 + i][2]),
            _ => self.value(row, x),
        }
    }

    /// One step of `h` seconds under the generalized `forces` (N, per coordinate; gravity and thrust
    /// included, constant over the step).
    pub fn step(&mut self, forces: &Grad, h: f64) -> StepForces {
        let accel = self.inverse_mass_times(forces);
        let mut predicted = self.pos;
        for q in 0..COORDS {
            for k in 0..3 {
                predicted[q][k] += h * self.vel[q][k] + 0.5 * h * h * accel[q][k];
            }
        }
        let mut iterations = 0;
        let mut unconverged = false;
        let mut rows;
        let mut x;
        let mut lambda;
        let mut pass = 0;
        loop {
            rows = self.active_rows();
            let (px, pl, it, bad) = self.project_positions(&rows, &predicted);
            x = px;
            lambda = pl;
            iterations += it;
            unconverged |= bad;
            pass += 1;
            if pass >= ACTIVE_SET_PASSES {
                break;
            }
            // A new contact or a string pulled taut: activate it and project again.
            let violated: Vec<Row> =
                self.candidates().into_iter().filter(|&r| self.violation(r, &x) > POSITION_TOLERANCE).collect();
            if !violated.is_empty() {
                for r in violated {
                    self.set_active(r, true);
                }
                continue;
            }
            // A string that would push, a ground or floor that would pull: release it.
            let wrong: Vec<Row> =
                rows.iter().enumerate().filter(|(k, r)| r.unilateral() && lambda[*k] < 0.0).map(|(_, &r)| r).collect();
            if wrong.is_empty() {
                break;
            }
            for r in wrong {
                self.set_active(r, false);
            }
        }
        let mut half = [[0.0; 3]; COORDS];
        for q in 0..COORDS {
            for k in 0..3 {
                half[q][k] = (x[q][k] - self.pos[q][k]) / h + 0.5 * h * accel[q][k];
            }
        }
        let (mut v, mut mu) = self.project_velocities(&rows, &x, &half);
        // Separating along an active unilateral row (the string shortening, lifting off): release it.
        let separating: Vec<Row> =
            rows.iter().enumerate().filter(|(k, r)| r.unilateral() && mu[*k] < 0.0).map(|(_, &r)| r).collect();
        if !separating.is_empty() {
            for r in &separating {
                self.set_active(*r, false);
            }
            let kept: Vec<Row> = rows.iter().copied().filter(|r| !separating.contains(r)).collect();
            let (v2, mu2) = self.project_velocities(&kept, &x, &half);
            v = v2;
            let mut full = [0.0; ROWS];
            let mut j = 0;
            for (k, r) in rows.iter().enumerate() {
                if !separating.contains(r) {
                    full[k] = mu2[j];
                    j += 1;
                }
            }
            mu = full;
        }
        // The links' mean force on the UAVs over the step: −∇_p c · (λ at the start + μ at the end) / 2.
        let start_grads: Vec<Grad> = rows.iter().map(|&r| self.grad(r, &self.pos)).collect();
        let end_grads: Vec<Grad> = rows.iter().map(|&r| self.grad(r, &x)).collect();
        let mut link_on_uav = [[0.0; 3]; 2];
        for (k, &r) in rows.iter().enumerate() {
            let u = match r {
                Row::String(u) | Row::Lock(u, _) => u,
                _ => continue,
            };
            let lam = 2.0 * lambda[k] / (h * h);
            let m = 2.0 * mu[k] / h;
            for c in 0..3 {
                link_on_uav[u][c] -= 0.5 * (start_grads[k][u][c] * lam + end_grads[k][u][c] * m);
            }
        }
        self.pos = x;
        self.vel = v;
        let slack = match &self.body {
            Some(b) => [0, 1].map(|u| matches!(b.links[u], Some(Link { joint: Joint::Free, .. })) && !b.taut[u]),
            None => [false; 2],
        };
        StepForces { link_on_uav, slack, iterations, unconverged }
    }

    /// The generalized forces on the grip points: gravity, and drag against `air`.
    pub fn body_forces(&self, air: V3) -> [V3; 2] {
        let mut out = [[0.0; 3]; 2];
        if let Some(b) = &self.body {
            for (i, f) in out.iter_mut().enumerate() {
                let w = 0.5 * b.mass + b.end_mass[i];
                for k in 0..3 {
                    f[k] = -w * b.drag * (self.vel[2 + i][k] - air[k]);
                }
                f[2] -= b.end_weight(i);
            }
        }
        out
    }

    /// The distance between UAV u and its grip point (the string's chord).
    pub fn chord(&self, u: usize) -> f64 {
        norm(sub(self.pos[u], self.pos[2 + u]))
    }

    /// Whether each UAV's string of `length` is taut at the present positions: its chord at the length (to 1 nm).
    pub fn strings_at_length(&self, length: f64) -> [bool; 2] {
        [0, 1].map(|u| self.chord(u) >= length - 1e-9)
    }
}
