//! The free area of a map, counted on a grid of cell centres.

use super::World;

/// Fine cells per block side at the coarsest level of [`World::free_cells`].
const COARSEST_BLOCK: usize = 32;

impl World {
    /// How many of the cell centres `(xs[i], ys[j])` (a regular grid `resolution` apart whose first cell has its
    /// lower-left corner at `origin`) have a positive clearance: the free cells of `Map.free_area`. Counted coarse
    /// to fine: a block of cells whose centre is farther from every obstacle and the border than the block's half
    /// diagonal is free as a whole (clearance is a distance), so only the blocks near an edge are split, down to
    /// single cells, which are tested at their own centres; the count is the fine grid's.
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
            let half_diagonal = (size as f64 * resolution) * 0.5f64.sqrt();
            let half = size as f64 / 2.0;
            let mut rest = Vec::new();
            for &[i, j] in &blocks {
                let centre = [(i as f64 + half) * resolution + origin[0], (j as f64 + half) * resolution + origin[1]];
                if self.clearance(centre) > half_diagonal {
                    free += ((nx.min(i + size) - i) * (ny.min(j + size) - j)) as u64;
                // cut at the far edges
                } else {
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
}
