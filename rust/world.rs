//! The collision world of a map: the border, the obstacles decomposed exactly into convex pieces, and the
//! feasibility of the carrying pair (SPEC §1).
//!
//! All obstacle pieces and the border's edges live in one parry `Compound`, whose BVH does the broad phase
//! for every query. A shape lies inside the border exactly when it touches none of the border's edges and
//! one of its points is inside the border polygon: the pair's discs and rectangle form a connected set, so
//! testing UAV1's centre is enough.
//!
//! Motion is checked by conservative advancement: at a configuration whose parts are `δ` away from every
//! obstacle, no point of the pair can reach an obstacle before it has moved `δ`, and along a straight
//! motion in (x1, y1, x2, y2) no point of the pair moves faster than `V` (see `motion_speed_bound`). So the
//! motion is advanced by `δ / V`, and a collision can never fall between two checks.
//!
//! Curved motions (`BezierMotion`, a quadratic Bézier curve in (x1, y1, x2, y2), what the trajectories' corner
//! blends are) are checked the same way: the derivative of a quadratic Bézier is affine in the curve
//! parameter, so every speed is largest at an end of the curve, and the UAV distance is the norm of a
//! quadratic Bézier, whose extremes are found exactly (`BezierMotion::distance_range`). Motions in body
//! coordinates (`body::BodyMotion`: centre, heading and UAV distance on a quadratic Bézier, what the
//! trajectories fly) likewise, with the speed bound of a rotating, stretching body.

use nalgebra::{Point2, Vector2};
use parry2d_f64::math::Isometry;
use parry2d_f64::query::{self, PointQuery};
use parry2d_f64::shape::{Ball, Compound, Cuboid, Segment, Shape, SharedShape, TriMesh};
use parry2d_f64::utils::point_in_poly2d;

use crate::error::CoreError;
use crate::polygon;

/// A configuration of the pair: the two UAV centres `x1, y1, x2, y2`.
pub type Config = [f64; 4];

/// Below this clearance a motion counts as touching an obstacle (metres).
pub const CONTACT_TOLERANCE: f64 = 1e-9;
/// A motion that needs more conservative-advancement steps than this is reported infeasible (it grazes an
/// obstacle so closely that it could not be flown anyway); a safe answer, never a wrong "feasible".
pub const MAX_ADVANCEMENT_STEPS: usize = 100_000;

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
    coarse: ClearanceGrid,
    /// The occupancy grid the world was built from (`World::from_grid`), `None` for polygon maps.
    grid: Option<grid::GridFrame>,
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

/// Exact clearances sampled on a lattice. The clearance is 1-Lipschitz, so the value at the node nearest to
/// `p` bounds the clearance at `p` from both sides; the bounds settle most queries far from obstacles (accept)
/// or deep inside them (reject) without touching the BVH. Polygon maps sample a coarse lattice of the world's
/// exact clearance; grid maps take the grid's own cell corners (`World::from_grid`), turned with the grid.
struct ClearanceGrid {
    origin: [f64; 2],
    /// The lattice's rotation about `origin` (the grid's yaw; 0 for polygon maps).
    yaw: f64,
    spacing: f64,
    cols: usize,
    rows: usize,
    values: Vec<f64>,
}

impl ClearanceGrid {
    /// Lattice nodes over `bounds`, about `TARGET_NODES` of them, at least 0.25 m apart.
    const TARGET_NODES: f64 = 20_000.0;

    fn new(bounds: [f64; 4], exact: impl Fn([f64; 2]) -> f64) -> Self {
        let (w, h) = (bounds[2] - bounds[0], bounds[3] - bounds[1]);
        let spacing = (w * h / Self::TARGET_NODES).sqrt().max(0.25);
        let cols = (w / spacing).ceil() as usize + 1;
        let rows = (h / spacing).ceil() as usize + 1;
        let origin = [bounds[0], bounds[1]];
        let values = (0..rows * cols)
            .map(|k| exact([origin[0] + (k % cols) as f64 * spacing, origin[1] + (k / cols) as f64 * spacing]))
            .collect();
        ClearanceGrid { origin, yaw: 0.0, spacing, cols, rows, values }
    }

