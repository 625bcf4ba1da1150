//! `omnisynth::compare`: the per-pair times are the layouts' exact
//! `solve_with` times (bit for bit), ties share wins, and `design` is
//! reproducible and never worse than its starting member.

use crate::common::Rng;
use omnisynth::compare::{
    compare, design, DesignOptions, Disc, Entry, Family, Headings, Objective, Scale,
};
use omnisynth::{solve_with, Layout, Pose};
use std::f64::consts::PI;

/// Seeded start/goal pairs with starts away from the origin.
fn pairs(seed: u64, n: usize) -> Vec<(Pose, Pose)> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            let s = Pose::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(-PI, PI));
            let g = Pose::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-PI, PI));
            (s, g)
        })
        .collect()
}

/// Under the default normalisation every layout is solved as its (scaled)
/// layout with no factor, and compare's time on each pair is exactly
/// `solve_with` on that layout; the statistics and the wins follow from
/// the times.
#[test]
fn compare_times_are_solve_with_times() {
    let entries = [
        Entry::new("kiwi", Layout::kiwi(), Scale::default()).unwrap(),
        Entry::new("xdrive", Layout::xdrive(), Scale::default()).unwrap(),
        Entry::new("mecanum", Layout::mecanum(0.5, 0.4).unwrap(), Scale::default()).unwrap(),
        Entry::new("omni", Layout::omni(&[0.0, 100.0, 200.0, 280.0]).unwrap(), Scale::default())
            .unwrap(),
    ];
    let s = 1.0 / 0.5f64.hypot(0.4);
    assert_eq!(entries[2].solved, Layout::mecanum(0.5 * s, 0.4 * s).unwrap());
    let p = pairs(0xC03A_0001, 120);
    let c = compare(&entries, &p, &|_| {}).unwrap();
    for (l, e) in entries.iter().enumerate() {
        assert_eq!((e.length, e.time), (1.0, 1.0), "{}", e.name);
        for (i, (a, b)) in p.iter().enumerate() {
            let direct = solve_with(&e.solved, a, b).unwrap().time();
            assert_eq!(c.times[l][i], direct, "{} pair {i}", e.name);
        }
        let mean = c.times[l].iter().sum::<f64>() / p.len() as f64;
        assert!((c.stats[l].mean - mean).abs() <= 1e-12 * mean);
        assert_eq!(c.stats[l].max, c.times[l].iter().copied().fold(0.0, f64::max));
    }
    assert!((c.wins.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    for i in 0..p.len() {
        let best = (0..4).map(|l| c.times[l][i]).fold(f64::INFINITY, f64::min);
        assert!(best > 0.0);
    }
}

/// The same layout twice ties on every pair: each wins half.
#[test]
fn ties_share_the_win() {
    let e = Entry::new("x", Layout::xdrive(), Scale::default()).unwrap();
    let f = Entry::new("x again", Layout::xdrive(), Scale::default()).unwrap();
    let pairs = Disc { samples: 50, headings: Headings::Fixed(0.3), ..Disc::default() }.sample();
    let c = compare(&[e, f], &pairs.unwrap(), &|_| {}).unwrap();
    assert_eq!(c.times[0], c.times[1]);
    assert!((c.wins[0] - 0.5).abs() < 1e-12 && (c.wins[1] - 0.5).abs() < 1e-12);
}

/// The top-speed normalisation multiplies each layout's times by its top
/// translation speed; a table entry refuses a table of another layout.
#[test]
fn top_speed_scales_times_and_tables_check_layouts() {
    let p = pairs(0xC03A_0002, 20);
    let plain = Entry::new("k", Layout::kiwi(), Scale::default()).unwrap();
    let fast = Entry::new("k", Layout::kiwi(), Scale::TopSpeed { radius: 1.0 }).unwrap();
    let v = omnisynth::compare::top_speed(&Layout::kiwi());
    assert!((v - 2.0 / 3f64.sqrt()).abs() < 1e-12);
    for (a, b) in &p {
        let (t0, _) = plain.time(a, b).unwrap();
        let (t1, _) = fast.time(a, b).unwrap();
        assert_eq!(t1, v * t0);
    }
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tables/default.omt");
    let kiwi_table = std::sync::Arc::new(omnisynth::table::Table::load(path).unwrap());
    let e = Entry::new("x", Layout::xdrive(), Scale::default()).unwrap();
    let err = e.with_table(kiwi_table.clone()).unwrap_err().to_string();
    assert!(err.contains("kiwi") && err.contains("xdrive"), "{err}");
    let k = plain.with_table(kiwi_table).unwrap();
    let (a, b) = p[0];
    let est = k.time(&a, &b).unwrap();
    let exact = solve_with(&Layout::kiwi(), &a, &b).unwrap().time();
    assert!(!est.1 && (est.0 - exact).abs() <= 0.02 * exact, "{est:?} vs {exact}");
}

/// `design` over the rectangular family is reproducible, starts at the X
/// drive (45°) and ends no worse than it; its presets are the three layouts.
#[test]
fn design_is_reproducible_and_improves_on_its_start() {
    let p = Disc { samples: 60, ..Disc::default() }.sample().unwrap();
    let opts = DesignOptions { max_evals: 10, ..DesignOptions::default() };
    let run = || design(&opts, &p, &|_| {}, &mut |_| {}).unwrap();
    let (a, b) = (run(), run());
    assert_eq!(a.history, b.history);
    assert_eq!(a.history.len(), 10);
    assert_eq!(a.history[0].params, vec![45.0]);
    assert!(a.value <= a.history[0].value);
    let x = a.presets.iter().find(|(n, _)| n == "xdrive").unwrap().1;
    assert!((a.history[0].value - x).abs() <= 1e-9 * x, "{} vs {x}", a.history[0].value);
    assert!(a.history.windows(2).all(|w| w[1].best <= w[0].best));
    let pct = DesignOptions { objective: Objective::Percentile(95.0), max_evals: 4, ..opts };
    assert!(design(&pct, &p, &|_| {}, &mut |_| {}).unwrap().value.is_finite());
    let bad = DesignOptions { family: Family::Omni { wheels: 2 }, ..opts };
    assert!(design(&bad, &p, &|_| {}, &mut |_| {}).is_err());
}
