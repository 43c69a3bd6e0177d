//! The search tree: nodes (both UAV positions), parents, costs, and kiddo k-d trees over the 4-D
//! configurations for nearest-neighbour queries: a balanced immutable tree over most nodes, rebuilt when the
//! nodes added since (kept in a small mutable tree) reach a quarter of it. Most samples lie far from the
//! tree, where a k-d tree's exact search backtracks through many leaves; kiddo's immutable layout does that
//! about twice as fast as its mutable one, which also does not rebalance as the tree grows.

use kiddo::{ImmutableKdTree, MutableKdTree, SquaredEuclidean};

/// The recent part is folded into the balanced part when it reaches this share of it (and at least
/// `MIN_RECENT` nodes): amortised rebuilding keeps most queries on kiddo's faster immutable layout.
const RECENT_SHARE: usize = 4;
const MIN_RECENT: usize = 128;

use super::Config;

/// Marks the root's parent.
pub const NO_PARENT: u32 = u32::MAX;

pub struct Tree {
    nodes: Vec<Config>,
    parents: Vec<u32>,
    costs: Vec<f64>,
    /// Balanced k-d tree over `nodes[..frozen]` (items are node indices).
    balanced: Option<ImmutableKdTree<f64, 4>>,
    frozen: usize,
    /// Nodes added since the last rebuild.
    recent: Option<MutableKdTree<f64, 4>>,
}

impl Tree {
    pub fn new(root: Config, root_cost: f64, capacity: usize) -> Tree {
        let mut nodes = Vec::with_capacity(capacity);
        nodes.push(root);
        let recent = Some(MutableKdTree::<f64, 4>::new_from_slice(&nodes).expect("one finite point builds a k-d tree"));
        let mut parents = Vec::with_capacity(capacity);
        parents.push(NO_PARENT);
        let mut costs = Vec::with_capacity(capacity);
        costs.push(root_cost);
        Tree { nodes, parents, costs, balanced: None, frozen: 0, recent }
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
        self.nodes.push(q);
        let pending = self.nodes.len() - self.frozen;
        if pending >= MIN_RECENT.max(self.frozen / RECENT_SHARE) {
            self.balanced =
                Some(ImmutableKdTree::<f64, 4>::new_from_slice(&self.nodes).expect("finite points build a k-d tree"));
            self.frozen = self.nodes.len();
            self.recent = None;
        } else {
            match &mut self.recent {
                Some(recent) => recent.add(&q, i as u32).expect("k-d tree insertion of a finite point"),
                None => {
                    // new_from_slice numbers its items from 0: swap that item for the node's own index.
                    let mut fresh = MutableKdTree::<f64, 4>::new_from_slice(&[q]).expect("a finite point");
                    fresh.remove(&q, 0);
                    fresh.add(&q, i as u32).expect("k-d tree insertion of a finite point");
                    self.recent = Some(fresh);
                }
            }
        }
        self.parents.push(parent as u32);
        self.costs.push(cost);
        i
    }

    /// The node nearest to `q` (4-D Euclidean) and its squared distance.
    pub fn nearest(&self, q: &Config) -> (usize, f64) {
        let mut best = (usize::MAX, f64::INFINITY);
        if let Some(b) = &self.balanced {
            let f = b.query(q).nearest_one::<SquaredEuclidean<f64>>().execute();
            best = (f.item as usize, f.distance);
        }
        if let Some(r) = &self.recent {
            let f = r.query(q).nearest_one::<SquaredEuclidean<f64>>().execute();
            if f.distance < best.1 || best.0 == usize::MAX {
                best = (f.item as usize, f.distance);
            }
        }
        best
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
