//! The map as the world takes it (`WorldSpec`: border, obstacles, formation), the pair's configuration, and
//! the checks and exact convex decomposition every world is built from (polygon maps in `World::new`, grid
//! maps' extra obstacles in `World::from_grid`).

use nalgebra::Point2;
use parry2d_f64::math::Isometry;
use parry2d_f64::shape::{Compound, SharedShape, TriMesh};

use crate::error::CoreError;
use crate::polygon;

/// A configuration of the pair: the two UAV centres `x1, y1, x2, y2`.
pub type Config = [f64; 4];

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Formation {
    pub ideal_distance: f64,
    pub min_distance: f64,
    pub max_distance: f64,
    pub uav_radius: f64,
    pub object_width: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle {
    Polygon(Vec<[f64; 2]>),
    Circle { center: [f64; 2], radius: f64 },
}

#[derive(Debug, Clone, PartialEq)]
pub struct WorldSpec {
    pub border: Vec<[f64; 2]>,
    pub obstacles: Vec<Obstacle>,
    pub formation: Formation,
}

/// The distance between the two UAV centres.
pub fn uav_distance(q: &Config) -> f64 {
    length(q[2] - q[0], q[3] - q[1])
}

/// The configuration a fraction `t` of the way from `a` to `b`.
pub fn lerp(a: &Config, b: &Config, t: f64) -> Config {
    std::array::from_fn(|i| a[i] + (b[i] - a[i]) * t)
}

/// Length of (dx, dy). `f64::hypot` guards against overflow and underflow at a price that shows in the
/// planners' loop (libm's hypot was 6% of RRT's time); map coordinates are far from both ranges, and the
/// plain formula is within an ulp of it.
#[inline]
pub(super) fn length(dx: f64, dy: f64) -> f64 {
    (dx * dx + dy * dy).sqrt()
}

pub(super) fn check_point(p: [f64; 2], what: &str) -> Result<Point2<f64>, CoreError> {
    if p[0].is_finite() && p[1].is_finite() {
        Ok(Point2::new(p[0], p[1]))
    } else {
        Err(CoreError::InvalidInput(format!("{what} has a non-finite coordinate")))
    }
}

pub(super) fn simple_polygon(points: &[[f64; 2]], what: &str) -> Result<Vec<Point2<f64>>, CoreError> {
    if points.len() < 3 {
        return Err(CoreError::InvalidInput(format!("{what} has {} points, needs at least 3", points.len())));
    }
    for p in points {
        check_point(*p, what)?;
    }
    if let Some((i, j)) = polygon::self_intersection(points) {
        return Err(CoreError::InvalidInput(format!("{what} is self-intersecting (edges {i} and {j})")));
    }
    let ccw = polygon::normalized_ccw(points);
    if polygon::signed_area2(&ccw) <= 0.0 {
        return Err(CoreError::InvalidInput(format!("{what} has no area")));
    }
    Ok(ccw.into_iter().map(|p| Point2::new(p[0], p[1])).collect())
}

/// Exact convex decomposition of a simple polygon: ear clipping, then Hertel–Mehlhorn merging.
fn convex_pieces(points: Vec<Point2<f64>>, what: &str) -> Result<Vec<SharedShape>, CoreError> {
    let fail = || CoreError::InvalidInput(format!("{what} could not be decomposed into convex pieces"));
    let mesh = TriMesh::from_polygon(points).ok_or_else(fail)?;
    let compound = Compound::decompose_trimesh(&mesh).ok_or_else(fail)?;
    Ok(compound.shapes().iter().map(|(_, shape)| shape.clone()).collect())
}

/// A shape placed in the world.
pub(super) type Placed = (Isometry<f64>, SharedShape);

/// The convex pieces of every obstacle, placed, in map order.
pub(super) fn obstacle_pieces(obstacles: &[Obstacle]) -> Result<Vec<Vec<Placed>>, CoreError> {
    obstacles
        .iter()
        .enumerate()
        .map(|(index, obstacle)| {
            let what = format!("obstacle {index}");
            Ok(match obstacle {
                Obstacle::Polygon(points) => convex_pieces(simple_polygon(points, &what)?, &what)?
                    .into_iter()
                    .map(|s| (Isometry::identity(), s))
                    .collect(),
                Obstacle::Circle { center, radius } => {
                    let c = check_point(*center, &what)?;
                    if !(radius.is_finite() && *radius > 0.0) {
                        return Err(CoreError::InvalidInput(format!("{what} has a non-positive radius")));
                    }
                    vec![(Isometry::translation(c.x, c.y), SharedShape::ball(*radius))]
                }
            })
        })
        .collect()
}

pub(super) fn check_formation(f: &Formation) -> Result<(), CoreError> {
    let positive = [f.min_distance, f.ideal_distance, f.max_distance, f.uav_radius, f.object_width];
    if positive.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(CoreError::InvalidInput("formation values must be positive and finite".into()));
    }
    if !(f.min_distance <= f.ideal_distance && f.ideal_distance <= f.max_distance) {
        return Err(CoreError::InvalidInput("formation needs min_distance <= ideal_distance <= max_distance".into()));
    }
    Ok(())
}