    /// `(value at the nearest node, distance from p to that node)`; None outside the lattice.
    fn nearest(&self, p: [f64; 2]) -> Option<(f64, f64)> {
        let [u, v] = grid::to_grid(self.origin, self.yaw, p);
        let fx = (u / self.spacing).round();
        let fy = (v / self.spacing).round();
        if !(fx >= 0.0 && fy >= 0.0 && (fx as usize) < self.cols && (fy as usize) < self.rows) {
            return None;
        }
        let (i, j) = (fx as usize, fy as usize);
        Some((self.values[j * self.cols + i], length(u - i as f64 * self.spacing, v - j as f64 * self.spacing)))
    }

    /// A lower bound on the clearance at `p` (0 when nothing is known).
    fn lower_bound(&self, p: [f64; 2]) -> f64 {
        self.nearest(p).map_or(0.0, |(value, offset)| (value - offset).max(0.0))
    }

    /// An upper bound on the clearance at `p` (infinite when nothing is known).
    fn upper_bound(&self, p: [f64; 2]) -> f64 {
        self.nearest(p).map_or(f64::INFINITY, |(value, offset)| value + offset)
    }
}

/// Slack that keeps the coarse bounds from deciding a case that rounding could tip either way.
const BOUND_MARGIN: f64 = 1e-7;

/// The distance between the two UAV centres.
pub fn uav_distance(q: &Config) -> f64 {
    length(q[2] - q[0], q[3] - q[1])
}

/// Length of (dx, dy). `f64::hypot` guards against overflow and underflow at a price that shows in the
/// planners' loop (libm's hypot was 6% of RRT's time); map coordinates are far from both ranges, and the
/// plain formula is within an ulp of it.
#[inline]
fn length(dx: f64, dy: f64) -> f64 {
    (dx * dx + dy * dy).sqrt()
}

fn check_point(p: [f64; 2], what: &str) -> Result<Point2<f64>, CoreError> {
    if p[0].is_finite() && p[1].is_finite() {
        Ok(Point2::new(p[0], p[1]))
    } else {
        Err(CoreError::InvalidInput(format!("{what} has a non-finite coordinate")))
    }
}

