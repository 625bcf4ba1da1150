//! RRT* for a three-omniwheel base among polygon obstacles, with exact
//! time-optimal steering and a pluggable nearest-neighbour metric.
//!
//! # Scenario
//!
//! A 20 × 12 room (model units: the robot's centre-to-wheel distance is 1)
//! with five convex polygon obstacles. The robot is a disc of radius 1 for
//! collision. It starts at the lower left facing +x and must reach a pose in
//! the upper middle, behind a wall, with a different heading.
//!
//! # Planner
//!
//! RRT* with k-nearest near sets (`k = ⌈K_RRT · ln n⌉`), all neighbour
//! queries done by brute-force linear scan over the tree:
//!
//! * **steering / edges**: `Table::solve`, the exact time-optimal
//!   trajectory between two configurations `(x, y, θ)` (re-solved from the
//!   table's stored parameters where it can, by [`omnisynth::solve`] where it
//!   cannot; the same optimum either way); an edge is valid when
//!   the robot's disc stays in the room and off every obstacle at every pose of
//!   `sample_many(0.05)`; its cost is the exact trajectory time;
//! * **metric** (nearest neighbour, steer-distance limit, near-set ranking,
//!   choose-parent and rewire filtering), one of
//!   * `table`: the omnisynth synthesis table, `Table::embedded().cost(a, b)`,
//!     an interpolated optimal time (symmetric: `T(a→b) = T(b→a)` by time
//!     reversal);
//!   * `euclid`: `|Δp| + 0.5·|Δθ|`, the usual SE(2) baseline (OMPL's default
//!     weights).
//!
//! Both runs use the same seed, so they see the same random samples, and both
//! report path costs as sums of *exact* edge times, so the comparison is fair.
//! The metric only decides which pairs get an exact solve and which candidates
//! are skipped.
//!
//! # Run
//!
//! ```text
//! cargo run --release --example planner [-- SEED]
//! ```
//!
//! With `PLANNER_STEER=solve` in the environment the edges are steered with
//! plain `solve` instead of `Table::solve` (same optimum, for timing them
//! against each other).
//!
//! It takes about 10 s on two cores; nearly all of it is exact solves
//! (a few ms each), while the table's metric evaluations cost tens of ns.

use anyhow::{bail, Context, Result};
use omnisynth::internal::model::wrap_angle;
use omnisynth::table::Table;
use omnisynth::{solve, Pose, Trajectory};
use omnisynth_testkit::Rng as SplitMix64;
use std::cell::Cell;
use std::collections::HashMap;
use std::f64::consts::PI;
use std::time::Instant;

// ---------------------------------------------------------------- parameters

/// Default seed of the sample stream (the same for both metrics); the first
/// command-line argument, if any, replaces it.
const SEED: u64 = 0x5EED_0F0B;
/// RRT* iterations (random samples drawn).
const SAMPLES: usize = 1000;
/// Probability of sampling the goal itself.
const GOAL_BIAS: f64 = 0.05;
/// Steer-distance limit: a new node is at most this far (in the metric) from its nearest node.
const STEER: f64 = 3.0;
/// Pairs farther apart than this (in the metric) are never solved exactly.
const CONNECT_RADIUS: f64 = 4.0;
/// k-nearest constant: `k = ⌈K_RRT · ln n⌉`, above the `e·(1 + 1/d)` ≈ 3.62 needed for `d = 3`.
const K_RRT: f64 = 3.7;
/// Time step for collision sampling along an edge.
const COLLISION_STEP: f64 = 0.05;
/// Robot disc radius.
const ROBOT_RADIUS: f64 = 1.0;
/// Heading weight of the Euclidean baseline metric.
const EUCLID_HEADING_WEIGHT: f64 = 0.5;

// ---------------------------------------------------------------- scenario

/// A point in the plane.
type P2 = (f64, f64);

/// The room and its obstacles.
struct World {
    width: f64,
    height: f64,
    /// Convex polygons, counter-clockwise.
    obstacles: Vec<Vec<P2>>,
}

