//! Test fixtures of the world's and the grid's tests, written once: the shipped maps' formation and an
//! axis-aligned rectangle.

use super::Formation;

/// The formation of the shipped maps: ideal 3 m in 2.2-3.4 m, UAV radius 0.5 m, object 0.4 m wide.
pub(crate) const FORMATION: Formation =
    Formation { ideal_distance: 3.0, min_distance: 2.2, max_distance: 3.4, uav_radius: 0.5, object_width: 0.4 };

/// The rectangle `[x0, x1] × [y0, y1]`, counter-clockwise from its lower left corner.
pub(crate) fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}
