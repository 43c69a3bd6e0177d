//! The search tree: nodes (both UAV positions), parents, costs, and a kiddo k-d tree over the 4-D
//! configurations for nearest-neighbour queries.

use kiddo::{MutableKdTree, SquaredEuclidean};

use super::Config;

/// Marks the root's parent.
pub const NO_PARENT: u32 = u32::MAX;

pub struct Tree {
    nodes: Vec<Config>,
    parents: Vec<u32>,
    costs: Vec<f64>,
    index: MutableKdTree<f64, 4>,
}

impl Tree {
    pub fn new(root: Config, root_cost: f64, capacity: usize) -> Tree {
        let mut nodes = Vec::with_capacity(capacity);
        nodes.push(root);
        let index = MutableKdTree::<f64, 4>::new_from_slice(&nodes).expect("one finite point builds a k-d tree");
        let mut parents = Vec::with_capacity(capacity);
        parents.push(NO_PARENT);
        let mut costs = Vec::with_capacity(capacity);
        costs.push(root_cost);
        Tree { nodes, parents, costs, index }
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn node(&self, i: usize) -> &Config {
        &self.nodes[i]
    }

    pub fn cost(&self, i: usize) -> f64 {
        self.costs[i]
    }

    pub fn nodes(&self) -> &[Config] {
        &self.nodes
    }

    pub fn parents(&self) -> &[u32] {
        &self.parents
    }

    /// Add a node under `parent`; returns its index.
    pub fn add(&mut self, q: Config, cost: f64, parent: usize) -> usize {
        let i = self.nodes.len();
        self.index.add(&q, i as u32).expect("k-d tree insertion of a finite point");
        self.nodes.push(q);
        self.parents.push(parent as u32);
        self.costs.push(cost);
        i
    }

    /// The node nearest to `q` (4-D Euclidean) and its squared distance.
    pub fn nearest(&self, q: &Config) -> (usize, f64) {
        let found = self.index.query(q).nearest_one::<SquaredEuclidean<f64>>().execute();
        (found.item as usize, found.distance)
    }

    /// The path from the root to node `i`.
    pub fn path_to(&self, mut i: usize) -> Vec<Config> {
        let mut path = Vec::new();
        loop {
            path.push(self.nodes[i]);
            let p = self.parents[i];
            if p == NO_PARENT {
                break;
            }
            i = p as usize;
        }
        path.reverse();
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_matches_a_linear_scan() {
        let mut tree = Tree::new([0.0; 4], 0.0, 16);
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 20.0
        };
        for i in 0..2000 {
            let q = [next(), next(), next(), next()];
            tree.add(q, 0.0, i / 2);
        }
        for _ in 0..200 {
            let q = [next(), next(), next(), next()];
            let (i, d2) = tree.nearest(&q);
            let best = tree
                .nodes()
                .iter()
                .map(|n| (0..4).map(|k| (n[k] - q[k]).powi(2)).sum::<f64>())
                .fold(f64::INFINITY, f64::min);
            assert!((d2 - best).abs() < 1e-12, "kd {d2} vs scan {best}");
            let n = tree.node(i);
            assert!(((0..4).map(|k| (n[k] - q[k]).powi(2)).sum::<f64>() - best).abs() < 1e-12);
        }
        let path = tree.path_to(1500);
        assert_eq!(path[0], [0.0; 4]);
        assert_eq!(*path.last().unwrap(), *tree.node(1500));
    }
}
