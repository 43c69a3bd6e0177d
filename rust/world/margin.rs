//! The clearance margin a world keeps (the map's `flight.clearance_margin`): every configuration check and every
//! motion check of a world with a margin asks for at least `margin(q)` metres between every part of the pair
//! (both UAV discs and the object rectangle) and every obstacle or border edge, exactly (`World::pair_distance`
//! where the clearance lattice cannot decide).
//!
//! The margin is the map's `base` everywhere except near the narrowed places (`Zone`s), where a passage or a
//! tight start or goal leaves less room: there it is the zone's own `margin`, rising again at `ZONE_SLOPE` metres
//! per metre as the pair moves away from the zone. So `margin(q)` is Lipschitz in the pair's position with
//! constant `ZONE_SLOPE` (with zones; 0 without), which conservative advancement accounts for: at a
//! configuration `δ` farther than its margin from everything, no point of the pair can come within the margin
//! before the pair has moved `δ / (1 + slope)`.

use super::spec::{length, Config};

/// How fast the margin rises away from a narrowed place (metres of margin per metre of the pair's motion).
pub const ZONE_SLOPE: f64 = 0.5;

/// Metres the curve (smoothing, blending, timing) keeps beyond the clearance margin, so that the straight lines
/// between the exported samples keep the margin (or, on a map without one, touch nothing): a chord between
/// samples 0.2 s apart at 1 m/s cuts at most a few millimetres off the curve (measured: 8.7 mm at most on the
/// shipped and held-out maps without it). The one definition (`_core.CHORD_ALLOWANCE`).
pub const CHORD_ALLOWANCE: f64 = 0.01;

/// A narrowed place: within `radius` of `point` (measured to the segment between the UAV centres) the margin is
/// `margin` (below the world's base margin), rising at `ZONE_SLOPE` beyond.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Zone {
    pub point: [f64; 2],
    pub radius: f64,
    pub margin: f64,
}

/// A world's margin: `base` metres, less at the narrowed places.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Margin {
    pub base: f64,
    pub zones: Vec<Zone>,
}

impl Margin {
    /// The margin at configuration `q` (metres, never negative).
    pub fn at(&self, q: &Config) -> f64 {
        let mut m = self.base;
        for z in &self.zones {
            if z.margin >= m {
                continue;
            }
            let reach = (segment_distance(z.point, q) - z.radius).max(0.0);
            m = m.min(z.margin + ZONE_SLOPE * reach);
        }
        m.max(0.0)
    }

    /// How fast the margin can change per metre the pair moves: `ZONE_SLOPE` with zones, 0 without (or at 0).
    pub fn slope(&self) -> f64 {
        if self.zones.is_empty() || self.is_zero() {
            0.0
        } else {
            ZONE_SLOPE
        }
    }

    /// Whether the margin is 0 everywhere (the plain SPEC §1 checks).
    pub fn is_zero(&self) -> bool {
        self.base <= 0.0
    }
}

/// Metres from `p` to the segment between the UAV centres of `q`.
fn segment_distance(p: [f64; 2], q: &Config) -> f64 {
    let (ax, ay, bx, by) = (q[0], q[1], q[2], q[3]);
    let (dx, dy) = (bx - ax, by - ay);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 { (((p[0] - ax) * dx + (p[1] - ay) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    length(p[0] - (ax + t * dx), p[1] - (ay + t * dy))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_margin_is_the_base_away_from_zones_and_rises_at_the_slope() {
        let m = Margin { base: 0.1, zones: vec![Zone { point: [0.0, 0.0], radius: 1.0, margin: 0.02 }] };
        assert_eq!(m.at(&[-1.0, 0.0, 1.0, 0.0]), 0.02);
        assert_eq!(m.at(&[-1.0, 1.1, 1.0, 1.1]), 0.02 + ZONE_SLOPE * (1.1 - 1.0));
        assert_eq!(m.at(&[-1.0, 5.0, 1.0, 5.0]), 0.1);
        assert_eq!(Margin::default().at(&[0.0, 0.0, 1.0, 0.0]), 0.0);
        assert_eq!(m.slope(), ZONE_SLOPE);
    }
}
