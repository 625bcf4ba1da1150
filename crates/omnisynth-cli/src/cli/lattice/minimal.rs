//! The minimal control set of a lattice (Pivtoraiko and Kelly; Nav2's
//! generator keeps the same idea): a candidate primitive is dropped when a
//! sequence of two or more candidates reaches its end state no slower.
//!
//! The lattice's states are `(cell x, cell y, heading bin)`; a candidate
//! starting at heading bin `b` applies from every state with heading `b`,
//! translated. For each start bin one Dijkstra search from `(0, 0, b)` over
//! all candidates, bounded by the bin's largest candidate cost, gives for
//! every state the cheapest arrival over at least two edges; a candidate
//! whose own cost is not below that is redundant. Every edge of such a
//! sequence is strictly cheaper than the candidate it replaces, so by
//! induction on cost every dropped candidate is reproduced, no slower, by
//! kept ones alone, and no kept one can be.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Relative slack of "no slower": a sequence within this fraction of a
/// candidate's cost replaces it (the solver's times agree to ~1e-10).
pub const TIE_REL: f64 = 1e-9;

/// One candidate primitive: from heading bin `start` at the origin to cell
/// `(dx, dy)` at heading bin `end`, costing `cost` (> 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    /// Start heading bin.
    pub start: usize,
    /// End cell, x.
    pub dx: i32,
    /// End cell, y.
    pub dy: i32,
    /// End heading bin.
    pub end: usize,
    /// Cost (the optimal time).
    pub cost: f64,
}

/// The lattice the edges live on: its heading bins and the robot's speed
/// limits in lattice units, which bound where a path of a given cost can go
/// (the search window) and how soon it can reach a state (A*'s estimate).
#[derive(Clone, Debug)]
pub struct Bounds {
    /// The heading of each bin (rad).
    pub headings: Vec<f64>,
    /// The most cells a motion crosses per unit cost (top speed / cell size).
    pub cells_per_cost: f64,
    /// The most radians a motion turns per unit cost (top turn rate).
    pub turn_per_cost: f64,
}

impl Bounds {
    /// A lower bound of the cost from `(x, y, h)` to `(gx, gy, gh)`: the
    /// larger of the distance at top speed and the turn at the top rate.
    /// Every edge costs at least its own such bound, and both parts obey the
    /// triangle inequality, so the estimate is consistent.
    fn estimate(&self, x: i32, y: i32, h: usize, gx: i32, gy: i32, gh: usize) -> f64 {
        let cells = f64::from(gx - x).hypot(f64::from(gy - y));
        let d = (self.headings[gh] - self.headings[h]).rem_euclid(std::f64::consts::TAU);
        let turn = d.min(std::f64::consts::TAU - d);
        (cells / self.cells_per_cost).max(turn / self.turn_per_cost) * (1.0 - EST_SLACK)
    }
}

/// The estimate is shrunk by this fraction (rounding of the speed bounds).
const EST_SLACK: f64 = 1e-9;

/// A state of the search with its cost, ordered for a min-heap.
#[derive(PartialEq)]
struct Entry(f64, usize);

impl Eq for Entry {}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// For every edge, whether it belongs to the minimal set (`true`: kept),
/// with relative slack `slack` (see [`minimal_set_with_slack`]; 0 here).
///
/// `bounds` describes the lattice and sizes the search window.
#[must_use]
pub fn minimal_set(edges: &[Edge], bounds: &Bounds) -> Vec<bool> {
    let headings = bounds.headings.len();
    let mut by_start: Vec<Vec<usize>> = vec![Vec::new(); headings];
    for (i, e) in edges.iter().enumerate() {
        by_start[e.start].push(i);
    }
    for list in &mut by_start {
        list.sort_by(|&a, &b| edges[a].cost.total_cmp(&edges[b].cost));
    }
    let mut kept = vec![true; edges.len()];
    for (b, own) in by_start.iter().enumerate() {
        let Some(&last) = own.last() else { continue };
        let bound = edges[last].cost * (1.0 + TIE_REL);
        let second = cheapest_two_step(edges, &by_start, headings, b, bound, bounds.cells_per_cost);
        for &i in own {
            let e = &edges[i];
            if let Some(d2) = second.at(e.dx, e.dy, e.end) {
                if d2 <= e.cost * (1.0 + TIE_REL) {
                    kept[i] = false;
                }
            }
        }
    }
    kept
}

