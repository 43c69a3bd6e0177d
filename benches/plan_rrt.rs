//! RRT on narrow passage 1 (maps/narrow-passage-1.yaml, geometry inline), timed in Rust on one thread: the
//! profiling target for the planner's hot loop (`cargo bench --bench plan_rrt [-- RUNS [ALGORITHM]]`).
//! Prints the median plan time, tree size and iterations over seeds 1..RUNS and a checksum of the paths, so
//! that a speed change that alters any path shows up.

use std::time::Instant;

use dualcarry_core::{config_of, plan, Algorithm, Formation, Obstacle, PlanParams, Problem, World, WorldSpec};

/// The pair centred on `(x, y)` heading `yaw_deg`, its UAVs `d` apart (a map's start or goal).
fn pair(x: f64, y: f64, yaw_deg: f64, d: f64) -> [f64; 4] {
    config_of(&[x, y, yaw_deg.to_radians(), d])
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let runs: u64 = args.first().and_then(|s| s.parse().ok()).unwrap_or(50);
    let algorithm = Algorithm::parse(args.get(1).map_or("rrt", String::as_str)).expect("algorithm name");
    let formation =
        Formation { ideal_distance: 3.0, min_distance: 2.2, max_distance: 3.4, uav_radius: 0.5, object_width: 0.4 };
    let rect = |x0: f64, y0: f64, x1: f64, y1: f64| Obstacle::Polygon(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]);
    let world = World::new(WorldSpec {
        border: vec![[0.0, 0.0], [40.0, 0.0], [40.0, 20.0], [0.0, 20.0]],
        obstacles: vec![rect(19.0, 0.0, 21.0, 9.0), rect(19.0, 11.0, 21.0, 20.0)],
        formation,
    })
    .expect("narrow passage 1 builds");
    let problem = Problem::on_world(&world, pair(6.0, 10.0, 90.0, 3.0), pair(34.0, 10.0, 90.0, 3.0));
    let guide = [[6.0, 10.0], [20.0, 10.0], [34.0, 10.0]];
    let (mut times, mut nodes, mut iters) = (Vec::new(), Vec::new(), Vec::new());
    let mut checksum = 0u64;
    let mut successes = 0;
    for seed in 1..=runs {
        let params = PlanParams { seed, ..PlanParams::for_algorithm(algorithm) };
        let clock = Instant::now();
        let out = plan(&world, &problem, Some(&guide), &params).expect("plan runs");
        times.push(clock.elapsed().as_secs_f64());
        nodes.push(out.tree_nodes.len() as f64);
        iters.push(out.iterations as f64);
        successes += out.success as usize;
        for q in &out.path {
            for v in q {
                checksum = checksum.rotate_left(5) ^ v.to_bits();
            }
        }
    }
    println!(
        "{} narrow-passage-1, {runs} seeds: median {:.2} ms, tree {:.0} nodes, {:.0} iterations, success {successes}/{runs}, path checksum {checksum:016x}",
        algorithm.name(),
        median(times) * 1e3,
        median(nodes),
        median(iters),
    );
}