fn simple_polygon(points: &[[f64; 2]], what: &str) -> Result<Vec<Point2<f64>>, CoreError> {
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

/// The convex pieces of every obstacle, placed, each with its obstacle's index.
/// A shape placed in the world.
type Placed = (Isometry<f64>, SharedShape);

fn obstacle_pieces(obstacles: &[Obstacle]) -> Result<Vec<Vec<Placed>>, CoreError> {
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

fn check_formation(f: &Formation) -> Result<(), CoreError> {
    let positive = [f.min_distance, f.ideal_distance, f.max_distance, f.uav_radius, f.object_width];
    if positive.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(CoreError::InvalidInput("formation values must be positive and finite".into()));
    }
    if !(f.min_distance <= f.ideal_distance && f.ideal_distance <= f.max_distance) {
        return Err(CoreError::InvalidInput("formation needs min_distance <= ideal_distance <= max_distance".into()));
    }
    Ok(())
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
        grid: Option<grid::GridFrame>,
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
            coarse: ClearanceGrid { origin: [0.0; 2], yaw: 0.0, spacing: 1.0, cols: 0, rows: 0, values: Vec::new() },
            grid,
        };
        world.outside_border = (0..obstacle_count).filter(|&i| world.obstacle_wholly_outside(i)).collect();
        world.coarse = match &world.grid {
            Some(frame) => world.grid_lattice(frame)?,
            None => ClearanceGrid::new(bounds, |p| world.clearance(p)),
        };
        Ok(world)
    }

    pub fn formation(&self) -> &Formation {
        &self.formation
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
    /// border and touching no obstacle.
    pub fn config_feasible(&self, q: &Config) -> bool {
        if !q.iter().all(|v| v.is_finite()) {
            return false;
        }
        let d = uav_distance(q);
        if !(d >= self.formation.min_distance && d <= self.formation.max_distance) {
            return false;
        }
        let r = self.formation.uav_radius;
        if self.coarse.upper_bound([q[0], q[1]]) < r - BOUND_MARGIN
            || self.coarse.upper_bound([q[2], q[3]]) < r - BOUND_MARGIN
        {
            return false;
        }
        if !point_in_poly2d(&Point2::new(q[0], q[1]), &self.border) {
            return false;
        }
        let centre = [(q[0] + q[2]) / 2.0, (q[1] + q[3]) / 2.0];
        if self.coarse.lower_bound(centre) > self.reach(d) + BOUND_MARGIN || self.parts_lower_bound(q) > BOUND_MARGIN {
            return true;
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

    /// A lower bound, from the lattice alone, on the distance from every part of the pair at `q` to the
    /// obstacles and the border: each UAV disc is its centre's bound less `uav_radius`; the object rectangle
    /// (length d, width w) lies within `ρ = √((s/2)² + (w/2)²)` of the points spaced `s ≤ w` along its axis, so
    /// it is at least their smallest bound less `ρ` away. Negative when the lattice cannot tell.
    fn parts_lower_bound(&self, q: &Config) -> f64 {
        let f = &self.formation;
        let mut bound =
            (self.coarse.lower_bound([q[0], q[1]]).min(self.coarse.lower_bound([q[2], q[3]]))) - f.uav_radius;
        if bound <= 0.0 {
            return bound;
        }
        let d = uav_distance(q);
        let pieces = (d / f.object_width).ceil().max(1.0);
        let s = d / pieces;
        let rho = length(s / 2.0, f.object_width / 2.0);
        let n = pieces as usize;
        for k in 0..n {
            let t = (k as f64 + 0.5) / pieces;
            let c = [q[0] + (q[2] - q[0]) * t, q[1] + (q[3] - q[1]) * t];
            bound = bound.min(self.coarse.lower_bound(c) - rho);
            if bound <= 0.0 {
                return bound;
            }
        }
        bound
    }

    /// The clearance lattice of a grid world: the exact distance from each cell corner to the occupied cells
    /// (the nearest point of a cell square to a corner is itself a corner, so the exact distance transform of
    /// the corners that touch an occupied cell is exact), to the border, and to the extra obstacles (exact
    /// queries, only where the extras' bounding box is nearer than the rest). At most `MAX_LATTICE` nodes:
    /// larger grids take every k-th corner.
    fn grid_lattice(&self, frame: &grid::GridFrame) -> Result<ClearanceGrid, CoreError> {
        const MAX_LATTICE: usize = 4_000_000;
        let (rows, cols) = (frame.rows + 1, frame.cols + 1);
        let mut corners = vec![false; rows * cols];
        for r in 0..frame.rows {
            for c in 0..frame.cols {
                if frame.blocked[r * frame.cols + c] {
                    for (dr, dc) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                        corners[(r + dr) * cols + c + dc] = true;
                    }
                }
            }
        }
        // On a private one-thread pool: building a world must not start rayon's global pool, which a process
        // forked afterwards (the benchmark's workers) would inherit without its threads and deadlock on.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .map_err(|e| CoreError::InvalidInput(format!("cannot start the distance transform: {e}")))?;
        let cells = pool.install(|| crate::grid::edt::exact_edt(&corners, rows, cols))?;
        let stride = ((rows * cols) as f64 / MAX_LATTICE as f64).sqrt().ceil().max(1.0) as usize;
        let (lrows, lcols) = ((rows - 1) / stride + 1, (cols - 1) / stride + 1);
        let res = frame.resolution;
        let extra_box = frame.extra_aabb();
        let mut values = Vec::with_capacity(lrows * lcols);
        for j in 0..lrows {
            for i in 0..lcols {
                let (r, c) = (j * stride, i * stride);
                let border = (r.min(c).min(frame.rows - r.min(frame.rows)).min(frame.cols - c.min(frame.cols))) as f64;
                let mut value = (cells[r * cols + c].min(border)) * res;
                if let Some((lo, hi)) = extra_box {
                    let p = frame.to_world(c as f64 * res, r as f64 * res);
                    let outside =
                        length((lo[0] - p[0]).max(p[0] - hi[0]).max(0.0), (lo[1] - p[1]).max(p[1] - hi[1]).max(0.0));
                    if outside < value {
                        value = value.min(frame.extra_distance(p));
                    }
                }
                values.push(value);
            }
        }
        Ok(ClearanceGrid {
            origin: frame.origin,
            yaw: frame.yaw,
            spacing: res * stride as f64,
            cols: lcols,
            rows: lrows,
            values,
        })
    }

    /// How far the pair at UAV distance `d` reaches from the object's centre.
    fn reach(&self, d: f64) -> f64 {
        let f = &self.formation;
        (d / 2.0 + f.uav_radius).max(length(d / 2.0, f.object_width / 2.0))
    }

    /// A lower bound on the distance from any part of the pair at `q` to any obstacle or border edge: the
    /// coarse bound where it is informative, the exact distance otherwise.
    fn pair_clearance(&self, q: &Config) -> f64 {
        let centre = [(q[0] + q[2]) / 2.0, (q[1] + q[3]) / 2.0];
        let coarse = self.coarse.lower_bound(centre) - self.reach(uav_distance(q));
        if coarse > 0.5 * self.coarse.spacing {
            return coarse;
        }
        let parts = self.parts_lower_bound(q);
        if parts > 0.5 * self.coarse.spacing {
            return parts;
        }
        self.pair_distance(q)
    }

    /// Whether every configuration on the straight segment `a -> b` is feasible, checked continuously
    /// (conservative advancement, see the module documentation).
    pub fn motion_feasible(&self, a: &Config, b: &Config) -> bool {
        self.config_feasible(a) && self.motion_feasible_from_feasible(a, b)
    }

    /// `motion_feasible` for a start `a` already known to be feasible (a planner's tree node): the same
    /// answer without checking `a` again. Given an infeasible `a` the answer may be wrong.
    pub fn motion_feasible_from_feasible(&self, a: &Config, b: &Config) -> bool {
        if !self.config_feasible(b) {
            return false;
        }
        let Some(speed) = self.motion_speed_bound(a, b) else {
            return false;
        };
        self.advance(|t| lerp(a, b, t), speed)
    }

    /// Whether every configuration on the curved motion `motion` is feasible, checked continuously: both ends,
    /// the UAV distance along the whole curve (exact extremes), and conservative advancement with the curve's
    /// speed bound (see `BezierMotion::speed_bound`).
    pub fn bezier_motion_feasible(&self, motion: &BezierMotion) -> bool {
        if !(self.config_feasible(&motion.start) && self.config_feasible(&motion.end)) {
            return false;
        }
        if !motion.control.iter().all(|v| v.is_finite()) {
            return false;
        }
        let (d_min, d_max) = motion.distance_range();
        if !(d_min >= self.formation.min_distance && d_max <= self.formation.max_distance) {
            return false;
        }
        self.advance(|t| motion.at(t), motion.speed_bound(self.formation.object_width, d_min))
    }

    /// Whether every configuration on the motion `motion` in body coordinates (`body::BodyMotion`: centre,
    /// heading and UAV distance along a quadratic Bézier) is feasible, checked continuously like
    /// `bezier_motion_feasible`: both ends, the exact UAV distance range, conservative advancement with the
    /// motion's speed bound.
    pub fn body_motion_feasible(&self, motion: &body::BodyMotion) -> bool {
        let ends = [motion.start, motion.control, motion.end];
        if !ends.iter().flatten().all(|v| v.is_finite()) {
            return false;
        }
        if !(self.config_feasible(&motion.at(0.0)) && self.config_feasible(&motion.at(1.0))) {
            return false;
        }
        let (d_min, d_max) = motion.distance_range();
        if !(d_min >= self.formation.min_distance && d_max <= self.formation.max_distance) {
            return false;
        }
        self.advance(|t| motion.at(t), motion.speed_bound(self.formation.object_width, d_max))
    }

    /// Conservative advancement along `at(t)`, t from 0 to 1, for a motion on which no point of the pair moves
    /// faster than `speed` metres per unit t: at a configuration whose parts are `δ` away from everything, no
    /// point can reach an obstacle within the next `δ / speed` of t. The end `at(1)` is checked by the caller.
    fn advance(&self, at: impl Fn(f64) -> Config, speed: f64) -> bool {
        if speed == 0.0 {
            return true;
        }
        let mut t = 0.0;
        for _ in 0..MAX_ADVANCEMENT_STEPS {
            let clearance = self.pair_clearance(&at(t));
            if clearance <= CONTACT_TOLERANCE {
                return false;
            }
            t += clearance / speed;
            if t >= 1.0 {
                return true;
            }
        }
        false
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

    /// An upper bound on how fast (metres per unit of the motion parameter) any point of the pair moves
    /// along `a -> b`, or `None` when the UAV distance leaves its bounds in between. The distance is the
    /// norm of an affine function of t, so it is convex: its maximum is at an end (checked by the caller)
    /// and its minimum is found in closed form. A point of the rectangle is `p1 + u·v + s·n`, u in [0, 1],
    /// |s| <= w/2, moving at most `max(|Δp1|, |Δp2|) + (w/2)·|Δv| / d_min`; the discs move with their
    /// centres.
    fn motion_speed_bound(&self, a: &Config, b: &Config) -> Option<f64> {
        let dp1 = length(b[0] - a[0], b[1] - a[1]);
        let dp2 = length(b[2] - a[2], b[3] - a[3]);
        let (d_min, turn) = segment_min_distance_and_turn(a, b);
        if d_min < self.formation.min_distance {
            return None;
        }
        Some(dp1.max(dp2) + self.formation.object_width / 2.0 * turn / d_min)
    }

    /// Metres from `p` to the nearest obstacle or border edge; 0 inside an obstacle or outside the border.
    pub fn clearance(&self, p: [f64; 2]) -> f64 {
        let pt = Point2::new(p[0], p[1]);
        if !(p[0].is_finite() && p[1].is_finite() && point_in_poly2d(&pt, &self.border)) {
            return 0.0;
        }
        self.scene.distance_to_point(&Isometry::identity(), &pt, true)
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

/// The smallest UAV distance anywhere on the straight motion `a -> b`, exactly: the UAV1→UAV2 vector is affine
/// in the motion parameter, `v0 + t·Δv`, so its norm is convex with its minimum at
/// `t = clamp(−(v0·Δv)/|Δv|², 0, 1)`. The largest is at an end. (`dualcarry._core.segment_distance_range` gives
/// both to Python.)
pub fn segment_min_distance(a: &Config, b: &Config) -> f64 {
    segment_min_distance_and_turn(a, b).0
}

/// [`segment_min_distance`] and `|Δv|`, how much the UAV1→UAV2 vector changes along the motion.
#[inline]
fn segment_min_distance_and_turn(a: &Config, b: &Config) -> (f64, f64) {
    let v0 = [a[2] - a[0], a[3] - a[1]];
    let dv = [(b[2] - b[0]) - v0[0], (b[3] - b[1]) - v0[1]];
    let dv2 = dv[0] * dv[0] + dv[1] * dv[1];
    let t_min = if dv2 > 0.0 { (-(v0[0] * dv[0] + v0[1] * dv[1]) / dv2).clamp(0.0, 1.0) } else { 0.0 };
    (length(v0[0] + t_min * dv[0], v0[1] + t_min * dv[1]), dv2.sqrt())
}

/// The configuration a fraction `t` of the way from `a` to `b`.
pub fn lerp(a: &Config, b: &Config, t: f64) -> Config {
    std::array::from_fn(|i| a[i] + (b[i] - a[i]) * t)
}

/// The pair moving along a quadratic Bézier curve in configuration space:
/// `q(t) = (1 − t)²·start + 2t(1 − t)·control + t²·end`, t in [0, 1]. Each UAV's centre then moves on the
/// quadratic Bézier of its own coordinates, and the UAV1→UAV2 vector `r(t)` on the Bézier of the control
/// points' vectors. A straight motion is the curve whose control point is the midpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BezierMotion {
    pub start: Config,
    pub control: Config,
    pub end: Config,
}

/// The UAV1→UAV2 vector of a configuration.
fn relative(q: &Config) -> [f64; 2] {
    [q[2] - q[0], q[3] - q[1]]
}

impl BezierMotion {
    /// The straight motion `a -> b` as a curve.
    pub fn straight(a: &Config, b: &Config) -> BezierMotion {
        BezierMotion { start: *a, control: lerp(a, b, 0.5), end: *b }
    }

    /// The configuration at parameter `t` (de Casteljau).
    pub fn at(&self, t: f64) -> Config {
        lerp(&lerp(&self.start, &self.control, t), &lerp(&self.control, &self.end, t), t)
    }

    /// The part of the curve between parameters `t0` and `t1`, again a quadratic Bézier (blossoming).
    pub fn piece(&self, t0: f64, t1: f64) -> BezierMotion {
        let blossom =
            |u: f64, v: f64| lerp(&lerp(&self.start, &self.control, u), &lerp(&self.control, &self.end, u), v);
        BezierMotion { start: self.at(t0), control: blossom(t0, t1), end: self.at(t1) }
    }

    /// The smallest and the largest UAV distance along the curve, exact up to rounding. `r(t)` is a quadratic
    /// Bézier, so `g(t) = r·r'` (half the derivative of d²) is a cubic; its own derivative is a quadratic
    /// solved in closed form, which splits [0, 1] into at most three pieces on which `g` is monotone, and a
    /// sign change of `g` on a piece is bisected to the last bit. The extremes of d are at the ends or there.
    pub fn distance_range(&self) -> (f64, f64) {
        let (r0, r1, r2) = (relative(&self.start), relative(&self.control), relative(&self.end));
        let dot = |u: [f64; 2], v: [f64; 2]| u[0] * v[0] + u[1] * v[1];
        // r(t) = A t² + B t + C
        let a = [r0[0] - 2.0 * r1[0] + r2[0], r0[1] - 2.0 * r1[1] + r2[1]];
        let b = [2.0 * (r1[0] - r0[0]), 2.0 * (r1[1] - r0[1])];
        let c = r0;
        let g = |t: f64| {
            let r = [(a[0] * t + b[0]) * t + c[0], (a[1] * t + b[1]) * t + c[1]];
            let dr = [2.0 * a[0] * t + b[0], 2.0 * a[1] * t + b[1]];
            dot(r, dr)
        };
        let mut cuts = vec![0.0];
        cuts.extend(unit_quadratic_roots(6.0 * dot(a, a), 6.0 * dot(a, b), dot(b, b) + 2.0 * dot(a, c)));
        cuts.push(1.0);
        let mut candidates = vec![0.0, 1.0];
        for w in cuts.windows(2) {
            let (mut lo, mut hi) = (w[0], w[1]);
            let (g_lo, g_hi) = (g(lo), g(hi));
            if g_lo == 0.0 {
                candidates.push(lo);
            }
            if !(g_lo < 0.0 && g_hi > 0.0 || g_lo > 0.0 && g_hi < 0.0) {
                continue;
            }
            let rising = g_lo < 0.0;
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if (g(mid) < 0.0) == rising {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            candidates.extend([lo, hi]);
        }
        candidates
            .iter()
            .map(|&t| uav_distance(&self.at(t)))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| (lo.min(d), hi.max(d)))
    }

    /// An upper bound on how fast (metres per unit t) any point of the pair moves along the curve, given a
    /// lower bound `d_min` on the UAV distance along it. `q'(t) = 2((1 − t)(control − start) + t(end − control))`
    /// is affine in t, so the norm of each UAV's velocity and of `r'(t)` is convex and largest at an end. A
    /// point of the rectangle is `p1 + u·r + s·n` (u in [0, 1], |s| <= w/2, n the unit normal of r), moving at
    /// `(1 − u)·p1' + u·p2' + s·n'` with `|n'| <= |r'| / |r|`: at most `max |p_i'| + (w/2)·max |r'| / d_min`. The
    /// UAV discs translate with their centres.
    pub fn speed_bound(&self, object_width: f64, d_min: f64) -> f64 {
        let legs = [(self.start, self.control), (self.control, self.end)];
        let mut uav: f64 = 0.0;
        let mut turn: f64 = 0.0;
        for (p, q) in &legs {
            uav = uav.max(2.0 * length(q[0] - p[0], q[1] - p[1])).max(2.0 * length(q[2] - p[2], q[3] - p[3]));
            let (rp, rq) = (relative(p), relative(q));
            turn = turn.max(2.0 * length(rq[0] - rp[0], rq[1] - rp[1]));
        }
        uav + object_width / 2.0 * turn / d_min
    }
}

/// The roots of `a t² + b t + c` strictly inside (0, 1), in increasing order (numerically stable form).
fn unit_quadratic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    let mut roots = Vec::with_capacity(2);
    if a == 0.0 {
        if b != 0.0 {
            roots.push(-c / b);
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let q = -0.5 * (b + b.signum() * disc.sqrt());
            roots.push(q / a);
            if q != 0.0 {
                roots.push(c / q);
            }
        }
    }
    roots.retain(|t| *t > 0.0 && *t < 1.0);
    roots.sort_by(f64::total_cmp);
    roots
}

pub mod body;
pub mod grid;
#[cfg(test)]
mod tests;
