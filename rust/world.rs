//! The collision world of a map: the border, the obstacles decomposed exactly into convex pieces, and the
//! feasibility of the carrying pair (SPEC §1).
//!
//! All obstacle pieces and the border's edges live in one parry `Compound`, whose BVH does the broad phase
//! for every query. A shape lies inside the border exactly when it touches none of the border's edges and
//! one of its points is inside the border polygon: the pair's discs and rectangle form a connected set, so
//! testing UAV1's centre is enough.
//!
//! By concept: `spec` (the input, its checks and convex decomposition), this file (the world: its one
//! compound, the configuration checks and explanations), `clearance` (the lattice of exact clearances that
//! settles most checks without the BVH), `motion` (continuous checks of straight and curved motions by
//! conservative advancement), `bezier` (quadratic Bézier motions in configuration space), `body` (the pair
//! in body coordinates and its motions), `curve` (the blended body curve a plan flies), `grid` (worlds of occupancy grids).

use std::sync::OnceLock;

use nalgebra::{Point2, Vector2};
use parry2d_f64::math::Isometry;
use parry2d_f64::query::{self, PointQuery};
use parry2d_f64::shape::{Ball, Compound, Cuboid, Segment, Shape, SharedShape};
use parry2d_f64::utils::point_in_poly2d;

use crate::error::CoreError;

mod area;
mod bezier;
pub mod body;
mod clearance;
pub mod curve;
#[cfg(test)]
pub(crate) mod fixtures;
pub mod grid;
mod margin;
mod motion;
mod spec;
#[cfg(test)]
mod tests;

pub(crate) use bezier::unit_quadratic_roots;
pub use bezier::BezierMotion;
use clearance::{ClearanceGrid, BOUND_MARGIN};
pub use grid::{CellRect, GridFrame, GridSpec, MAX_GRID_CELLS};
pub use margin::{Margin, Zone, CHORD_ALLOWANCE, ZONE_SLOPE};
pub use motion::{segment_min_distance, CONTACT_TOLERANCE, MAX_ADVANCEMENT_STEPS};
use spec::{check_formation, obstacle_pieces, simple_polygon, Placed};
pub use spec::{lerp, uav_distance, Config, Formation, Obstacle, WorldSpec};

/// Which part of the pair a check is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    Uav1,
    Uav2,
    Object,
}

impl Part {
    pub fn name(self) -> &'static str {
        match self {
            Part::Uav1 => "UAV1",
            Part::Uav2 => "UAV2",
            Part::Object => "the object",
        }
    }
}

