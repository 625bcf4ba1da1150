//! Developer aid: show the atlas seeds and Newton outcomes for one goal
//! (`cargo run --release --example diagnose_goal -- X Y THETA`).
use omnisynth::atlas::Atlas;
use omnisynth::search::refine;
use omnisynth::symmetry::Sym;
use omnisynth::Pose;

fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let g = Pose::new(a[0], a[1], a[2]);
    let atlas = Atlas::global();
    println!("atlas bins/seeds {:?}", atlas.size());
    for (name, goal) in [("direct", g), ("reversed", g.inverse().wrapped())] {
        let (_s, c) = Sym::canonicalize(&goal);
        let mut seeds = Vec::new();
        atlas.seeds_for(&c, &mut seeds);
        println!("{name}: canonical {c:?}, {} seeds", seeds.len());
        for s in &seeds {
            let r = refine((s.theta0 as f64, s.y0 as f64, s.t as f64), &c, 40, 20.0);
            println!("  seed {:.4} {:.4} {:.4} -> {:?}", s.theta0, s.y0, s.t, r.map(|x| x.t));
        }
    }
    println!("{:?}", omnisynth::solve_relative(&g).map(|t| (t.time(), t.structure())));
}
