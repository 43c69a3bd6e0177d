//! The search tree: nodes (both UAV positions), parents, costs, and kiddo k-d trees over the 4-D
//! configurations for nearest-neighbour queries: a balanced immutable tree over most nodes, rebuilt when the
//! nodes added since (kept in a small mutable tree) reach a quarter of it. Most samples lie far from the
//! tree, where a k-d tree's exact search backtracks through many leaves; kiddo's immutable layout does that
//! about twice as fast as its mutable one, which also does not rebalance as the tree grows.
//!
//! Three ways to ask, each answering exactly as a linear scan would: `nearest` (an ordered sample),
//! `nearest_either` (an unordered sample: one query of an index holding every node under both assignments,
//! instead of two queries) and `nearest_to_target` (the goal sample: the goal's nearest node is kept up to
//! date as nodes are added, no query at all). The indices are built lazily, so a planner that never draws
//! ordered samples (RRT, T-RRT away from the goal) never builds the plain one.

use kiddo::{ImmutableKdTree, MutableKdTree, SquaredEuclidean};

/// The recent part is folded into the balanced part when it reaches this share of it (and at least
/// `MIN_RECENT` entries): amortised rebuilding keeps most queries on kiddo's faster immutable layout.
const RECENT_SHARE: usize = 4;
const MIN_RECENT: usize = 128;

use super::Config;

/// Marks the root's parent.
pub const NO_PARENT: u32 = u32::MAX;

#[inline]
fn squared_distance(a: &Config, b: &Config) -> f64 {
    (0..4).map(|k| (a[k] - b[k]) * (a[k] - b[k])).sum()
}

/// The configuration with the two UAVs' roles exchanged.
#[inline]
fn swapped(q: &Config) -> Config {
    [q[2], q[3], q[0], q[1]]
}

/// One nearest-neighbour index over the tree's nodes: a balanced immutable k-d tree over the first `frozen`
/// nodes and a mutable one over those added since. Built lazily: it takes in the nodes added since its last
/// query when it is next queried, so an index a planner never asks costs nothing. A *mirrored* index holds
/// every node twice, as it is (item 2i) and with its UAVs exchanged (item 2i + 1): one query then answers
/// "the nearest node under either assignment of an unordered sample's targets", which costs little more than
/// one plain query instead of two.
#[derive(Default)]
struct Index {
    mirrored: bool,
    balanced: Option<ImmutableKdTree<f64, 4>>,
    frozen: usize,
    recent: Option<MutableKdTree<f64, 4>>,
    /// Nodes taken in so far.
    absorbed: usize,
}

impl Index {
    fn new(mirrored: bool) -> Index {
        Index { mirrored, ..Index::default() }
    }

    /// Take in `nodes[self.absorbed..]`.
    fn sync(&mut self, nodes: &[Config]) {
        if self.absorbed == nodes.len() {
            return;
        }
        if nodes.len() - self.frozen >= MIN_RECENT.max(self.frozen / RECENT_SHARE) || !self.add_all_recent(nodes) {
            self.rebuild(nodes);
        }
        self.absorbed = nodes.len();
    }

    /// Fold every node into the balanced tree (kiddo's immutable layout accepts any finite points).
    fn rebuild(&mut self, nodes: &[Config]) {
        let built = if self.mirrored {
            let both: Vec<Config> = nodes.iter().flat_map(|q| [*q, swapped(q)]).collect();
            ImmutableKdTree::<f64, 4>::new_from_slice(&both)
        } else {
            ImmutableKdTree::<f64, 4>::new_from_slice(nodes)
        };
        self.balanced = Some(built.expect("finite points build a k-d tree"));
        self.frozen = nodes.len();
        self.recent = None;
    }

    /// Add `nodes[self.absorbed..]` to the mutable part. False when kiddo's mutable tree refuses a point: its
    /// buckets have a hard size (32) and split on one coordinate chosen by depth, so more than 32 nodes
    /// sharing that coordinate exactly (a pair moving straight along an axis toward the goal sample) cannot be
    /// split; the caller then rebuilds the balanced tree instead.
    fn add_all_recent(&mut self, nodes: &[Config]) -> bool {
        for (i, q) in nodes.iter().enumerate().skip(self.absorbed) {
            let ok = if self.mirrored {
                self.add_recent(q, 2 * i as u32) && self.add_recent(&swapped(q), 2 * i as u32 + 1)
            } else {
                self.add_recent(q, i as u32)
            };
            if !ok {
                return false;
            }
        }
        true
    }

    fn add_recent(&mut self, q: &Config, item: u32) -> bool {
        match &mut self.recent {
            Some(recent) => recent.add(q, item).is_ok(),
            None => {
                // new_from_slice numbers its items from 0: swap that item for the wanted one.
                let mut fresh = MutableKdTree::<f64, 4>::new_from_slice(&[*q]).expect("a finite point");
                fresh.remove(q, 0);
                let ok = fresh.add(q, item).is_ok();
                self.recent = Some(fresh);
                ok
            }
        }
    }

