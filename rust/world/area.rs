//! The free area of a map, counted on a grid of cell centres.

use nalgebra::Point2;
use parry2d_f64::bounding_volume::Aabb;
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::Shape;
use parry2d_f64::utils::point_in_poly2d;

use super::{PieceOwner, World};

/// Fine cells per block side at the coarsest level of [`World::free_cells`].
const COARSEST_BLOCK: usize = 32;
/// Metres kept between a block's farthest cell centre and the distance that decides the block as a whole, for
/// the rounding of the cell centres' coordinates.
const CELL_ROUNDING: f64 = 1e-9;

impl World {
    /// How many of the cell centres `(xs[i], ys[j])` (a regular grid `resolution` apart whose first cell has its
    /// lower-left corner at `origin`) have a positive clearance: the free cells of `Map.free_area`. Counted coarse
    /// to fine: every centre of a block lies within `r` of the block's centre, so a block whose centre is farther
    /// than `r` from every obstacle and the border is free as a whole (clearance is a distance), and one whose
    /// centre lies deeper than `r` inside an obstacle or outside the border is blocked as a whole
    /// (`blocked_depth`); only the blocks near an edge are split, down to single cells, which are tested at their
    /// own centres. The count is the fine grid's.
    pub fn free_cells(&self, xs: &[f64], ys: &[f64], origin: [f64; 2], resolution: f64) -> u64 {
        let (nx, ny) = (xs.len(), ys.len());
        let mut size = COARSEST_BLOCK;
        let mut blocks: Vec<[usize; 2]> =
            (0..ny).step_by(size).flat_map(|j| (0..nx).step_by(size).map(move |i| [i, j])).collect();
        let mut free: u64 = 0;
        while !blocks.is_empty() {
            if size == 1 {
                free += blocks.iter().filter(|&&[i, j]| self.clearance([xs[i], ys[j]]) > 0.0).count() as u64;
                break;
            }
            // the farthest cell centre of a block from the block's centre
            let reach = (size - 1) as f64 / 2.0 * resolution * std::f64::consts::SQRT_2 + CELL_ROUNDING;
            let half = size as f64 / 2.0;
            let mut rest = Vec::new();
            for &[i, j] in &blocks {
                let centre = [(i as f64 + half) * resolution + origin[0], (j as f64 + half) * resolution + origin[1]];
                let clearance = self.clearance(centre);
                if clearance > reach {
                    free += ((nx.min(i + size) - i) * (ny.min(j + size) - j)) as u64;
                // cut at the far edges
                } else if clearance > 0.0 || self.blocked_depth(centre) <= reach {
                    rest.push([i, j]);
                }
            }
            size /= 2;
            blocks = rest
                .iter()
                .flat_map(|&[i, j]| [[i, j], [i, j + size], [i + size, j], [i + size, j + size]])
                .filter(|&[i, j]| i < nx && j < ny)
                .collect();
        }
        free
    }

    /// For a point of zero clearance, a radius around it that is blocked as a whole: its distance to the border
    /// when it lies outside the border, else the largest depth of it inside one obstacle piece (each piece is
    /// convex and closed, so the disc of that radius lies in the piece); 0 when neither (it lies on an edge).
    fn blocked_depth(&self, p: [f64; 2]) -> f64 {
        let pt = Point2::new(p[0], p[1]);
        if !point_in_poly2d(&pt, &self.border) {
            let n = self.border.len();
            return (0..n)
                .map(|i| {
                    let segment = parry2d_f64::shape::Segment::new(self.border[i], self.border[(i + 1) % n]);
                    segment.distance_to_local_point(&pt, true)
                })
                .fold(f64::INFINITY, f64::min);
        }
        let probe = Aabb::new(pt, pt);
        let shapes = self.scene.shapes();
        self.scene
            .bvh()
            .intersect_aabb(&probe)
            .filter(|&k| self.owners[k as usize] != PieceOwner::Border)
            .map(|k| {
                let (iso, shape) = &shapes[k as usize];
                depth_inside(shape.as_ref(), iso.inverse_transform_point(&pt))
            })
            .fold(0.0, f64::max)
    }
}

/// How deep the point `local` (in the piece's own frame) lies inside a convex piece: its distance to the nearest
/// edge line of a polygon or triangle, or to a ball's or a box's boundary; 0 when it is not strictly inside, and
/// for a shape of another kind. (Written out rather than taken from parry's `project_point`, which for a point on
/// a polygon's edge can report it inside, projected onto a far edge.)
fn depth_inside(shape: &dyn Shape, local: Point2<f64>) -> f64 {
    let depth = if let Some(polygon) = shape.as_convex_polygon() {
        convex_depth(polygon.points(), local)
    } else if let Some(triangle) = shape.as_triangle() {
        convex_depth(&[triangle.a, triangle.b, triangle.c], local)
    } else if let Some(ball) = shape.as_ball() {
        ball.radius - local.coords.norm()
    } else if let Some(cuboid) = shape.as_cuboid() {
        (cuboid.half_extents.x - local.x.abs()).min(cuboid.half_extents.y - local.y.abs())
    } else {
        0.0
    };
    depth.max(0.0)
}