/// The minimal set up to a relative slack: candidates are taken in order of
/// cost, and one is dropped when the primitives kept so far reach its end
/// state within `(1 + slack)` times its cost. Every candidate is then
/// reached by kept primitives alone within `(1 + slack)` of its own cost
/// (the kept set only grows). With `slack = 0` this is [`minimal_set`].
#[must_use]
pub fn minimal_set_with_slack(edges: &[Edge], bounds: &Bounds, slack: f64) -> Vec<bool> {
    if slack <= 0.0 {
        return minimal_set(edges, bounds);
    }
    let headings = bounds.headings.len();
    let mut order: Vec<usize> = (0..edges.len()).collect();
    order.sort_by(|&a, &b| edges[a].cost.total_cmp(&edges[b].cost));
    let largest = order.last().map_or(0.0, |&i| edges[i].cost);
    let radius = (largest * (1.0 + slack) * bounds.cells_per_cost).ceil() as i32 + 1;
    let mut search = Search::new(radius, headings);
    let mut kept_by_start: Vec<Vec<usize>> = vec![Vec::new(); headings];
    let mut kept = vec![false; edges.len()];
    for i in order {
        let e = &edges[i];
        let bound = e.cost * (1.0 + slack) * (1.0 + TIE_REL);
        if !search.reaches(edges, &kept_by_start, bounds, e, bound) {
            kept[i] = true;
            kept_by_start[e.start].push(i);
        }
    }
    kept
}

/// A reusable Dijkstra over the kept primitives (stamped dense arrays).
struct Search {
    window: Window,
    stamp: Vec<u32>,
    now: u32,
    heap: BinaryHeap<Entry>,
}

impl Search {
    fn new(radius: i32, headings: usize) -> Search {
        let window = Window::new(radius, headings);
        let stamp = vec![0; window.cost.len()];
        Search { window, stamp, now: 0, heap: BinaryHeap::new() }
    }

    fn get(&self, i: usize) -> f64 {
        if self.stamp[i] == self.now {
            self.window.cost[i]
        } else {
            f64::INFINITY
        }
    }

    fn set(&mut self, i: usize, c: f64) {
        self.stamp[i] = self.now;
        self.window.cost[i] = c;
    }

    /// Whether `kept` primitives lead from `target`'s start state to its end
    /// state at a cost of at most `bound` (A* with [`Bounds::estimate`]).
    fn reaches(
        &mut self,
        edges: &[Edge],
        kept: &[Vec<usize>],
        bounds: &Bounds,
        target: &Edge,
        bound: f64,
    ) -> bool {
        self.now += 1;
        self.heap.clear();
        let w = &self.window;
        let (Some(origin), Some(goal)) =
            (w.index(0, 0, target.start), w.index(target.dx, target.dy, target.end))
        else {
            return false;
        };
        let (gx, gy, gh) = (target.dx, target.dy, target.end);
        self.set(origin, 0.0);
        self.heap.push(Entry(bounds.estimate(0, 0, target.start, gx, gy, gh), origin));
        while let Some(Entry(f, s)) = self.heap.pop() {
            if s == goal {
                return true;
            }
            let d = self.get(s);
            let (x, y, h) = self.window.state(s);
            if f > d + bounds.estimate(x, y, h, gx, gy, gh) {
                continue; // a stale entry
            }
            for &i in &kept[h] {
                let e = &edges[i];
                let c = d + e.cost;
                if c > bound {
                    break; // kept in order of cost
                }
                let (tx, ty) = (x + e.dx, y + e.dy);
                let Some(t) = self.window.index(tx, ty, e.end) else { continue };
                let f = c + bounds.estimate(tx, ty, e.end, gx, gy, gh);
                if f <= bound && c < self.get(t) {
                    self.set(t, c);
                    self.heap.push(Entry(f, t));
                }
            }
        }
        false
    }
}

/// Per-state costs over a square window of cells around the origin.
struct Window {
    radius: i32,
    headings: usize,
    cost: Vec<f64>,
}

impl Window {
    fn new(radius: i32, headings: usize) -> Window {
        let side = (2 * radius + 1) as usize;
        Window { radius, headings, cost: vec![f64::INFINITY; side * side * headings] }
    }

    fn index(&self, x: i32, y: i32, h: usize) -> Option<usize> {
        if x.abs() > self.radius || y.abs() > self.radius {
            return None;
        }
        let side = (2 * self.radius + 1) as usize;
        let (ix, iy) = ((x + self.radius) as usize, (y + self.radius) as usize);
        Some((iy * side + ix) * self.headings + h)
    }