impl World {
    fn scenario() -> World {
        let obstacles = vec![
            // A wall rising from the floor between start and goal.
            vec![(6.0, 0.0), (7.2, 0.0), (7.2, 7.2), (6.0, 7.6)],
            // A block hanging from the ceiling, leaving a passage under it.
            vec![(9.0, 9.6), (10.6, 9.4), (10.8, 12.0), (9.0, 12.0)],
            // A triangle in the lower middle.
            vec![(10.0, 2.5), (13.5, 1.8), (12.2, 5.4)],
            // A hexagon in the lower right.
            vec![(16.0, 3.0), (17.5, 3.6), (17.6, 5.2), (16.2, 6.2), (14.9, 5.4), (14.8, 3.8)],
            // A tilted box right of the goal.
            vec![(15.5, 8.0), (17.8, 8.6), (17.3, 10.6), (15.0, 10.0)],
        ];
        World { width: 20.0, height: 12.0, obstacles }
    }

    /// True when the robot's disc centred at `(x, y)` is inside the room and off every obstacle.
    fn disc_free(&self, x: f64, y: f64) -> bool {
        let r = ROBOT_RADIUS;
        if x < r || y < r || x > self.width - r || y > self.height - r {
            return false;
        }
        self.obstacles.iter().all(|poly| polygon_distance(poly, (x, y)) > r)
    }

    fn pose_free(&self, p: &Pose) -> bool {
        self.disc_free(p.x, p.y)
    }

    /// True when every sampled pose of the trajectory is collision-free.
    fn trajectory_free(&self, t: &Trajectory) -> bool {
        t.sample_many(COLLISION_STEP).iter().all(|p| self.pose_free(p))
    }
}

/// Distance from `q` to a convex counter-clockwise polygon (0 inside).
fn polygon_distance(poly: &[P2], q: P2) -> f64 {
    let mut inside = true;
    let mut best = f64::INFINITY;
    for i in 0..poly.len() {
        let a = poly[i];
        let b = poly[(i + 1) % poly.len()];
        let (ex, ey) = (b.0 - a.0, b.1 - a.1);
        let (qx, qy) = (q.0 - a.0, q.1 - a.1);
        if ex * qy - ey * qx < 0.0 {
            inside = false;
        }
        let s = ((qx * ex + qy * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
        best = best.min((qx - s * ex).hypot(qy - s * ey));
    }
    if inside {
        0.0
    } else {
        best
    }
}

// ---------------------------------------------------------------- RNG

// ---------------------------------------------------------------- metrics

/// A cost estimate between configurations, counted.
trait Metric {
    fn name(&self) -> &'static str;
    /// Estimated time from `a` to `b`.
    fn eval(&self, a: &Pose, b: &Pose) -> f64;
    /// A cheap lower bound on `eval`, used to skip evaluations in linear scans.
    fn prefilter(&self, a: &Pose, b: &Pose) -> f64;
    /// Evaluations so far.
    fn evals(&self) -> u64;
}

/// The omnisynth table as cost-to-go.
struct TableMetric {
    table: &'static Table,
    evals: Cell<u64>,
    /// Queries outside the table extent (answered by the exact solver inside `cost`).
    outside: Cell<u64>,
}

impl Metric for TableMetric {
    fn name(&self) -> &'static str {
        "table"
    }

    fn eval(&self, a: &Pose, b: &Pose) -> f64 {
        self.evals.set(self.evals.get() + 1);
        if !self.table.covers(&a.relative(b)) {
            self.outside.set(self.outside.get() + 1);
        }
        // Only non-finite poses fail, and the planner never makes them.
        self.table.cost(a, b).unwrap_or(f64::INFINITY)
    }

    fn prefilter(&self, a: &Pose, b: &Pose) -> f64 {
        // Global bound on the exact time (docs/MATH.md §2): max(|Δθ|, (3/4)|Δp|).
        let dp = (a.x - b.x).hypot(a.y - b.y);
        wrap_angle(a.theta - b.theta).abs().max(0.75 * dp)
    }

    fn evals(&self) -> u64 {
        self.evals.get()
    }
}

/// `|Δp| + w·|Δθ|`.
struct EuclidMetric {
    evals: Cell<u64>,
}

impl Metric for EuclidMetric {
    fn name(&self) -> &'static str {
        "euclid"
    }

    fn eval(&self, a: &Pose, b: &Pose) -> f64 {
        self.evals.set(self.evals.get() + 1);
        (a.x - b.x).hypot(a.y - b.y) + EUCLID_HEADING_WEIGHT * wrap_angle(a.theta - b.theta).abs()
    }

    fn prefilter(&self, a: &Pose, b: &Pose) -> f64 {
        (a.x - b.x).hypot(a.y - b.y)
    }

    fn evals(&self) -> u64 {
        self.evals.get()
    }
}

// ---------------------------------------------------------------- tree