    /// The nearest item to `q` and its squared distance.
    fn nearest(&self, q: &Config) -> (usize, f64) {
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
}

pub struct Tree {
    nodes: Vec<Config>,
    parents: Vec<u32>,
    costs: Vec<f64>,
    plain: Index,
    mirrored: Index,
    /// A fixed query point (the goal) and its nearest node so far, kept up to date as nodes are added.
    target: Option<(Config, usize, f64)>,
}

impl Tree {
    pub fn new(root: Config, root_cost: f64, capacity: usize) -> Tree {
        let mut nodes = Vec::with_capacity(capacity);
        nodes.push(root);
        let mut parents = Vec::with_capacity(capacity);
        parents.push(NO_PARENT);
        let mut costs = Vec::with_capacity(capacity);
        costs.push(root_cost);
        Tree { nodes, parents, costs, plain: Index::new(false), mirrored: Index::new(true), target: None }
    }

    /// Keep track of the node nearest to `target` as nodes are added (`nearest_to_target`).
    pub fn track_target(&mut self, target: Config) {
        let mut best = (0, f64::INFINITY);
        for (i, q) in self.nodes.iter().enumerate() {
            let d = squared_distance(q, &target);
            if d < best.1 {
                best = (i, d);
            }
        }
        self.target = Some((target, best.0, best.1));
    }

    /// The node nearest to the tracked target and its squared distance (the earliest node on a tie).
    pub fn nearest_to_target(&self) -> Option<(usize, f64)> {
        self.target.map(|(_, i, d)| (i, d))
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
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
        self.parents.push(parent as u32);
        self.costs.push(cost);
        if let Some((target, best, d)) = &mut self.target {
            let dq = squared_distance(&q, target);
            if dq < *d {
                (*best, *d) = (i, dq);
            }
        }
        i
    }

    /// The node nearest to `q` (4-D Euclidean) and its squared distance.
    pub fn nearest(&mut self, q: &Config) -> (usize, f64) {
        self.plain.sync(&self.nodes);
        self.plain.nearest(q)
    }

    /// The node nearest to `q` or to `q` with its UAVs exchanged, whichever is nearer: the node's index,
    /// whether the exchanged assignment won, and the squared distance.
    pub fn nearest_either(&mut self, q: &Config) -> (usize, bool, f64) {
        self.mirrored.sync(&self.nodes);
        let (item, d) = self.mirrored.nearest(q);
        // Item 2i + 1 is node i exchanged: its distance to q is node i's distance to q exchanged.
        (item / 2, item % 2 == 1, d)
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

    fn scan(tree: &Tree, q: &Config) -> f64 {
        tree.nodes().iter().map(|n| squared_distance(n, q)).fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn nearest_matches_a_linear_scan() {
        let mut tree = Tree::new([0.0; 4], 0.0, 16);
        let goal = [19.0, 19.0, 17.0, 18.0];
        tree.track_target(goal);
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 20.0
        };
        for i in 0..2000 {
            let q = [next(), next(), next(), next()];
            tree.add(q, 0.0, i / 2);
            // Queries between insertions exercise the lazy catching-up of both indices and their rebuilds.
            if i % 97 == 0 || i > 1990 {
                let q = [next(), next(), next(), next()];
                let (j, d2) = tree.nearest(&q);
                assert!((d2 - scan(&tree, &q)).abs() < 1e-12, "kd {d2} vs scan {}", scan(&tree, &q));
                assert!((squared_distance(tree.node(j), &q) - d2).abs() < 1e-12);
                let (k, exchanged, e2) = tree.nearest_either(&q);
                let best = scan(&tree, &q).min(scan(&tree, &swapped(&q)));
                assert!((e2 - best).abs() < 1e-12, "mirrored {e2} vs scan {best}");
                let target = if exchanged { swapped(&q) } else { q };
                assert!((squared_distance(tree.node(k), &target) - best).abs() < 1e-12);
                let (g, g2) = tree.nearest_to_target().unwrap();
                assert_eq!(g2, scan(&tree, &goal));
                assert_eq!(squared_distance(tree.node(g), &goal), g2);
            }
        }
        let path = tree.path_to(1500);
        assert_eq!(path[0], [0.0; 4]);
        assert_eq!(*path.last().unwrap(), *tree.node(1500));
    }

    #[test]
    fn nodes_sharing_coordinates_do_not_break_the_index() {
        // A pair flying straight along an axis: every node has the same y1, x2 and y2, which kiddo's mutable
        // tree cannot split into buckets of 32; the index must fall back to rebuilding, not panic.
        let mut tree = Tree::new([0.0, 5.0, 2.6, 5.0], 0.0, 16);
        for i in 1..400 {
            let x = 0.01 * i as f64;
            tree.add([x, 5.0, 2.6, 5.0], 0.0, i - 1);
            let q = [0.5 + 0.007 * i as f64, 5.1, 2.5, 4.9];
            let (j, d2) = tree.nearest(&q);
            assert_eq!(d2, scan(&tree, &q));
            assert_eq!(squared_distance(tree.node(j), &q), d2);
            let (_, _, e2) = tree.nearest_either(&q);
            assert_eq!(e2, scan(&tree, &q).min(scan(&tree, &swapped(&q))));
        }
    }
}
