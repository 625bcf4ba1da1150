//! Profile of `Table::solve` on the seeded test's goals (the 10^4 goals of
//! `seeded_solve_matches_the_exact_solver`): which path each goal takes, the
//! certified walk solve against `tangent::solve_walk_id`, and per-goal timings
//! (one core, timing loops). `PERF_LOOP=1` only loops the seeded path, for `perf`.
use omnisynth::internal::solver::{newton as search, tangent};
use omnisynth::internal::table::grid::{fold, Locator};
use omnisynth::internal::table::seeded::CellCorners;
use omnisynth::table::Table;
use omnisynth::Family;
use omnisynth::Pose;
use omnisynth_testkit::Rng;
use std::f64::consts::PI;
use std::time::Instant;

fn main() {
    let t = Table::embedded();
    let spec = *t.spec();
    println!("{spec:?}");
    let loc = Locator::new(&spec);
    let mut rng = Rng(0x7AB1_0003);
    let mut goals = Vec::new();
    while goals.len() < 10_000 {
        let rad = spec.extent * rng.unit().sqrt();
        let a = rng.range(-PI, PI);
        let th = rng.range(-PI, PI);
        if rad < spec.extent {
            goals.push(Pose::new(rad * a.cos(), rad * a.sin(), th));
        }
    }
    let _ = omnisynth::solve_relative(&Pose::new(1.0, 1.0, 1.0));
    if std::env::var("PERF_LOOP").is_ok() {
        let sel: Vec<Pose> =
            goals.iter().copied().filter(|g| t.solve_seeded(g).is_some()).collect();
        let t0 = Instant::now();
        let mut acc = 0.0;
        for _ in 0..50 {
            for g in &sel {
                acc += t.solve_seeded(g).unwrap().time();
            }
        }
        println!(
            "{} seeded goals, mean {:.3} us {acc}",
            sel.len(),
            1e6 * t0.elapsed().as_secs_f64() / (50 * sel.len()) as f64
        );
        return;
    }
    let recs = t.records();
    let (mut n_tan, mut n_roll, mut n_shuf, mut n_dis, mut n_other) = (0, 0, 0, 0, 0);
    let mut dis_kinds = std::collections::BTreeMap::new();
    let mut tan_t = Vec::new();
    let mut fast_t = Vec::new();
    let (mut maxdiff, mut unsure) = (0.0f64, 0);
    let mut ref_t = Vec::new();
    let mut tangent_goals = Vec::new();
    for g in &goals {
        let (_, c) = fold(&g.wrapped());
        let cc = CellCorners::of(&loc, &c);
        let corners = cc.corners;
        let r = recs[cc.nearest()];
        let family = r.family().unwrap();
        if cc.agreed_family(recs).is_none() {
            n_dis += 1;
            let mut fams: Vec<String> =
                corners.iter().map(|&i| format!("{:?}", recs[i].family().unwrap())).collect();
            fams.sort();
            fams.dedup();
            *dis_kinds.entry(fams.join("+")).or_insert(0) += 1;
            continue;
        }
        match family {
            Family::Tangent => {
                n_tan += 1;
                let t0 = Instant::now();
                let s = tangent::solve_walk_id(&c, r.aux());
                tan_t.push(t0.elapsed().as_secs_f64());
                let t0 = Instant::now();
                let f = omnisynth::internal::solver::tangent::certified::solve_walk_certified(
                    &c,
                    r.aux(),
                    r.theta0 as f64,
                );
                fast_t.push(t0.elapsed().as_secs_f64());
                use omnisynth::internal::solver::tangent::certified::WalkAnswer;
                match (&f, &s) {
                    (WalkAnswer::Root(a), Some(b)) => {
                        let d = (a.time - b.time).abs();
                        maxdiff = maxdiff.max(d);
                        if d > 1e-10 {
                            println!("DIFF {c:?} id {} fast {} slow {}", r.aux(), a.time, b.time);
                        }
                    }
                    (WalkAnswer::NoRoot, None) => {}
                    (WalkAnswer::Unsure, _) => unsure += 1,
                    _ => println!("MISMATCH {c:?} id {}: {f:?} vs {s:?}", r.aux()),
                }
                tangent_goals.push((c, r));
            }
            Family::Roll | Family::Shuffle => {
                if family == Family::Roll {
                    n_roll += 1
                } else {
                    n_shuf += 1
                }
                let t0 = Instant::now();
                let s = search::refine(
                    (r.theta0 as f64, r.y0 as f64, r.time as f64),
                    &c,
                    20,
                    f64::INFINITY,
                );
                ref_t.push(t0.elapsed().as_secs_f64());
                std::hint::black_box(s);
            }
            _ => n_other += 1,
        }
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            0.0
        } else {
            1e6 * v[v.len() / 2]
        }
    };
    println!("tangent {n_tan} roll {n_roll} shuffle {n_shuf} disagree {n_dis} other {n_other}");
    println!("disagree kinds {dis_kinds:?}");
    println!("fast walk median {:.3} us, max |dt| {maxdiff:e}, unsure {unsure}", med(&mut fast_t));
    println!(
        "solve_walk_id median {:.2} us, refine median {:.2} us",
        med(&mut tan_t),
        med(&mut ref_t)
    );
    // whole Table::solve and solve per goal
    let mut ts = Vec::new();
    let mut fs = Vec::new();
    let mut seeded_t = Vec::new();
    let mut n_seeded = 0;
    for g in &goals {
        let t0 = Instant::now();
        let s = t.solve_seeded(g);
        let dt = t0.elapsed().as_secs_f64();
        if s.is_some() {
            n_seeded += 1;
            seeded_t.push(dt);
        }
    }
    seeded_t.sort_by(f64::total_cmp);
    let pct = |v: &[f64], q: f64| 1e6 * v[((v.len() as f64 * q) as usize).min(v.len() - 1)];
    println!(
        "seeded path: {n_seeded} of {} goals; its p10 {:.2} p50 {:.2} p85 {:.2} p95 {:.2} us",
        goals.len(),
        pct(&seeded_t, 0.1),
        pct(&seeded_t, 0.5),
        pct(&seeded_t, 0.85),
        pct(&seeded_t, 0.95)
    );
    for g in &goals {
        let t0 = Instant::now();
        std::hint::black_box(t.solve(&Pose::IDENTITY, g).unwrap().time());
        ts.push(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        std::hint::black_box(omnisynth::solve(&Pose::IDENTITY, g).unwrap().time());
        fs.push(t0.elapsed().as_secs_f64());
    }
    println!(
        "Table::solve median {:.2} us, solve median {:.2} us (interleaved)",
        med(&mut ts),
        med(&mut fs)
    );
    let mut ts = Vec::new();
    for g in &goals {
        let t0 = Instant::now();
        std::hint::black_box(t.solve(&Pose::IDENTITY, g).unwrap().time());
        ts.push(t0.elapsed().as_secs_f64());
    }
    println!("Table::solve median {:.2} us alone", med(&mut ts));
    let mut ts = Vec::new();
    for g in &goals {
        let t0 = Instant::now();
        std::hint::black_box(t.solve_seeded(g));
        ts.push(t0.elapsed().as_secs_f64());
    }
    println!("solve_seeded median {:.2} us alone", med(&mut ts));
    // The seeded path right after a full solve (cold caches) and right after
    // another seeded goal (warm), on the same seeded goals.
    let seeded: Vec<&Pose> = goals.iter().filter(|g| t.solve_seeded(g).is_some()).collect();
    let fallback: Vec<&Pose> = goals.iter().filter(|g| t.solve_seeded(g).is_none()).collect();
    let (mut cold, mut warm) = (Vec::new(), Vec::new());
    for (n, g) in seeded.iter().enumerate().take(2000) {
        std::hint::black_box(
            omnisynth::solve(&Pose::IDENTITY, fallback[n % fallback.len()]).unwrap().time(),
        );
        let t0 = Instant::now();
        std::hint::black_box(t.solve_seeded(g));
        cold.push(t0.elapsed().as_secs_f64());
        let h = seeded[(n + 1) % seeded.len()];
        std::hint::black_box(t.solve_seeded(h));
        let t0 = Instant::now();
        std::hint::black_box(t.solve_seeded(g));
        warm.push(t0.elapsed().as_secs_f64());
    }
    println!(
        "seeded path after a full solve: median {:.2} us; after a seeded goal: {:.2} us",
        med(&mut cold),
        med(&mut warm)
    );
}