/// The smallest distance from `p` to the edge lines of the convex polygon `points` (either orientation), negative
/// when `p` lies outside one of them.
fn convex_depth(points: &[Point2<f64>], p: Point2<f64>) -> f64 {
    let n = points.len();
    let cross = |a: Point2<f64>, b: Point2<f64>, c: Point2<f64>| (b - a).perp(&(c - a));
    let orientation =
        (1..n.saturating_sub(1)).map(|i| cross(points[0], points[i], points[i + 1])).sum::<f64>().signum();
    (0..n)
        .map(|i| {
            let (a, b) = (points[i], points[(i + 1) % n]);
            orientation * cross(a, b, p) / (b - a).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use crate::world::{Formation, Obstacle, World, WorldSpec};

    const FORMATION: Formation =
        Formation { ideal_distance: 3.0, min_distance: 2.2, max_distance: 3.4, uav_radius: 0.5, object_width: 0.4 };

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
        vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
    }

    #[test]
    fn blocked_depth_is_the_depth_inside_an_obstacle_and_the_distance_outside_the_border() {
        let obstacles =
            vec![Obstacle::Polygon(rect(4.0, 4.0, 6.0, 8.0)), Obstacle::Circle { center: [15.0, 5.0], radius: 1.0 }];
        let w = World::new(WorldSpec { border: rect(0.0, 0.0, 20.0, 10.0), obstacles, formation: FORMATION }).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(w.blocked_depth([5.0, 6.0]), 1.0), "{}", w.blocked_depth([5.0, 6.0]));
        assert!(close(w.blocked_depth([4.5, 7.0]), 0.5), "{}", w.blocked_depth([4.5, 7.0]));
        assert!(close(w.blocked_depth([15.2, 5.0]), 0.8), "{}", w.blocked_depth([15.2, 5.0]));
        assert!(close(w.blocked_depth([-0.5, 5.0]), 0.5));
        assert_eq!(w.blocked_depth([2.0, 2.0]), 0.0); // free
                                                      // inside the circle's and the rectangle's bounding boxes, outside both
        assert_eq!(w.blocked_depth([14.1, 5.9]), 0.0);
        let triangle = vec![Obstacle::Polygon(vec![[2.0, 2.0], [8.0, 2.0], [2.0, 8.0]])];
        let w = World::new(WorldSpec { border: rect(0.0, 0.0, 20.0, 10.0), obstacles: triangle, formation: FORMATION })
            .unwrap();
        assert_eq!(w.blocked_depth([7.0, 7.0]), 0.0, "outside the triangle, inside its box");
        assert!(close(w.blocked_depth([3.0, 3.0]), 1.0), "{}", w.blocked_depth([3.0, 3.0]));
        let wall = vec![Obstacle::Polygon(rect(19.0, 0.0, 21.0, 9.0))];
        let w = World::new(WorldSpec { border: rect(0.0, 0.0, 40.0, 20.0), obstacles: wall, formation: FORMATION })
            .unwrap();
        for (p, depth) in [([20.0, 8.8], 0.2), ([19.1, 4.0], 0.1), ([20.0, 8.0], 1.0), ([20.5, 0.3], 0.3)] {
            assert!(close(w.blocked_depth(p), depth), "{p:?}: {} not {depth}", w.blocked_depth(p));
        }
    }

    #[test]
    fn free_cells_is_the_plain_count_of_the_cell_centres() {
        let walls =
            vec![Obstacle::Polygon(rect(19.0, 0.0, 21.0, 9.0)), Obstacle::Polygon(rect(19.0, 11.0, 21.0, 20.0))];
        let w = World::new(WorldSpec { border: rect(0.0, 0.0, 40.0, 20.0), obstacles: walls, formation: FORMATION })
            .unwrap();
        let r = 0.05;
        let xs: Vec<f64> = (0..800).map(|i| 0.025 + i as f64 * r).collect();
        let ys: Vec<f64> = (0..400).map(|j| 0.025 + j as f64 * r).collect();
        let plain = ys.iter().flat_map(|&y| xs.iter().map(move |&x| [x, y])).filter(|&p| w.clearance(p) > 0.0).count();
        assert_eq!(plain, 764 * 400);
        assert_eq!(w.free_cells(&xs, &ys, [0.0, 0.0], r), plain as u64);
    }
}
