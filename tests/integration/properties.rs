//! Seeded property tests on random goals: the bounds of docs/MATH.md §2, the D3
//! symmetry and time reversal of §3, λ0 constant along the returned extremal
//! with the switching law obeyed, and the triangle inequality.

use crate::common::{angle_diff, integrate_independent, Rng};
use omnisynth::internal::solver::extremal::{lambda0, switching_functions};
use omnisynth::internal::symmetry::Sym;
use omnisynth::{solve_relative, Family, Pose, Trajectory, Twist};
use rayon::prelude::*;

fn random_goals(seed: u64, n: usize, half_width: f64) -> Vec<Pose> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            Pose::new(
                rng.range(-half_width, half_width),
                rng.range(-half_width, half_width),
                rng.range(-std::f64::consts::PI, std::f64::consts::PI),
            )
        })
        .collect()
}

/// Walk the trajectory in its switching-line frame; return the largest change
/// of λ0 and the number of pieces that break the switching law.
fn extremal_check(t: &Trajectory) -> (f64, usize) {
    let line = t.line().expect("non-spin trajectories carry their switching line");
    let mut p = Pose::new(0.0, line.y0, line.theta0);
    let l0 = lambda0(p.y, p.theta);
    let mut worst: f64 = 0.0;
    let mut broken = 0;
    for s in t.segments() {
        let tw = Twist::from_controls(&s.controls());
        let mid = p.compose(&tw.exp(s.duration() / 2.0));
        let phi = switching_functions(mid.y, mid.theta);
        for i in 0..3 {
            let ok = if s.controls()[i] == 0.0 {
                phi[i].abs() < 1e-6
            } else {
                phi[i] * s.controls()[i] <= 1e-9
            };
            if !ok {
                broken += 1;
            }
        }
        p = p.compose(&tw.exp(s.duration()));
        worst = worst.max((lambda0(p.y, p.theta) - l0).abs());
    }
    (worst, broken)
}

#[test]
fn ten_thousand_random_goals() {
    let goals = random_goals(0x5EED_0001, 10_000, 10.0);
    let report: Vec<String> = goals
        .par_iter()
        .enumerate()
        .filter_map(|(k, g)| {
            let t = match solve_relative(g) {
                Ok(t) => t,
                Err(e) => return Some(format!("goal {k} {g:?}: {e}")),
            };
            let time = t.time();
            let mut errs = Vec::new();
            // bounds
            let p = g.x.hypot(g.y);
            if time < g.theta.abs() - 1e-9 || time < 0.75 * p - 1e-9 {
                errs.push(format!("below a lower bound: T={time}"));
            }
            // endpoint, integrated independently
            let e = integrate_independent(t.segments());
            let err = (e.0 - g.x).hypot(e.1 - g.y).max(angle_diff(e.2, g.theta).abs());
            if err > 1e-7 {
                errs.push(format!("endpoint off by {err:e}"));
            }
            // D3: a seeded choice of non-identity element
            let sym = Sym::all()[1 + k % 5];
            let ts = solve_relative(&sym.apply_goal(g)).map(|t| t.time()).unwrap_or(f64::NAN);
            if !((ts - time).abs() <= 1e-9) {
                errs.push(format!("D3 {sym:?}: {ts} vs {time}"));
            }
            // time reversal
            let tr = solve_relative(&g.inverse()).map(|t| t.time()).unwrap_or(f64::NAN);
            if !((tr - time).abs() <= 1e-9) {
                errs.push(format!("reversal: {tr} vs {time} ({} {})", t.family(), t.structure()));
            }
            // λ0 and the switching law
            if t.family() != Family::Spin {
                let (dl, broken) = extremal_check(&t);
                if dl > 1e-7 || broken > 0 {
                    errs.push(format!(
                        "extremal: Δλ0 {dl:e}, {broken} law breaks ({})",
                        t.structure()
                    ));
                }
            }
            if t.switches() > 18 {
                errs.push(format!("{} switches", t.switches()));
            }
            (!errs.is_empty()).then(|| {
                format!(
                    "goal {k} {g:?} T={time:.9} {} {}: {}",
                    t.family(),
                    t.structure(),
                    errs.join("; ")
                )
            })
        })
        .collect();
    assert!(
        report.is_empty(),
        "{} of 10000 goals failed:\n{}",
        report.len(),
        report.iter().take(40).cloned().collect::<Vec<_>>().join("\n")
    );
}

#[test]
fn triangle_inequality_on_random_pairs() {
    let a = random_goals(0x5EED_0002, 1500, 6.0);
    let b = random_goals(0x5EED_0003, 1500, 6.0);
    let bad: Vec<String> = a
        .par_iter()
        .zip(b.par_iter())
        .filter_map(|(a, b)| {
            let ab = a.compose(b);
            let (ta, tb, tab) = (
                solve_relative(a).ok()?.time(),
                solve_relative(b).ok()?.time(),
                solve_relative(&ab).ok()?.time(),
            );
            (tab > ta + tb + 1e-9).then(|| format!("{a:?} {b:?}: {tab} > {ta} + {tb}"))
        })
        .collect();
    assert!(bad.is_empty(), "{} violations:\n{}", bad.len(), bad.join("\n"));
    // Near-aligned pairs stress it more: b a short continuation of a.
    let mut rng = Rng(0x5EED_0004);
    let mut worst = f64::NEG_INFINITY;
    for _ in 0..500 {
        let a = Pose::new(rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), rng.range(-3.0, 3.0));
        let b = Pose::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), rng.range(-0.3, 0.3));
        let ab = a.compose(&b);
        let gap = solve_relative(&ab).unwrap().time()
            - solve_relative(&a).unwrap().time()
            - solve_relative(&b).unwrap().time();
        worst = worst.max(gap);
        assert!(gap <= 1e-9, "{a:?} ∘ {b:?}: gap {gap}");
    }
    println!("largest T(a∘b) − T(a) − T(b) on near-aligned pairs: {worst:.3e}");
}
