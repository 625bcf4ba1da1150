//! Developer aid: show the atlas seeds and Newton outcomes for one goal
//! (`cargo run --release -p omnisynth-tools --bin diagnose_goal -- X Y THETA`).
use omnisynth::internal::solver::atlas::Atlas;
use omnisynth::internal::solver::newton::refine;
use omnisynth::internal::symmetry::Sym;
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
    for goal in [g, g.inverse().wrapped()] {
        words_report(&Sym::canonicalize(&goal).1);
    }
    println!("{:?}", omnisynth::solve_relative(&g).map(|t| (t.time(), t.structure())));
}

#[allow(dead_code)]
fn words_report(c: &Pose) {
    let mut v = Vec::new();
    omnisynth::internal::solver::words::solve_short(c, f64::INFINITY, &mut v);
    v.sort_by(|a, b| a.time().total_cmp(&b.time()));
    println!(
        "words for {c:?}: {:?}",
        v.iter().take(3).map(|t| (t.time(), t.structure())).collect::<Vec<_>>()
    );
    let (best, roots) = omnisynth::internal::solver::tangent::best_tangent(
        c,
        omnisynth::internal::solver::tangent::WalkSearch::default(),
    );
    println!("tangent best {:?}", best.map(|b| b.time));
    for r in roots.iter().filter(|r| r.dwell < 0.0 && r.dwell > -0.5) {
        let mut w = r.clone();
        w.dwell = 0.0;
        let traj = w.trajectory();
        let segs = traj.segments();
        println!(
            "  root D={:.4} T={:.4} {} -> {:?}",
            r.dwell,
            r.time,
            w.trajectory().structure(),
            omnisynth::internal::solver::words::refine_word(segs, c).map(|t| t.time())
        );
    }
}