/// Why a configuration is infeasible: the first reason found, in the order distance, border, obstacles.
#[derive(Debug, Clone, PartialEq)]
pub enum Infeasibility {
    TooClose {
        distance: f64,
    },
    TooFar {
        distance: f64,
    },
    OutsideBorder {
        part: Part,
    },
    Collision {
        part: Part,
        obstacle: usize,
    },
    /// The part touches occupied cells of an occupancy-grid world: rectangle `rect` of `World::cell_rectangles`.
    OccupiedCells {
        part: Part,
        rect: usize,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PieceOwner {
    Obstacle(usize),
    /// A rectangle of occupied cells of an occupancy-grid world (its index in `World::cell_rectangles`).
    Cells(usize),
    Border,
}

#[derive(Clone)]
pub struct World {
    formation: Formation,
    border: Vec<Point2<f64>>,
    bounds: [f64; 4],
    scene: Compound,
    owners: Vec<PieceOwner>,
    /// Obstacle index to its convex pieces (for explanations and decomposition tests).
    pieces_of: Vec<Vec<usize>>,
    outside_border: Vec<usize>,
    uav: Ball,
    /// The clearance lattice (`World::coarse`): a grid world's from the start, a polygon world's built on first
    /// use, so that a world only checked at a few points (`map check`) never pays for it.
    coarse: OnceLock<ClearanceGrid>,
    /// The occupancy grid the world was built from (`World::from_grid`), `None` for polygon maps.
    grid: Option<GridFrame>,
    /// The clearance margin every check keeps (`world::margin`; 0 for a world as built).
    margin: Margin,
}

/// The carrying pair's shapes at one configuration.
struct PairShapes {
    uav: Ball,
    uav1: Isometry<f64>,
    uav2: Isometry<f64>,
    object: Cuboid,
    object_at: Isometry<f64>,
}

impl PairShapes {
    fn parts(&self) -> [(Part, &Isometry<f64>, &dyn Shape); 3] {
        [
            (Part::Uav1, &self.uav1, &self.uav),
            (Part::Uav2, &self.uav2, &self.uav),
            (Part::Object, &self.object_at, &self.object),
        ]
    }
}

impl World {
    pub fn new(spec: WorldSpec) -> Result<World, CoreError> {
        check_formation(&spec.formation)?;
        let border = simple_polygon(&spec.border, "border")?;
        let pieces = obstacle_pieces(&spec.obstacles)?;
        World::assemble(spec.formation, border, Vec::new(), pieces, None)
    }

    /// The one place a world is put together: `cells` (placed pieces owned by grid rectangles, in rectangle
    /// order) and the obstacles' pieces go into one compound with the border's edges.
    fn assemble(
        formation: Formation,
        border: Vec<Point2<f64>>,
        cells: Vec<Placed>,
        obstacles: Vec<Vec<Placed>>,
        grid: Option<GridFrame>,
    ) -> Result<World, CoreError> {
        let f = formation;
        let mut bounds = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        for p in &border {
            bounds = [bounds[0].min(p.x), bounds[1].min(p.y), bounds[2].max(p.x), bounds[3].max(p.y)];
        }
        let obstacle_count = obstacles.len();
        let mut owners: Vec<PieceOwner> = (0..cells.len()).map(PieceOwner::Cells).collect();
        let mut shapes = cells;
        let mut pieces_of = Vec::with_capacity(obstacle_count);
        for (index, pieces) in obstacles.into_iter().enumerate() {
            pieces_of.push((shapes.len()..shapes.len() + pieces.len()).collect());
            owners.extend(std::iter::repeat_n(PieceOwner::Obstacle(index), pieces.len()));
            shapes.extend(pieces);
        }
        let n = border.len();
        for i in 0..n {
            shapes.push((Isometry::identity(), SharedShape::new(Segment::new(border[i], border[(i + 1) % n]))));
            owners.push(PieceOwner::Border);
        }
        let scene = Compound::new(shapes);

        let mut world = World {
            formation: f,
            border,
            bounds,
            scene,
            owners,
            pieces_of,
            outside_border: Vec::new(),
            uav: Ball::new(f.uav_radius),
            coarse: OnceLock::new(),
            grid,
            margin: Margin::default(),
        };
        world.outside_border = (0..obstacle_count).filter(|&i| world.obstacle_wholly_outside(i)).collect();
        if let Some(frame) = &world.grid {
            let lattice = world.grid_lattice(frame)?;
            world.coarse = OnceLock::from(lattice);
        }
        Ok(world)
    }

    pub fn formation(&self) -> &Formation {
        &self.formation
    }

    /// The same world keeping `margin` (`world::margin`): the obstacles, border and clearance lattice shared as
    /// they are (the lattice holds point clearances, which no margin changes). A negative or non-finite margin,
    /// or a zone with one, is refused.
    pub fn with_margin(&self, margin: Margin) -> Result<World, CoreError> {
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        if !ok(margin.base) {
            return Err(CoreError::InvalidInput(format!(
                "clearance margin must be a number >= 0, got {}",
                margin.base
            )));
        }
        for z in &margin.zones {
            if !(ok(z.margin) && ok(z.radius) && z.point.iter().all(|v| v.is_finite())) {
                return Err(CoreError::InvalidInput(format!("a narrowed place needs finite values >= 0, got {z:?}")));
            }
        }
        let _ = self.coarse(); // built once here, shared by the copy (a lattice of point clearances)
        let mut world = self.clone();
        world.margin = margin;
        Ok(world)
    }

    /// The margin this world keeps.
    pub fn margin(&self) -> &Margin {
        &self.margin
    }

    /// `xmin, ymin, xmax, ymax` of the border.
    pub fn bounds(&self) -> [f64; 4] {
        self.bounds
    }

    /// Indices of the obstacles that lie wholly outside the border (a map error).
    pub fn obstacles_outside_border(&self) -> &[usize] {
        &self.outside_border
    }

    pub fn obstacle_count(&self) -> usize {
        self.pieces_of.len()
    }

    /// The number of convex pieces obstacle `index` was decomposed into.
    pub fn piece_count(&self, index: usize) -> usize {
        self.pieces_of.get(index).map_or(0, Vec::len)
    }

    /// Whether a point lies inside the border polygon.
    pub fn inside_border(&self, p: [f64; 2]) -> bool {
        point_in_poly2d(&Point2::new(p[0], p[1]), &self.border)
    }

    fn border_pieces(&self) -> impl Iterator<Item = &(Isometry<f64>, SharedShape)> {
        self.scene.shapes().iter().zip(&self.owners).filter(|(_, o)| **o == PieceOwner::Border).map(|(s, _)| s)
    }

    /// Whether `p` lies inside one of obstacle `index`'s convex pieces.
    pub fn inside_obstacle(&self, index: usize, p: [f64; 2]) -> bool {
        let pt = Point2::new(p[0], p[1]);
        self.pieces_of[index].iter().any(|&k| {
            let (iso, shape) = &self.scene.shapes()[k];
            shape.contains_point(iso, &pt)
        })
    }

    fn obstacle_wholly_outside(&self, index: usize) -> bool {
        let pieces = &self.pieces_of[index];
        let touches_border = pieces.iter().any(|&k| {
            let (iso, shape) = &self.scene.shapes()[k];
            self.border_pieces().any(|(biso, bshape)| {
                query::intersection_test(iso, shape.as_ref(), biso, bshape.as_ref()).unwrap_or(true)
            })
        });
        if touches_border {
            return false;
        }
        // No contact with the border: the obstacle is wholly inside or wholly outside; one point decides.
        let (iso, shape) = &self.scene.shapes()[pieces[0]];
        let c = shape.compute_aabb(iso).center();
        !point_in_poly2d(&c, &self.border)
    }

    /// The pair's three shapes placed at `q` (UAV discs and the object rectangle), without allocating:
    /// every check, hot or not, goes through this one description.
    fn pair_shapes(&self, q: &Config) -> PairShapes {
        let d = uav_distance(q);
        PairShapes {
            uav: self.uav,
            uav1: Isometry::translation(q[0], q[1]),
            uav2: Isometry::translation(q[2], q[3]),
            object: Cuboid::new(Vector2::new(d / 2.0, self.formation.object_width / 2.0)),
            object_at: Isometry::new(
                Vector2::new((q[0] + q[2]) / 2.0, (q[1] + q[3]) / 2.0),
                (q[3] - q[1]).atan2(q[2] - q[0]),
            ),
        }
    }

    fn touches_scene(&self, iso: &Isometry<f64>, shape: &dyn Shape) -> bool {
        query::intersection_test(iso, shape, &Isometry::identity(), &self.scene).unwrap_or(true)
    }

    /// SPEC §1 feasibility: distance within bounds, both UAV discs and the object rectangle inside the
    /// border and touching no obstacle; with a margin (`World::with_margin`), every part at least `margin(q)` from
    /// every obstacle and border edge.
    pub fn config_feasible(&self, q: &Config) -> bool {
        if !q.iter().all(|v| v.is_finite()) {
            return false;
        }
        let d = uav_distance(q);
        if !(d >= self.formation.min_distance && d <= self.formation.max_distance) {
            return false;
        }
        let mu = if self.margin.is_zero() { 0.0 } else { self.margin.at(q) };
        let r = self.formation.uav_radius + mu;
        // the lattice's bounds settle most configurations, once it is built; they never change the answer
        let lattice = self.coarse.get();
        if let Some(lattice) = lattice {
            if lattice.upper_bound([q[0], q[1]]) < r - BOUND_MARGIN
                || lattice.upper_bound([q[2], q[3]]) < r - BOUND_MARGIN
            {
                return false;
            }
        }
        if !point_in_poly2d(&Point2::new(q[0], q[1]), &self.border) {
            return false;
        }
        if let Some(lattice) = lattice {
            let centre = [(q[0] + q[2]) / 2.0, (q[1] + q[3]) / 2.0];
            if lattice.lower_bound(centre) > self.reach(d) + mu + BOUND_MARGIN
                || self.parts_lower_bound(lattice, q) > mu + BOUND_MARGIN
            {
                return true;
            }
        }
        if mu > 0.0 {
            // The exact distance: at least the margin, so no part touches anything either.
            return self.pair_distance(q) >= mu;
        }
        !self.pair_shapes(q).parts().iter().any(|(_, iso, shape)| self.touches_scene(iso, *shape))
    }

    /// The first reason `q` is infeasible, naming the part and the obstacle; `None` when it is feasible.
    pub fn explain(&self, q: &Config) -> Option<Infeasibility> {
        let d = uav_distance(q);
        // A NaN distance is neither in range nor comparable: it counts as too close.
        if d.is_nan() || d < self.formation.min_distance {
            return Some(Infeasibility::TooClose { distance: d });
        }
        if d > self.formation.max_distance {
            return Some(Infeasibility::TooFar { distance: d });
        }
        let shapes = self.pair_shapes(q);
        for (part, iso, shape) in shapes.parts() {
            for (k, (piso, pshape)) in self.scene.shapes().iter().enumerate() {
                if query::intersection_test(iso, shape, piso, pshape.as_ref()).unwrap_or(true) {
                    return Some(match self.owners[k] {
                        PieceOwner::Obstacle(obstacle) => Infeasibility::Collision { part, obstacle },
                        PieceOwner::Cells(rect) => Infeasibility::OccupiedCells { part, rect },
                        PieceOwner::Border => Infeasibility::OutsideBorder { part },
                    });
                }
            }
        }
        if !point_in_poly2d(&Point2::new(q[0], q[1]), &self.border) {
            return Some(Infeasibility::OutsideBorder { part: Part::Uav1 });
        }
        None
    }

    /// Exact metres from the pair at `q` (both UAV discs and the object rectangle) to the nearest obstacle or
    /// border edge; 0 when a part touches one. Meaningful for feasible configurations (a pair wholly outside
    /// the border is far from its edges too).
    pub fn pair_distance(&self, q: &Config) -> f64 {
        self.pair_shapes(q)
            .parts()
            .iter()
            .map(|(_, iso, shape)| query::distance(iso, *shape, &Isometry::identity(), &self.scene).unwrap_or(0.0))
            .fold(f64::INFINITY, f64::min)
    }

    /// Metres from `p` to the nearest obstacle or border edge; 0 inside an obstacle or outside the border (and
    /// within `CONTACT_TOLERANCE` of one).
    pub fn clearance(&self, p: [f64; 2]) -> f64 {
        let pt = Point2::new(p[0], p[1]);
        if !(p[0].is_finite() && p[1].is_finite() && point_in_poly2d(&pt, &self.border)) {
            return 0.0;
        }
        let distance = self.scene.distance_to_point(&Isometry::identity(), &pt, true);
        // parry gives a few 1e-15 m for a point inside an obstacle on an edge shared by two of its convex pieces
        if distance <= motion::CONTACT_TOLERANCE {
            0.0
        } else {
            distance
        }
    }

    /// The point of an obstacle or border edge nearest to `p` (the one at [`World::clearance`] from it); `p` itself
    /// inside an obstacle, None outside the border.
    pub fn nearest_obstacle_point(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        let pt = Point2::new(p[0], p[1]);
        if !(p[0].is_finite() && p[1].is_finite() && point_in_poly2d(&pt, &self.border)) {
            return None;
        }
        let projection = self.scene.project_point(&Isometry::identity(), &pt, true);
        Some([projection.point.x, projection.point.y])
    }

    /// Whether the axis-aligned box `min..max` touches an obstacle or is not wholly inside the border.
    pub fn box_blocked(&self, min: [f64; 2], max: [f64; 2]) -> bool {
        let half = Vector2::new((max[0] - min[0]) / 2.0, (max[1] - min[1]) / 2.0);
        let centre = [(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0];
        if !point_in_poly2d(&Point2::new(centre[0], centre[1]), &self.border) {
            return true;
        }
        self.touches_scene(&Isometry::translation(centre[0], centre[1]), &Cuboid::new(half))
    }
}