struct Node {
    pose: Pose,
    parent: Option<usize>,
    /// Exact time of the edge from the parent.
    edge: f64,
    /// Exact time from the root.
    cost: f64,
    children: Vec<usize>,
}

struct Tree {
    nodes: Vec<Node>,
}

impl Tree {
    fn new(root: Pose) -> Tree {
        Tree {
            nodes: vec![Node {
                pose: root,
                parent: None,
                edge: 0.0,
                cost: 0.0,
                children: Vec::new(),
            }],
        }
    }

    fn add(&mut self, pose: Pose, parent: usize, edge: f64) -> usize {
        let id = self.nodes.len();
        let cost = self.nodes[parent].cost + edge;
        self.nodes.push(Node { pose, parent: Some(parent), edge, cost, children: Vec::new() });
        self.nodes[parent].children.push(id);
        id
    }

    /// Re-hang `x` under `parent` with a new edge time and update the subtree's costs.
    fn rewire(&mut self, x: usize, parent: usize, edge: f64) {
        if let Some(old) = self.nodes[x].parent {
            self.nodes[old].children.retain(|&c| c != x);
        }
        self.nodes[x].parent = Some(parent);
        self.nodes[x].edge = edge;
        self.nodes[parent].children.push(x);
        let mut stack = vec![x];
        while let Some(n) = stack.pop() {
            let p = self.nodes[n].parent.expect("non-root");
            self.nodes[n].cost = self.nodes[p].cost + self.nodes[n].edge;
            stack.extend(self.nodes[n].children.iter().copied());
        }
    }

    /// The poses from the root to `n`.
    fn path_to(&self, mut n: usize) -> Vec<Pose> {
        let mut out = vec![self.nodes[n].pose];
        while let Some(p) = self.nodes[n].parent {
            out.push(self.nodes[p].pose);
            n = p;
        }
        out.reverse();
        out
    }

    /// The `k` nodes nearest to `q` (metric from node to `q`) within `radius`,
    /// nearest first, by linear scan.
    fn k_nearest(&self, metric: &dyn Metric, q: &Pose, k: usize, radius: f64) -> Vec<(usize, f64)> {
        let mut best: Vec<(usize, f64)> = Vec::with_capacity(k + 1);
        for (i, n) in self.nodes.iter().enumerate() {
            let bound = if best.len() == k { best[k - 1].1 } else { radius };
            if metric.prefilter(&n.pose, q) > bound {
                continue;
            }
            let d = metric.eval(&n.pose, q);
            if d <= bound {
                let at = best.partition_point(|e| e.1 <= d);
                best.insert(at, (i, d));
                best.truncate(k);
            }
        }
        best
    }

    /// The nearest node to `q`, by linear scan. The node with the smallest
    /// prefilter bound is evaluated first, so the bound is tight from the
    /// start (and the table is rarely asked about far pairs, which it answers
    /// slowly, with the exact solver).
    fn nearest(&self, metric: &dyn Metric, q: &Pose) -> (usize, f64) {
        let prefilter = |i: usize| metric.prefilter(&self.nodes[i].pose, q);
        let seed = (0..self.nodes.len())
            .min_by(|&a, &b| prefilter(a).total_cmp(&prefilter(b)))
            .unwrap_or(0);
        let mut best = (seed, metric.eval(&self.nodes[seed].pose, q));
        for i in 0..self.nodes.len() {
            if i == seed || prefilter(i) > best.1 {
                continue;
            }
            let d = metric.eval(&self.nodes[i].pose, q);
            if d < best.1 {
                best = (i, d);
            }
        }
        best
    }
}

// ---------------------------------------------------------------- planner

/// What one planning run produced.
struct Outcome {
    metric: &'static str,
    wall_ms: f64,
    exact_solves: u64,
    /// Exact solves that returned an error, and the first message.
    solve_errors: u64,
    first_error: Option<String>,
    /// Wall time spent in exact solves and edge collision checks.
    solve_ms: f64,
    metric_evals: u64,
    nodes: usize,
    first_iteration: Option<usize>,
    first_cost: Option<f64>,
    /// The final path, root to goal, and its re-measured exact cost.
    path: Option<(Vec<Pose>, f64)>,
}

/// Exact steering with collision checking, counted and timed. Edges are
/// solved with `Table::solve` (the exact optimum, re-solved from the table's
/// stored parameters where a cell's corners agree, by `solve` otherwise).
struct Steer<'w> {
    world: &'w World,
    table: &'w Table,
    /// Steer with `Table::solve` (true) or with plain `solve` (false, for a
    /// before/after comparison: `PLANNER_STEER=solve`).
    seeded: bool,
    solves: u64,
    /// Solves that returned an error (treated as invalid edges), and the first message.
    errors: u64,
    first_error: Option<String>,
    /// Seconds spent in exact solves and collision checks.
    seconds: f64,
}