    fn at(&self, x: i32, y: i32, h: usize) -> Option<f64> {
        self.index(x, y, h).map(|i| self.cost[i]).filter(|c| c.is_finite())
    }

    fn state(&self, i: usize) -> (i32, i32, usize) {
        let side = (2 * self.radius + 1) as usize;
        let h = i % self.headings;
        let cell = i / self.headings;
        ((cell % side) as i32 - self.radius, (cell / side) as i32 - self.radius, h)
    }
}

/// Dijkstra from `(0, 0, start)` over every edge, bounded by `bound`: the
/// cheapest cost of reaching each state over at least two edges.
fn cheapest_two_step(
    edges: &[Edge],
    by_start: &[Vec<usize>],
    headings: usize,
    start: usize,
    bound: f64,
    cells_per_cost: f64,
) -> Window {
    let radius = (bound * cells_per_cost).ceil() as i32 + 1;
    let mut dist = Window::new(radius, headings);
    let mut second = Window::new(radius, headings);
    let origin = dist.index(0, 0, start).expect("the origin is in the window");
    dist.cost[origin] = 0.0;
    let mut heap = BinaryHeap::new();
    heap.push(Entry(0.0, origin));
    while let Some(Entry(d, s)) = heap.pop() {
        if d > dist.cost[s] {
            continue;
        }
        let (x, y, h) = dist.state(s);
        for &i in &by_start[h] {
            let e = &edges[i];
            let c = d + e.cost;
            if c > bound {
                break; // the edges are sorted by cost
            }
            let Some(t) = dist.index(x + e.dx, y + e.dy, e.end) else { continue };
            if s != origin && c < second.cost[t] {
                second.cost[t] = c;
            }
            if c < dist.cost[t] {
                dist.cost[t] = c;
                heap.push(Entry(c, t));
            }
        }
    }
    second
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(start: usize, dx: i32, dy: i32, end: usize, cost: f64) -> Edge {
        Edge { start, dx, dy, end, cost }
    }

    /// `n` headings, a cell per unit cost at most, a quarter turn per unit cost.
    fn bounds(n: usize) -> Bounds {
        let headings = (0..n).map(|i| i as f64 * std::f64::consts::TAU / n as f64).collect();
        Bounds { headings, cells_per_cost: 1.5, turn_per_cost: 4.0 }
    }

    #[test]
    fn sequences_no_slower_replace_a_primitive() {
        // One heading: steps of 1 cost 1, a step of 2 costing 2 (a tie: dropped),
        // a step of 3 costing 2.5 (faster than three steps: kept), and a
        // diagonal costing 2.1 (slower than right + up: dropped).
        let edges = [
            edge(0, 1, 0, 0, 1.0),
            edge(0, 0, 1, 0, 1.0),
            edge(0, 2, 0, 0, 2.0),
            edge(0, 3, 0, 0, 2.5),
            edge(0, 1, 1, 0, 2.1),
        ];
        assert_eq!(minimal_set(&edges, &bounds(1)), [true, true, false, true, false]);
    }

    #[test]
    fn other_start_bins_take_part() {
        // Two headings: turning (bin 0 -> 1) then moving in bin 1 beats the
        // direct move-and-turn; the turn and the move stay.
        let edges = [
            edge(0, 0, 0, 1, 0.5),
            edge(1, 0, 1, 1, 1.0),
            edge(0, 0, 1, 1, 1.6),
            edge(1, 0, 0, 0, 0.5),
            edge(0, 0, 1, 0, 1.0),
        ];
        assert_eq!(minimal_set(&edges, &bounds(2)), [true, true, false, true, true]);
        assert_eq!(
            minimal_set_with_slack(&edges, &bounds(2), 1e-3),
            [true, true, false, true, true]
        );
    }

    #[test]
    fn slack_drops_near_ties_and_keeps_the_guarantee() {
        // A step of 2 costing 1.95 is 2.5% faster than two unit steps: kept
        // exactly, dropped with 5% slack; the step of 3 (2.5) is then
        // reached by three unit steps, 3 > 2.5 * 1.05: kept (with 25%: dropped).
        let edges = [edge(0, 1, 0, 0, 1.0), edge(0, 2, 0, 0, 1.95), edge(0, 3, 0, 0, 2.5)];
        assert_eq!(minimal_set(&edges, &bounds(1)), [true, true, true]);
        assert_eq!(minimal_set_with_slack(&edges, &bounds(1), 0.05), [true, false, true]);
        assert_eq!(minimal_set_with_slack(&edges, &bounds(1), 0.25), [true, false, false]);
    }
}
