//! Other wheel layouts (docs/MATH.md §11): every reference goal of the X
//! drive, mecanum (0.5, 0.4) and omniwheels at 60°/135°/225°/300° is matched
//! or beaten, each answer integrates (independently) to its goal and is
//! certified as an extremal by its switching line, checked by the testkit's
//! own polytope and costate code.

use omnisynth::{solve_with, Layout, Pose, Trajectory};
use omnisynth_testkit::{
    angle_diff, extremal_gap, integrate_twists_from, layout_refs, polytope_vertices, Rng,
};
use rayon::prelude::*;
use std::f64::consts::{PI, TAU};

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
            assert!(gap < CERT_TOL, "{name} {g:?}: certificate gap {gap:e} ({})", t.structure());
            let back = solve_with(&layout, &Pose::IDENTITY, &g.inverse()).unwrap().time();
            assert!((back - time).abs() <= 1e-9 * time, "{name} {g:?}: T(q) {time}, T(q⁻¹) {back}");
            for s in layout.symmetries() {
                let img = solve_with(&layout, &Pose::IDENTITY, &s.apply_goal(&g)).unwrap().time();
                assert!((img - time).abs() <= 1e-9 * time, "{name} {g:?} {s:?}: {time} vs {img}");
            }
        }
    }
}

/// Relative tolerance of the sweeps' end, bound and invariance checks
/// (the kiwi's sweeps: tests/integration/tiny_goals.rs).
const REL: f64 = 1e-9;
/// Ties between optimal times, relative to the goal's size, in the near-spin
/// sweep (tests/integration/rotations.rs: the kiwi's `TIGHT_REL`).
const TIGHT_REL: f64 = 5e-12;
/// `|T(s·q)/s − F(q)| ≤ SCALE_LIMIT_C·s·F(q)` (plus [`REL`]): `T/s`
/// converges linearly in `s` to the first-order time (docs/MATH.md §11.6).
const SCALE_LIMIT_C: f64 = 0.5;
/// `|T − |θ|/w − γ(p)| ≤ SECOND_ORDER·|p|²` (plus the tie and the sampling
/// error of [`first_order_excess`]) next to a pure rotation.
const SECOND_ORDER: f64 = 0.5;
/// Headings per radian sampled by [`first_order_excess`].
const ARC_SAMPLES: f64 = 600.0;

/// `max_i |m_i·q|`: the time of `q` read as a twist (the first-order time of
/// docs/MATH.md §11.6), computed here from the rows.
fn gauge(layout: &Layout, q: [f64; 3]) -> f64 {
    layout
        .rows_of_m()
        .iter()
        .map(|m| (m[0] * q[0] + m[1] * q[1] + m[2] * q[2]).abs())
        .fold(0.0, f64::max)
}

/// The checks every sweep applies to goal `g`: solved, ends at the goal
/// (independent integration) within `REL` of its size, certified (the
/// testkit's check), `|θ|/w ≤ T` and `|p|/v ≤ T` (the spin and
/// single-segment bounds), `T` at most a translation then a spin or a spin
/// then a translation, and the time of the reversed goal and of every
/// symmetry image equal within `tie`. Returns the time, or the failures.
fn check_goal(name: &str, layout: &Layout, g: &Pose, tie: f64) -> Result<f64, Vec<String>> {
    let tag = format!("{name} Pose::new({:e}, {:e}, {:e})", g.x, g.y, g.theta);
    let t = match solve_with(layout, &Pose::IDENTITY, g) {
        Ok(t) => t,
        Err(e) => return Err(vec![format!("{tag}: {e}")]),
    };
    let mut bad = Vec::new();
    let time = t.time();
    let (p, th) = (g.x.hypot(g.y), angle_diff(g.theta, 0.0).abs());
    let size = p.max(th);
    let e = end(&t);
    let err = (e.0 - g.x).hypot(e.1 - g.y).max(angle_diff(e.2, g.theta).abs());
    if !(err <= REL * size) {
        bad.push(format!("{tag}: ends {err:e} away ({})", t.structure()));
    }
    let gap = certified_gap(layout, &t);
    if !(gap < CERT_TOL) {
        bad.push(format!("{tag}: certificate gap {gap:e} ({})", t.structure()));
    }
    let w = layout.max_spin();
    let lower = (th / w).max(p / layout.max_speed());
    let (sn, c) = g.theta.sin_cos();
    let body = [c * g.x + sn * g.y, -sn * g.x + c * g.y, 0.0];
    let upper = th / w + gauge(layout, [g.x, g.y, 0.0]).min(gauge(layout, body));
    if !(time >= lower - tie && time <= upper + tie) {
        bad.push(format!("{tag}: T = {time:e} outside [{lower:e}, {upper:e}]"));
    }
    let mut images = vec![("reversed".to_string(), g.inverse())];
    images.extend(layout.symmetries().iter().map(|s| (format!("{s:?}"), s.apply_goal(g))));
    for (what, q) in images {
        match solve_with(layout, &Pose::IDENTITY, &q) {
            Ok(r) if (r.time() - time).abs() <= tie => {}
            Ok(r) => bad.push(format!("{tag}: T = {time:e}, {what} {:e}", r.time())),
            Err(e) => bad.push(format!("{tag}: {what}: {e}")),
        }
    }
    if bad.is_empty() {
        Ok(time)
    } else {
        Err(bad)
    }
}