impl Steer<'_> {
    /// Exact time of a collision-free optimal trajectory from `a` to `b`, if there is one.
    fn edge(&mut self, a: &Pose, b: &Pose) -> Option<f64> {
        self.solves += 1;
        let clock = Instant::now();
        let solved = if self.seeded { self.table.solve(a, b) } else { solve(a, b) };
        let r = match solved {
            Ok(t) => self.world.trajectory_free(&t).then(|| t.time()),
            Err(e) => {
                self.errors += 1;
                self.first_error.get_or_insert_with(|| format!("{a:?} -> {b:?}: {e}"));
                None
            }
        };
        self.seconds += clock.elapsed().as_secs_f64();
        r
    }
}

/// The pose a fraction `s` of the way from `a` to `b` (heading the short way round).
fn interpolate(a: &Pose, b: &Pose, s: f64) -> Pose {
    Pose::new(
        a.x + s * (b.x - a.x),
        a.y + s * (b.y - a.y),
        wrap_angle(a.theta + s * wrap_angle(b.theta - a.theta)),
    )
}

/// Move from `from` towards `to` until the metric reaches `STEER` (bisection).
fn steer_towards(metric: &dyn Metric, from: &Pose, to: &Pose, dist: f64) -> Pose {
    if dist <= STEER {
        return *to;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..10 {
        let mid = 0.5 * (lo + hi);
        if metric.eval(from, &interpolate(from, to, mid)) <= STEER {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    interpolate(from, to, lo)
}

/// A collision-free sample: the goal with probability `GOAL_BIAS`, else uniform.
fn sample_free(rng: &mut SplitMix64, world: &World, goal: &Pose) -> Pose {
    if rng.unit() < GOAL_BIAS {
        return *goal;
    }
    loop {
        let p = Pose::new(
            rng.range(0.0, world.width),
            rng.range(0.0, world.height),
            rng.range(-PI, PI),
        );
        if world.pose_free(&p) {
            return p;
        }
    }
}

/// The goal links `(node, exact edge time)` and their best total.
fn best_goal(tree: &Tree, links: &[(usize, f64)]) -> Option<(usize, f64)> {
    links.iter().map(|&(n, t)| (n, tree.nodes[n].cost + t)).min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Exact edge results of one iteration: near node → time of a collision-free
/// edge to the new node, or `None` when it collides. Edge times and swept sets
/// are the same in both directions, so the rewire step reuses them.
type Tried = HashMap<usize, Option<f64>>;

/// Choose the cheapest collision-free parent for `q` among `near` (ranked by
/// `cost + metric`); candidates whose estimate is no better than the best
/// exact total found so far are skipped.
fn choose_parent(
    tree: &Tree,
    steer: &mut Steer,
    q: &Pose,
    near: &[(usize, f64)],
    tried: &mut Tried,
) -> Option<(usize, f64)> {
    let mut ranked: Vec<(usize, f64)> =
        near.iter().map(|&(i, d)| (i, tree.nodes[i].cost + d)).collect();
    ranked.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut best: Option<(usize, f64, f64)> = None; // (parent, edge, total)
    for (i, estimate) in ranked {
        if best.is_some_and(|b| estimate >= b.2) {
            break;
        }
        let edge = steer.edge(&tree.nodes[i].pose, q);
        tried.insert(i, edge);
        if let Some(t) = edge {
            let total = tree.nodes[i].cost + t;
            if best.is_none_or(|b| total < b.2) {
                best = Some((i, t, total));
            }
        }
    }
    best.map(|(i, t, _)| (i, t))
}

/// Re-hang near nodes under `new` where that is faster (filtered by the metric).
fn rewire_near(
    tree: &mut Tree,
    steer: &mut Steer,
    new: usize,
    near: &[(usize, f64)],
    tried: &Tried,
) {
    for &(x, d) in near {
        if Some(x) == tree.nodes[new].parent || tree.nodes[new].cost + d >= tree.nodes[x].cost {
            continue;
        }
        let edge = match tried.get(&x) {
            Some(&known) => known,
            None => steer.edge(&tree.nodes[new].pose, &tree.nodes[x].pose),
        };
        if let Some(t) = edge {
            if tree.nodes[new].cost + t < tree.nodes[x].cost - 1e-9 {
                tree.rewire(x, new, t);
            }
        }
    }
}

/// Run RRT* with the given metric.
fn plan(
    world: &World,
    start: &Pose,
    goal: &Pose,
    metric: &dyn Metric,
    seed: u64,
) -> Result<Outcome> {
    let clock = Instant::now();
    let mut rng = SplitMix64(seed);
    let mut tree = Tree::new(*start);
    let table = Table::embedded();
    let seeded = std::env::var("PLANNER_STEER").map_or(true, |v| v != "solve");
    let mut steer =
        Steer { world, table, seeded, solves: 0, errors: 0, first_error: None, seconds: 0.0 };
    let mut goal_links: Vec<(usize, f64)> = Vec::new();
    let mut first: Option<(usize, f64)> = None;

    for iteration in 1..=SAMPLES {
        let target = sample_free(&mut rng, world, goal);
        let (nearest, dist) = tree.nearest(metric, &target);
        let q = steer_towards(metric, &tree.nodes[nearest].pose, &target, dist);
        // Skip samples in collision and repeats of an existing node (the goal, sampled again).
        if !world.pose_free(&q) || tree.nodes[nearest].pose.distance(&q) < 1e-9 {
            continue;
        }
        let k = (K_RRT * ((tree.nodes.len() + 1) as f64).ln()).ceil().max(1.0) as usize;
        let mut near = tree.k_nearest(metric, &q, k, CONNECT_RADIUS);
        if !near.iter().any(|&(i, _)| i == nearest) {
            near.push((nearest, metric.eval(&tree.nodes[nearest].pose, &q)));
        }
        let mut tried = Tried::new();
        let Some((parent, edge)) = choose_parent(&tree, &mut steer, &q, &near, &mut tried) else {
            continue;
        };
        let new = tree.add(q, parent, edge);
        rewire_near(&mut tree, &mut steer, new, &near, &tried);

        try_goal(&tree, &mut steer, metric, new, goal, &mut goal_links);
        if first.is_none() {
            first = best_goal(&tree, &goal_links).map(|(_, c)| (iteration, c));
        }
    }

    let path = match best_goal(&tree, &goal_links) {
        Some((n, _)) => {
            let mut poses = tree.path_to(n);
            // The last node is the goal itself when a goal sample was added to the tree.
            if poses.last().is_none_or(|p| p.distance(goal) > 1e-12) {
                poses.push(*goal);
            }
            let cost = verify_path(world, &poses)?;
            Some((poses, cost))
        }
        None => None,
    };
    Ok(Outcome {
        metric: metric.name(),
        wall_ms: clock.elapsed().as_secs_f64() * 1e3,
        exact_solves: steer.solves,
        solve_errors: steer.errors,
        first_error: steer.first_error,
        solve_ms: steer.seconds * 1e3,
        metric_evals: metric.evals(),
        nodes: tree.nodes.len(),
        first_iteration: first.map(|f| f.0),
        first_cost: first.map(|f| f.1),
        path,
    })
}

/// Link node `n` to the goal when it is within reach and could improve the best path.
fn try_goal(
    tree: &Tree,
    steer: &mut Steer,
    metric: &dyn Metric,
    n: usize,
    goal: &Pose,
    links: &mut Vec<(usize, f64)>,
) {
    let pose = tree.nodes[n].pose;
    if pose.distance(goal) < 1e-12 {
        links.push((n, 0.0));
        return;
    }
    let d = metric.eval(&pose, goal);
    let best = best_goal(tree, links).map_or(f64::INFINITY, |b| b.1);
    if d > CONNECT_RADIUS || tree.nodes[n].cost + d >= best {
        return;
    }
    if let Some(t) = steer.edge(&pose, goal) {
        links.push((n, t));
    }
}

/// Re-solve every edge of a path, check it, and return the exact total time.
fn verify_path(world: &World, poses: &[Pose]) -> Result<f64> {
    let mut total = 0.0;
    for w in poses.windows(2) {
        let t = solve(&w[0], &w[1]).context("re-solving a path edge")?;
        if !world.trajectory_free(&t) {
            bail!("path edge {:?} -> {:?} collides", w[0], w[1]);
        }
        total += t.time();
    }
    Ok(total)
}

// ---------------------------------------------------------------- report

fn fmt_pose(p: &Pose) -> String {
    format!("({:.2}, {:.2}, {:.2})", p.x, p.y, p.theta)
}

fn print_outcome(o: &Outcome) {
    let opt = |v: Option<String>| v.unwrap_or_else(|| "-".into());
    println!(
        "{:<8} {:>8.0} {:>9.0} {:>7} {:>12} {:>6} {:>6} {:>9} {:>10} {:>10} {:>9}",
        o.metric,
        o.wall_ms,
        o.solve_ms,
        o.exact_solves,
        o.metric_evals,
        o.nodes,
        if o.path.is_some() { "yes" } else { "no" },
        opt(o.first_iteration.map(|i| i.to_string())),
        opt(o.first_cost.map(|c| format!("{c:.3}"))),
        opt(o.path.as_ref().map(|p| format!("{:.3}", p.1))),
        opt(o.path.as_ref().map(|p| p.0.len().to_string())),
    );
}

/// The seed: the first argument (decimal or `0x` hex), else [`SEED`].
fn seed_from_args() -> Result<u64> {
    let Some(arg) = std::env::args().nth(1) else { return Ok(SEED) };
    let parsed = match arg.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16),
        None => arg.parse(),
    };
    parsed.with_context(|| format!("the seed must be an integer, got {arg:?}"))
}

fn main() -> Result<()> {
    let seed = seed_from_args()?;
    let world = World::scenario();
    let start = Pose::new(2.5, 2.5, 0.0);
    let goal = Pose::new(11.5, 8.0, 2.5);
    for (what, p) in [("start", &start), ("goal", &goal)] {
        if !world.pose_free(p) {
            bail!("the {what} pose {} is in collision", fmt_pose(p));
        }
    }
    let table = Table::embedded();
    let spec = table.spec();

    println!(
        "RRT* for an omni base: {} x {} room, {} convex obstacles, robot disc radius {ROBOT_RADIUS}",
        world.width,
        world.height,
        world.obstacles.len()
    );
    println!("start {}  goal {}", fmt_pose(&start), fmt_pose(&goal));
    println!(
        "table: extent {}, {} xy cells, {} heading cells",
        spec.extent, spec.xy_cells, spec.theta_cells
    );
    println!(
        "samples {SAMPLES}, seed {seed:#x}, goal bias {GOAL_BIAS}, steer {STEER}, connect radius {CONNECT_RADIUS}, k = ceil({K_RRT} ln n)"
    );
    let lb = table.lower_bound(&start, &goal)?;
    let free = solve(&start, &goal)?;
    println!(
        "reference (no obstacles): table lower bound {lb:.3}, exact optimal time {:.3} ({}, {})",
        free.time(),
        free.family(),
        free.structure()
    );
    println!();

    let table_metric = TableMetric { table, evals: Cell::new(0), outside: Cell::new(0) };
    let euclid_metric = EuclidMetric { evals: Cell::new(0) };
    let a = plan(&world, &start, &goal, &table_metric, seed)?;
    let b = plan(&world, &start, &goal, &euclid_metric, seed)?;

    println!(
        "{:<8} {:>8} {:>9} {:>7} {:>12} {:>6} {:>6} {:>9} {:>10} {:>10} {:>9}",
        "metric",
        "wall ms",
        "(solving)",
        "solves",
        "metric evals",
        "nodes",
        "found",
        "first it",
        "first cost",
        "final cost",
        "waypoints"
    );
    print_outcome(&a);
    print_outcome(&b);
    println!(
        "(table metric: {} of {} evaluations outside the extent, answered by the exact solver)",
        table_metric.outside.get(),
        table_metric.evals.get()
    );
    for o in [&a, &b] {
        if o.solve_errors > 0 {
            println!(
                "({}: {} exact solves returned an error and were treated as invalid edges; first: {})",
                o.metric,
                o.solve_errors,
                o.first_error.as_deref().unwrap_or("-")
            );
        }
    }
    match (&a.path, &b.path) {
        (Some(pa), Some(pb)) => println!(
            "comparison: final cost table/euclid = {:.3}, wall time table/euclid = {:.3}, exact solves table/euclid = {:.3}",
            pa.1 / pb.1,
            a.wall_ms / b.wall_ms,
            a.exact_solves as f64 / b.exact_solves as f64
        ),
        _ => println!("comparison: not both metrics found a path"),
    }
    if let Some((poses, _)) = &a.path {
        println!(
            "table path waypoints: {}",
            poses.iter().map(fmt_pose).collect::<Vec<_>>().join(" -> ")
        );
    }
    Ok(())
}
