//! Plain polygon utilities the map validation and the collision world share.

/// Twice the signed area: positive for counter-clockwise vertex order.
pub fn signed_area2(points: &[[f64; 2]]) -> f64 {
    let n = points.len();
    (0..n)
        .map(|i| {
            let [x0, y0] = points[i];
            let [x1, y1] = points[(i + 1) % n];
            x0 * y1 - x1 * y0
        })
        .sum()
}

/// The area enclosed by a simple polygon, either winding.
pub fn area(points: &[[f64; 2]]) -> f64 {
    signed_area2(points).abs() / 2.0
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn on_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> bool {
    p[0] >= a[0].min(b[0]) && p[0] <= a[0].max(b[0]) && p[1] >= a[1].min(b[1]) && p[1] <= a[1].max(b[1])
}

/// Whether the closed segments ab and cd share a point (touching counts).
pub fn segments_intersect(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let d1 = cross(c, d, a);
    let d2 = cross(c, d, b);
    let d3 = cross(a, b, c);
    let d4 = cross(a, b, d);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    (d1 == 0.0 && on_segment(a, c, d))
        || (d2 == 0.0 && on_segment(b, c, d))
        || (d3 == 0.0 && on_segment(c, a, b))
        || (d4 == 0.0 && on_segment(d, a, b))
}

/// The first pair of edges (i, j), i < j, that meet although they are not neighbours, or neighbours that
/// overlap beyond their shared vertex; edge i runs from vertex i to vertex i+1. `None` for a simple polygon.
pub fn self_intersection(points: &[[f64; 2]]) -> Option<(usize, usize)> {
    let n = points.len();
    for i in 0..n {
        let (a, b) = (points[i], points[(i + 1) % n]);
        if a == b {
            return Some((i, (i + 1) % n));
        }
        for j in (i + 1)..n {
            let (c, d) = (points[j], points[(j + 1) % n]);
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                // Neighbours share one vertex; they overlap when the far end of one lies on the other.
                let (shared, far_i, far_j) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                let collinear_back = cross(shared, far_i, far_j) == 0.0
                    && (far_i[0] - shared[0]) * (far_j[0] - shared[0])
                        + (far_i[1] - shared[1]) * (far_j[1] - shared[1])
                        > 0.0;
                if collinear_back {
                    return Some((i, j));
                }
            } else if segments_intersect(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Counter-clockwise copy without repeated or collinear vertices (ear clipping needs strictly convex ears).
pub fn normalized_ccw(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = points.to_vec();
    if signed_area2(&out) < 0.0 {
        out.reverse();
    }
    loop {
        let n = out.len();
        if n <= 3 {
            return out;
        }
        let redundant = (0..n).find(|&i| {
            let prev = out[(i + n - 1) % n];
            let next = out[(i + 1) % n];
            out[i] == prev || cross(prev, out[i], next) == 0.0
        });
        match redundant {
            Some(i) => {
                out.remove(i);
            }
            None => return out,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn area_of_unit_square_either_winding() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(area(&sq), 1.0);
        let mut rev = sq;
        rev.reverse();
        assert_eq!(area(&rev), 1.0);
        assert!(signed_area2(&rev) < 0.0);
    }

    #[test]
    fn bow_tie_is_self_intersecting() {
        let bow = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert_eq!(self_intersection(&bow), Some((0, 2)));
    }

    #[test]
    fn concave_simple_polygon_is_simple() {
        let l = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]];
        assert_eq!(self_intersection(&l), None);
    }

    #[test]
    fn spike_back_along_an_edge_is_caught() {
        let spike = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        assert!(self_intersection(&spike).is_some());
    }

    #[test]
    fn normalization_drops_collinear_points_and_orients_ccw() {
        let sq = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.5], [1.0, 0.0]];
        let out = normalized_ccw(&sq);
        assert_eq!(out.len(), 4);
        assert!(signed_area2(&out) > 0.0);
    }
}