/// The first-order excess `γ` of `T − |θ|/w` for a goal `(p, θ)` with
/// `|p| ≪ |θ|`, independently of the solver (docs/MATH.md §11.9): using a
/// vertex `V` of `P` instead of the spin `S = (0, 0, s·w)` costs
/// `e_V = 1 − sω_V/w` of excess per unit time and moves `R(φ)u_V` at heading
/// `φ ∈ [0, θ]`, so `γ` is the gauge of `p` in the convex hull of the
/// points `R(φ)·u_V/e_V` over every vertex (the testkit's enumeration) and
/// heading, sampled at [`ARC_SAMPLES`] per radian. Returns `γ` for `|p| = 1`
/// and the relative sampling error (the chords' sag) to allow for.
fn first_order_excess(layout: &Layout, bearing: f64, theta: f64) -> (f64, f64) {
    let v = polytope_vertices(layout.rows_of_m());
    let w = v.iter().map(|q| q[2].abs()).fold(0.0, f64::max);
    let s = theta.signum();
    let n = (theta.abs() * ARC_SAMPLES).ceil() as usize;
    let mut pts = Vec::new();
    for q in &v {
        let e = 1.0 - s * q[2] / w;
        if e <= 1e-9 {
            continue;
        }
        let d = [q[0] / e, q[1] / e];
        for k in 0..=n {
            let (sn, c) = (theta * k as f64 / n as f64).sin_cos();
            pts.push([c * d[0] - sn * d[1], sn * d[0] + c * d[1]]);
        }
    }
    // The hull's radius along the bearing: the farthest crossing of the ray
    // with a chord between two hull points (Andrew's monotone chain).
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let it: Vec<[f64; 2]> =
            if pass == 0 { pts.clone() } else { pts.iter().rev().copied().collect() };
        for p in it {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    let u = [bearing.cos(), bearing.sin()];
    let mut reach: f64 = 0.0;
    for i in 0..hull.len() {
        let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let den = u[0] * d[1] - u[1] * d[0];
        if den.abs() < 1e-300 {
            continue;
        }
        let t = (a[0] * d[1] - a[1] * d[0]) / den;
        let lam = (a[0] * u[1] - a[1] * u[0]) / den;
        if t > 0.0 && (-1e-12..=1.0 + 1e-12).contains(&lam) {
            reach = reach.max(t);
        }
    }
    let step = theta.abs() / n as f64;
    (1.0 / reach, step * step / 4.0)
}

/// For `|p| → 0` at a fixed bearing and heading, each layout's time tends
/// to the spin's `|θ|/w` continuously: every answer passes [`check_goal`],
/// `T − |θ|/w` shrinks with `|p|` (to the tie) and equals the first-order
/// optimum `γ(p)` (computed here independently) to second order, down to
/// `|p| = 1e-12` (the kiwi's near-spin sweep, tests/integration/rotations.rs).
#[test]
fn nearly_pure_rotations_tend_to_the_spin_for_every_layout() {
    let mut rng = Rng::new(0x0023_0005);
    let mut cases = Vec::new();
    for (name, layout) in layouts() {
        for _ in 0..10 {
            let b = rng.range(-PI, PI);
            let th = rng.range(0.2, PI - 0.05) * if rng.unit() < 0.5 { -1.0 } else { 1.0 };
            cases.push((name, layout.clone(), b, th));
        }
    }
    let bad: Vec<String> = cases
        .par_iter()
        .flat_map_iter(|(name, layout, b, th)| {
            let (gamma_unit, sag) = first_order_excess(layout, *b, *th);
            let w = layout.max_spin();
            let mut out = Vec::new();
            let mut last = f64::INFINITY;
            // |p| = 1e-2 … 1e-12, three per decade.
            for k in 6..=36 {
                let r = 10f64.powf(-(k as f64) / 3.0);
                let g = Pose::new(r * b.cos(), r * b.sin(), *th);
                let tie = TIGHT_REL * th.abs();
                let time = match check_goal(name, layout, &g, tie) {
                    Ok(t) => t,
                    Err(e) => {
                        out.extend(e);
                        continue;
                    }
                };
                let excess = time - th.abs() / w;
                let want = gamma_unit * r;
                if !(excess <= last + tie) {
                    out.push(format!("{name} {g:?}: T − |θ|/w = {excess:e} grew from {last:e}"));
                }
                if !((excess - want).abs() <= SECOND_ORDER * r * r + sag * want + tie) {
                    out.push(format!("{name} {g:?}: T − |θ|/w = {excess:e}, first order {want:e}"));
                }
                last = excess;
            }
            out
        })
        .collect();
    assert!(bad.is_empty(), "{} failures:\n{}", bad.len(), bad.join("\n"));
}

/// A sweep goal and, when the whole pose is `s` times a unit goal, that goal.
struct Tiny {
    pose: Pose,
    unit: Option<Pose>,
}

/// The kiwi's tiny-goal set (tests/integration/tiny_goals.rs) at scale `s`:
/// random directions with heading 0, tiny and random; pure rotations; the
/// sixteen directions `kπ/8` (the axes and diagonals of D4 and the
/// mirror's) with heading 0 and `±s`.
fn tiny_goals(s: f64, rng: &mut Rng) -> Vec<Tiny> {
    let mut out = Vec::new();
    let scaled = |q: Pose| Tiny { pose: Pose::new(s * q.x, s * q.y, s * q.theta), unit: Some(q) };
    for _ in 0..4 {
        let a = TAU * rng.unit();
        let (c, sn) = (a.cos(), a.sin());
        out.push(scaled(Pose::new(c, sn, 0.0)));
        out.push(scaled(Pose::new(c, sn, rng.range(-1.0, 1.0))));
        out.push(Tiny { pose: Pose::new(s * c, s * sn, rng.range(-PI, PI)), unit: None });
    }
    out.push(scaled(Pose::new(0.0, 0.0, 1.0)));
    out.push(scaled(Pose::new(0.0, 0.0, -1.0)));
    for k in 0..16 {
        let a = k as f64 * PI / 8.0;
        for th in [0.0, 1.0, -1.0] {
            out.push(scaled(Pose::new(a.cos(), a.sin(), th)));
        }
    }
    out
}

/// Goals near the start at every scale 1 … 1e-12 for each layout: every
/// answer passes [`check_goal`] and `T(s·q)/s` tends to the first-order
/// time `max_i |m_i·q|` linearly in `s`.
#[test]
fn tiny_goals_are_solved_exactly_at_every_scale_for_every_layout() {
    let mut jobs = Vec::new();
    for (name, layout) in layouts() {
        for e in 0..=12 {
            jobs.push((name, layout.clone(), e));
        }
    }
    let bad: Vec<String> = jobs
        .par_iter()
        .flat_map_iter(|(name, layout, e)| {
            let s = 10f64.powi(-e);
            let mut rng = Rng::new(0x0023_7100 + *e as u64);
            let mut out = Vec::new();
            for goal in tiny_goals(s, &mut rng) {
                let g = goal.pose;
                let size = g.x.hypot(g.y).max(angle_diff(g.theta, 0.0).abs());
                let time = match check_goal(name, layout, &g, REL * size) {
                    Ok(t) => t,
                    Err(e) => {
                        out.extend(e);
                        continue;
                    }
                };
                if let Some(q) = goal.unit {
                    let fo = gauge(layout, [q.x, q.y, q.theta]);
                    if !((time / s - fo).abs() <= SCALE_LIMIT_C * s * fo + REL * fo) {
                        out.push(format!(
                            "{name} 1e-{e} {g:?}: T/s = {:.12}, first order {fo:.12}",
                            time / s
                        ));
                    }
                }
            }
            out
        })
        .collect();
    assert!(bad.is_empty(), "{} failures:\n{}", bad.len(), bad.join("\n"));
}

/// Far goals of omniwheels at 60°/135°/225°/300° whose search answer (a
/// spin, one off-centre rotation, a spin) did not certify: the short-word
/// search (docs/MATH.md §11.5) finds a certified spin and two opposite
/// rotations, 3.5% faster on the first (7.894952775382 before; 7.620207201892
/// by a brute-force search over every word of up to four controls,
/// `layout_sweep … brute`).
#[test]
fn far_goals_uncertified_by_the_search_are_rescued_by_short_words() {
    let layout = Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap();
    for (g, before) in [
        (Pose::new(8.456410858895419, 1.9321529786097495, 6.649809601573331e-2), 7.894952775382),
        (Pose::new(6.008056767943252, -1.4101095065700984, -2.584790671343975e-1), 5.602996464478),
        (
            Pose::new(-4.2417542468997995, 9.133522231954384e-1, -3.614641809154788e-1),
            3.93716680059,
        ),
    ] {
        let t = solve_with(&layout, &Pose::IDENTITY, &g).unwrap();
        let e = end(&t);
        let err = (e.0 - g.x).hypot(e.1 - g.y).max(angle_diff(e.2, g.theta).abs());
        assert!(err < 1e-9, "{g:?}: end off by {err:e}");
        let gap = certified_gap(&layout, &t);
        assert!(gap < CERT_TOL, "{g:?}: certificate gap {gap:e} ({})", t.structure());
        assert!(t.time() < before * (1.0 - 1e-3), "{g:?}: {} vs {before}", t.time());
    }
    let g = Pose::new(8.456410858895419, 1.9321529786097495, 6.649809601573331e-2);
    let t = solve_with(&layout, &Pose::IDENTITY, &g).unwrap().time();
    assert!((t - 7.620207201892).abs() < 1e-9, "{t}");
}

/// A regression goal and, where a brute-force search was run, its time and word.
type Regression = ([f64; 3], Option<(f64, &'static str)>);

/// Goals of omniwheels at 60°/135°/225°/300° whose search answer (a spin,
/// an off-centre rotation, a spin) did not certify, from `layout_sweep
/// omni:60,135,225,300 1000 near|far|plane|random 11` and `… spin 12` (the
/// last: a push of 9e-8 before the turn certifies it), and `(brute-force
/// time over every word of up to four vertices and translations, its word)`
/// for five of them (`layout_sweep … brute GOAL 4`).
const GENERAL_REGRESSIONS: [Regression; 17] = [
    (
        [3.55365665323706e-2, -2.8862116073051978e-2, -1.136737090913139],
        Some((1.173057346777, "V S V S")),
    ),
    ([2.8481878264924615e-1, 2.3634383252040558e-1, 1.66003047519742], None),
    (
        [3.5404524391596603, -4.087734538759285, -1.52451273715789],
        Some((5.793616091997, "V S V S")),
    ),
    ([-4.577530211351145, 4.634524146592749, -1.5143178086650257], None),
    ([-3.86801920974477, 4.692492836778999, -1.611150972396922], None),
    (
        [-2.9700937910373737, 1.2880564674213086, -2.0263401123277855],
        Some((3.849632385768, "S V S V")),
    ),
    ([-2.052697201638358e-1, -3.675596457420445, -1.7294613053422503], None),
    ([-2.369139991023584e-1, -3.200705091157995, -1.8473230473286868], None),
    (
        [-7.648676799401196, 3.3304355527987473, -3.1240568897086574e-1],
        Some((7.385225381640, "S V V S")),
    ),
    ([-6.733460142206955, 4.357443304726641, -4.4087888427596544e-1], None),
    (
        [9.216595721045325, 1.1733365973660852, -2.941995674196267e-1],
        Some((8.225897604096, "S V V S")),
    ),
    ([-3.104750318589863, -1.3299129838587789, -1.2761021371454935], None),
    ([-8.450788856131405e-2, -3.160983870270192, -1.8733838362061856], None),
    ([7.146377573505694e-3, -5.8041504612015085e-3, -1.136737090913139], None),
    ([-3.786351225900918, -2.2622472413896924e-1, 1.5821206468515872], None),
    ([-2.08315059954631, 3.2084626080468093, -2.6069534527689258], None),
    ([1.1692335896903495e-3, 9.492623264973695e-4, 1.3143448645921092], None),
];

/// Omniwheels at 60°/135°/225°/300° over scale × heading: seeded goals with
/// `|p|` from 1e-6 to 10 (one bearing per cell) and headings over the whole
/// turn, and the goals that did not certify before the four-vertex words
/// (docs/MATH.md §11.5): every answer passes [`check_goal`] (reaches its goal
/// under the testkit's integrator, certified by the testkit's check, within
/// the bounds, invariant under reversal and the mirror), and those with a
/// brute-force time match it.
#[test]
fn general_layout_is_certified_at_every_scale_and_heading() {
    let layout = Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap();
    let mut rng = Rng::new(0x6E4E_2A23);
    let mut goals: Vec<(Pose, Option<f64>)> = GENERAL_REGRESSIONS
        .iter()
        .map(|(q, r)| (Pose::new(q[0], q[1], q[2]), r.map(|r| r.0)))
        .collect();
    for e in -6..=1 {
        for k in 0..12 {
            let r = 10f64.powf(f64::from(e) + rng.unit());
            let b = rng.heading();
            let th = -PI + TAU * (f64::from(k) + rng.unit()) / 12.0;
            goals.push((Pose::new(r * b.cos(), r * b.sin(), th), None));
        }
    }
    let bad: Vec<String> = goals
        .par_iter()
        .flat_map_iter(|(g, brute)| {
            let size = g.x.hypot(g.y).max(g.theta.abs());
            match check_goal("omni_60_135_225_300", &layout, g, REL * size) {
                Err(e) => e,
                Ok(t) => match brute {
                    Some(b) if !((t - b).abs() <= 1e-9 * b) => {
                        vec![format!("{g:?}: T = {t:.12}, brute force {b:.12}")]
                    }
                    _ => Vec::new(),
                },
            }
        })
        .collect();
    assert!(bad.is_empty(), "{} failures:\n{}", bad.len(), bad.join("\n"));
}

/// Octahedral goals out to the solver's distance limit: every one solved,
/// ending on its goal, certified, within the spin/translation bounds, and
/// invariant under reversal and the symmetry group. Far from the start a
/// word whose level sits next to its time's pole can claim a time it does
/// not reach; the solver takes the fastest candidate that does. The listed
/// goals were "no trajectory found" before (a plane sweep of `layout_sweep
/// … plane 11`).
#[test]
fn octahedral_goals_are_solved_out_to_the_distance_limit() {
    let regressions: [(&str, [f64; 3]); 4] = [
        ("xdrive", [2.4270316996646658e5, -9.49658213220813e5, -1.2671332810697753e0]),
        ("mecanum", [-3.798267868242333e5, -4.5762366348589247e5, -3.198157327291362e-1]),
        ("mecanum", [-6.926817413069624e5, -2.12971305655265e5, 1.7704879219468408e0]),
        ("mecanum", [1.8559604487662477e5, -8.923457663246632e5, -5.369043498658956e-1]),
    ];
    let mut rng = Rng::new(0xFA2_0C7A);
    let mut failures = Vec::new();
    for (name, layout) in layouts().into_iter().take(2) {
        let mut goals: Vec<Pose> = regressions
            .iter()
            .filter(|r| r.0 == name)
            .map(|r| Pose::new(r.1[0], r.1[1], r.1[2]))
            .collect();
        for _ in 0..300 {
            let r = rng.log_uniform(1e2, 0.999 * omnisynth::MAX_DISTANCE);
            let b = rng.heading();
            goals.push(Pose::new(r * b.cos(), r * b.sin(), rng.heading()));
        }
        for g in goals {
            let tie = REL * g.x.hypot(g.y);
            if let Err(mut e) = check_goal(name, &layout, &g, tie) {
                failures.append(&mut e);
            }
        }
    }
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}
