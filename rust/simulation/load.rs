//! The carried object (thesis §4.2–4.3, §6.3.1): a rigid bar whose two grip points hang from the two grippers,
//! each gripper on a string below its UAV through a free joint (or locked: a rigid link of `locked_length`).
//! Here: its parameters, the defaults derived from the map's formation, the statics of the symmetric hang, and
//! the swing angle; the dynamics are `super::mechanics`.
//!
//! **Derived defaults** (documented in docs/simulation.md, "The object"): the bar is as long as the formation's
//! `min_distance`, so at the closest allowed distance the strings hang vertical and pull the UAVs neither apart
//! nor together (the least stretched state); the strings are as long as makes them `max_string_angle_deg` (60°)
//! from the vertical at `max_distance`, where each string carries the object's whole weight (twice its hanging
//! share). Between the two, at the ideal distance, the pair holds the object stretched: the strings lean out and
//! the tension between the UAVs keeps the bar from swinging along its axis (§6.3.1).

use crate::params::{typed_params, Range};
use crate::CoreError;

pub const G: f64 = 9.81;

typed_params! {
    /// The object and the grippers holding it; `Default` gives the documented defaults.
    pub struct LoadParams("object parameter") {
        /// Mass of the object, the grippers not included (kg).
        mass: f64 = 1.5, Range::above(0.0);
        /// Distance between the object's two grip points (the bar's length, m); None: the formation's
        /// min_distance.
        length: Option<f64> = None, Range::above(0.0);
        /// Length of each string from its UAV's centre to the gripper's magnet face (m); None: derived from the
        /// formation (the strings `max_string_angle_deg` from the vertical at max_distance).
        string_length: Option<f64> = None, Range::above(0.0);
        /// The object's moment of inertia about its centre, across its length (kg·m²); None: a uniform thin bar,
        /// mass · length² / 12.
        inertia: Option<f64> = None, Range::above(0.0);
        /// The object's thickness: lying on the ground, its top (the grip points) is this high (m).
        height: f64 = 0.10, Range::above(0.0);
        /// Each gripper's mass (thesis §4.2: 200 g); it moves with the object while its magnets hold it.
        gripper_mass: f64 = 0.2, Range::at_least(0.0);
        /// The pull a gripper's magnets hold (thesis §4.2: 50 N); more and the object comes off that gripper.
        holding_force: f64 = 50.0, Range::above(0.0);
        /// UAV centre to magnet face with the joint locked (the string wound up, thesis Fig 4.7; m).
        locked_length: f64 = 0.15, Range::above(0.0);
        /// String angle from the vertical at max_distance that the derived string length gives (degrees).
        max_string_angle_deg: f64 = 60.0, Range::closed(1.0, 89.0);
        /// Linear air drag per unit mass on the object (1/s); 0: none.
        drag: f64 = 0.0, Range::at_least(0.0);
    }
}

/// The three distances of the map's formation (SPEC §1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Formation {
    pub ideal: f64,
    pub min: f64,
    pub max: f64,
}

/// The object with every length decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    pub mass: f64,
    pub length: f64,
    /// About its centre, across its length (kg·m²).
    pub inertia: f64,
    pub string_length: f64,
    pub height: f64,
    pub gripper_mass: f64,
    pub holding_force: f64,
    pub locked_length: f64,
    pub drag: f64,
}

/// The symmetric hang at one UAV distance: both UAVs at one height, the bar level between them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hang {
    /// Each string's angle from the vertical, positive leaning out (degrees).
    pub angle_deg: f64,
    /// The grip points' depth below the UAVs' centres (m).
    pub depth: f64,
    /// Each string's tension (N).
    pub tension: f64,
    /// Each string's horizontal pull on its UAV towards the other (N; negative: apart).
    pub inward_pull: f64,
    /// Each string's vertical pull on its UAV (N): half the hanging weight.
    pub vertical_pull: f64,
}

impl LoadParams {
    /// Every length decided: the given ones, the rest derived from `formation`. Refused: a derived string for a
    /// bar not shorter than max_distance, and an object whose strings cannot span the ideal distance.
    pub fn geometry(&self, formation: &Formation) -> Result<Geometry, CoreError> {
        self.validate()?;
        let f = formation;
        if !(f.min > 0.0 && f.min <= f.ideal && f.ideal <= f.max && f.max.is_finite()) {
            return Err(CoreError::InvalidInput(format!(
                "formation distances must satisfy 0 < min <= ideal <= max, got {} / {} / {}",
                f.min, f.ideal, f.max
            )));
        }
        let length = self.length.unwrap_or(f.min);
        let string_length = match self.string_length {
            Some(s) => s,
            None => {
                if length >= f.max {
                    return Err(CoreError::InvalidInput(format!(
                        "the object's length {length} m is not shorter than max_distance {} m: give its string_length",
                        f.max
                    )));
                }
                (f.max - length) / (2.0 * self.max_string_angle_deg.to_radians().sin())
            }
        };
        let reach = length + 2.0 * string_length;
        if reach <= f.ideal {
            return Err(CoreError::InvalidInput(format!(
                "the object cannot hang at the ideal distance {} m: length + 2 x string_length = {reach:.3} m",
                f.ideal
            )));
        }
        Ok(Geometry {
            mass: self.mass,
            length,
            inertia: self.inertia.unwrap_or(self.mass * length * length / 12.0),
            string_length,
            height: self.height,
            gripper_mass: self.gripper_mass,
            holding_force: self.holding_force,
            locked_length: self.locked_length,
            drag: self.drag,
        })
    }
}

impl Geometry {
    /// The hanging mass: the object and both grippers.
    pub fn hanging_mass(&self) -> f64 {
        self.mass + 2.0 * self.gripper_mass
    }

    /// The static symmetric hang at UAV distance `distance`; None when the strings cannot span it.
    pub fn hang(&self, distance: f64) -> Option<Hang> {
        let sin = (distance - self.length) / (2.0 * self.string_length);
        if sin.is_nan() || sin.abs() >= 1.0 {
            return None;
        }
        let cos = (1.0 - sin * sin).sqrt();
        let vertical = 0.5 * self.hanging_mass() * G;
        Some(Hang {
            angle_deg: sin.asin().to_degrees(),
            depth: self.string_length * cos,
            tension: vertical / cos,
            inward_pull: vertical * sin / cos,
            vertical_pull: vertical,
        })
    }
}

/// The object's swing: the angle between the vertical and the line from the UAVs' midpoint down to the object's
/// centre (degrees, 0 when it hangs straight below them).
pub fn swing_angle(uav1: [f64; 3], uav2: [f64; 3], centre: [f64; 3]) -> f64 {
    let d = [
        centre[0] - 0.5 * (uav1[0] + uav2[0]),
        centre[1] - 0.5 * (uav1[1] + uav2[1]),
        centre[2] - 0.5 * (uav1[2] + uav2[2]),
    ];
    d[0].hypot(d[1]).atan2(-d[2]).to_degrees()
}
