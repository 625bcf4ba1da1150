//! Developer aid: list the tangent roots for one goal.
use omnisynth::tangent::{best_tangent, WalkSearch};
use omnisynth::Pose;
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let g = Pose::new(a[0], a[1], a[2]);
    let (best, roots) = best_tangent(&g, WalkSearch { max_arcs: std::env::var("ARCS").map(|s| s.parse().unwrap()).unwrap_or(4), samples: 64 });
    for r in roots.iter().filter(|r| r.time < 6.0) { println!("{:?} D={:.4} T={:.4} u0={:.4} w1={:.4}", r.walk, r.dwell, r.time, r.u0, r.w1); }
    println!("best {:?}", best.map(|b| (b.time, b.trajectory().structure())));
}
