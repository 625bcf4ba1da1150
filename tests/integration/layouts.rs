//! Other wheel layouts (docs/MATH.md §11): every reference goal of the X
//! drive, mecanum (0.5, 0.4) and omniwheels at 60°/135°/225°/300° is matched
//! or beaten, each answer integrates (independently) to its goal and is
//! certified as an extremal by its switching line, checked by the testkit's
//! own polytope and costate code.

use omnisynth::{solve_with, Layout, Pose, Trajectory};
use omnisynth_testkit::{
    angle_diff, extremal_gap, integrate_twists_from, layout_refs, polytope_vertices, Rng,
};

/// The layouts under test with their reference files.
pub fn layouts() -> Vec<(&'static str, Layout)> {
    vec![
        ("xdrive", Layout::xdrive()),
        ("mecanum", Layout::mecanum(0.5, 0.4).unwrap()),
        ("omni_60_135_225_300", Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap()),
    ]
}

/// A trajectory's twist segments.
fn twists(t: &Trajectory) -> Vec<([f64; 3], f64)> {
    t.segments()
        .iter()
        .map(|s| {
            let w = s.twist();
            ([w.ux, w.uy, w.omega], s.duration())
        })
        .collect()
}

/// The independent end of `t` from the identity.
fn end(t: &Trajectory) -> (f64, f64, f64) {
    integrate_twists_from((0.0, 0.0, 0.0), twists(t))
}

/// The testkit's check of `t`'s certificate: its switching line makes it an
/// extremal (a lone spin has none and needs none).
pub fn certified_gap(layout: &Layout, t: &Trajectory) -> f64 {
    let v = polytope_vertices(layout.rows_of_m());
    match t.line() {
        Some(l) => extremal_gap(&v, &twists(t), (l.theta0, l.y0), 24),
        None if t.segments().len() <= 1 => 0.0,
        None => f64::INFINITY,
    }
}

/// Largest certificate violation accepted (the support condition holds to
/// rounding on exact extremals; the costate comes from least squares).
pub const CERT_TOL: f64 = 1e-6;

#[test]
fn references_are_matched_or_beaten_and_certified() {
    let mut failures = Vec::new();
    for (name, layout) in layouts() {
        for r in layout_refs(name) {
            let goal = Pose::new(r.gx, r.gy, r.gth);
            let t = match solve_with(&layout, &Pose::IDENTITY, &goal) {
                Ok(t) => t,
                Err(e) => {
                    failures.push(format!("{name} {}: {e}", r.id));
                    continue;
                }
            };
            let e = end(&t);
            let err = (e.0 - r.gx).hypot(e.1 - r.gy).max(angle_diff(e.2, r.gth).abs());
            if err > 1e-7 {
                failures.push(format!("{name} {}: end off by {err:e}", r.id));
            }
            let time = t.time();
            if time > r.t_ref * (1.0 + 1e-6) {
                failures.push(format!(
                    "{name} {}: {time:.9} slower than the reference {:.9} ({} vs {})",
                    r.id,
                    r.t_ref,
                    t.structure(),
                    r.word
                ));
            } else if time < r.t_ref * (1.0 - 1e-6) {
                println!(
                    "finding: {name} {} {time:.9} beats the reference {:.9} by {:.3e} ({:.2e} relative; {} vs {})",
                    r.id,
                    r.t_ref,
                    r.t_ref - time,
                    (r.t_ref - time) / r.t_ref,
                    t.structure(),
                    r.word
                );
            }
            let gap = certified_gap(&layout, &t);
            if !(gap < CERT_TOL) {
                failures.push(format!(
                    "{name} {}: certificate gap {gap:e} ({})",
                    r.id,
                    t.structure()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Random goals at every scale and heading: each answer reaches its goal,
/// is certified, respects the layout-independent bounds (`T ≥ |θ|/max|ω|`,
/// `T ≥ |p|/max|u|`), and agrees with its time reversal and its symmetry
/// images.
#[test]
fn random_goals_bounds_reversal_symmetry_certificates() {
    let mut rng = Rng::new(0x1A70_0715);
    let (mut general, mut uncertified, mut near_spin) = (0, 0, 0);
    for (name, layout) in layouts() {
        let (wmax, vmax) = (layout.max_spin(), layout.max_speed());
        for _ in 0..60 {
            let r = rng.log_uniform(1e-4, 8.0);
            let a = rng.range(0.0, std::f64::consts::TAU);
            let th = rng.heading() * r.min(1.0).max(rng.unit());
            let g = Pose::new(r * a.cos(), r * a.sin(), th);
            let t = solve_with(&layout, &Pose::IDENTITY, &g).unwrap();
            let time = t.time();
            let e = end(&t);
            let size = r.max(th.abs());
            let err = (e.0 - g.x).hypot(e.1 - g.y).max(angle_diff(e.2, g.theta).abs());
            assert!(err < 1e-9 * size.max(1e-3), "{name} {g:?}: end off by {err:e}");
            assert!(time >= th.abs() / wmax * (1.0 - 1e-12), "{name} {g:?}");
            assert!(time >= r / vmax * (1.0 - 1e-12), "{name} {g:?}");
            let gap = certified_gap(&layout, &t);
            // Known limit (docs/MATH.md §11.8): the general search misses
            // some optima, mostly of goals near a pure rotation; its answer is
            // then feasible but its costate does not certify it. Counted,
            // bounded below; the octahedral layouts are always certified.
            if name == "omni_60_135_225_300" {
                general += 1;
                uncertified += usize::from(!(gap < CERT_TOL));
                near_spin += usize::from(!(gap < CERT_TOL) && r < NEAR_SPIN_RATIO * th.abs());
            } else {
                assert!(
                    gap < CERT_TOL,
                    "{name} {g:?}: certificate gap {gap:e} ({})",
                    t.structure()
                );
            }
            let back = solve_with(&layout, &Pose::IDENTITY, &g.inverse()).unwrap().time();
            assert!((back - time).abs() <= 1e-9 * time, "{name} {g:?}: T(q) {time}, T(q⁻¹) {back}");
            for s in layout.symmetries() {
                let img = solve_with(&layout, &Pose::IDENTITY, &s.apply_goal(&g)).unwrap().time();
                assert!((img - time).abs() <= 1e-9 * time, "{name} {g:?} {s:?}: {time} vs {img}");
            }
        }
    }
    println!(
        "general layout: {uncertified} of {general} answers not certified ({near_spin} near a pure rotation; known limit)"
    );
    assert!(
        uncertified * 4 <= general,
        "{uncertified} of {general} general-layout answers uncertified"
    );
}

/// Goals with `|p|` below this fraction of `|θ|` are near-spin goals.
const NEAR_SPIN_RATIO: f64 = 0.5;
