//! Facts of the paper and of docs/MATH.md: pure rotations, the 120° roll period,
//! switch-count bounds, far goals, physical bounds and bad input.

use crate::common::{angle_diff, integrate_independent, Rng};
use omnisynth::internal::solver::extremal::{
    integrate, lambda0, Piece, LAMBDA_TANGENT, MAX_PIECES,
};
use omnisynth::{solve, solve_relative, Error, Family, Pose};
use std::f64::consts::PI;

#[test]
fn pure_rotations_are_single_spins() {
    for k in -20..=20 {
        let th = PI * k as f64 / 20.0;
        let t = solve_relative(&Pose::new(0.0, 0.0, th)).unwrap();
        assert!((t.time() - th.abs()).abs() < 1e-12, "θ = {th}: {}", t.time());
        if th != 0.0 {
            assert_eq!(t.family(), Family::Spin);
            assert_eq!(t.structure(), "P");
        }
    }
    // headings are wrapped: 2π + 0.3 is 0.3
    let t = solve_relative(&Pose::new(0.0, 0.0, 2.0 * PI + 0.3)).unwrap();
    assert!((t.time() - 0.3).abs() < 1e-12);
    // and from any start
    let s = Pose::new(0.5, 0.5, 0.2);
    let t = solve(&s, &Pose::new(0.5, 0.5, 1.2)).unwrap();
    assert!((t.time() - 1.0).abs() < 1e-12, "{}", t.time());
}

/// Every full arc plus full spin of a roll turns the heading by 120°.
#[test]
fn roll_period_turns_the_heading_by_120_degrees() {
    let mut rng = Rng(0xF4C7_0001);
    let mut checked = 0;
    while checked < 200 {
        let th = rng.range(-PI, PI);
        let y0 = rng.range(-2.0, 2.0);
        let l = lambda0(y0, th);
        if !(l > LAMBDA_TANGENT + 0.05 && l < 5.9) {
            continue;
        }
        let mut buf = [Piece { controls: [0.0; 3], duration: 0.0 }; MAX_PIECES];
        let n = integrate(th, y0, 30.0, &mut buf);
        // interior pieces (skip the partial first and last): consecutive arc + spin pairs
        let turn = |p: &Piece| p.duration * (p.controls.iter().sum::<f64>() / 3.0);
        let is_spin = |p: &Piece| p.controls.iter().all(|v| *v == p.controls[0]);
        let mut pairs = 0;
        for k in 1..n.saturating_sub(2) {
            if !is_spin(&buf[k]) && is_spin(&buf[k + 1]) {
                let d = turn(&buf[k]) + turn(&buf[k + 1]);
                assert!((d.abs() - 2.0 * PI / 3.0).abs() < 1e-9, "λ0 {l}: arc + spin turn {d}");
                pairs += 1;
            }
        }
        assert!(pairs >= 1, "a roll over 30 s has full periods");
        checked += 1;
    }
}

/// Switch counts of returned trajectories respect the paper's bounds: at most
/// 18 in all, rolls at most 8, shuffles at most 7 (docs/MATH.md §4).
#[test]
fn switch_count_bounds() {
    let mut rng = Rng(0xF4C7_0002);
    let mut worst = [0usize; 4];
    for _ in 0..1500 {
        let g = Pose::new(rng.range(-9.0, 9.0), rng.range(-9.0, 9.0), rng.range(-PI, PI));
        let t = solve_relative(&g).unwrap();
        let f = t.family().label() as usize;
        worst[f] = worst[f].max(t.switches());
    }
    println!(
        "most switches seen: spin {}, roll {}, shuffle {}, tangent {}",
        worst[0], worst[1], worst[2], worst[3]
    );
    assert!(worst[0] == 0);
    assert!(worst[1] <= 8, "roll with {} switches", worst[1]);
    assert!(worst[2] <= 7, "shuffle with {} switches", worst[2]);
    assert!(worst[3] <= 18, "tangent with {} switches", worst[3]);
}

/// Far goals (|p| up to 1000) are solved exactly: the endpoint is within 1e-7
/// and time reversal and the bounds agree.
#[test]
fn far_goals_stay_exact() {
    let mut rng = Rng(0xF4C7_0003);
    for &r in &[20.0, 100.0, 300.0, 1000.0] {
        for _ in 0..25 {
            let a = rng.range(-PI, PI);
            let g = Pose::new(r * a.cos(), r * a.sin(), rng.range(-PI, PI));
            let t = solve_relative(&g).unwrap();
            assert_eq!(t.family(), Family::Tangent, "far goals are tangent-only");
            let e = integrate_independent(t.segments());
            let err = (e.0 - g.x).hypot(e.1 - g.y).max(angle_diff(e.2, g.theta).abs());
            assert!(err < 1e-7, "|p| = {r}: endpoint off by {err:e}");
            assert!(t.time() >= 0.75 * r - 1e-9 && t.time() <= r * 0.9 + 10.0, "{}", t.time());
            let back = solve_relative(&g.inverse()).unwrap().time();
            assert!((back - t.time()).abs() <= 1e-9 * t.time().max(1.0), "{back} vs {}", t.time());
        }
    }
}

#[test]
fn bad_poses_are_errors_not_panics() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for p in [Pose::new(bad, 0.0, 0.0), Pose::new(0.0, bad, 0.0), Pose::new(0.0, 0.0, bad)] {
            assert!(matches!(solve(&Pose::IDENTITY, &p), Err(Error::NonFinite { .. })));
            assert!(matches!(solve(&p, &Pose::IDENTITY), Err(Error::NonFinite { .. })));
        }
    }
    assert!(matches!(solve_relative(&Pose::new(1e300, 1e300, 0.0)), Err(Error::TooFar { .. })));
    let e = solve_relative(&Pose::new(f64::NAN, 0.0, 0.0)).unwrap_err().to_string();
    assert!(e.contains("x") && e.contains("not finite"), "{e}");
}

/// Goals reported by the C/OMPL work (issue 10) and the table's accuracy
/// tests: one direction of a pair came back `NoSolution`, or much slower than
/// the other. Each must be solved, end
/// at its goal and take the same time as its time reversal.
#[test]
#[allow(clippy::excessive_precision)] // the goals exactly as the planner printed them
fn regression_goals_from_the_ompl_planner() {
    let m = Pose::new(14.56466497695156, 2.3464585940011231, 1.1097731596897717);
    let a = Pose::new(19.320378332285535, 3.1127145532758494, 0.40078793576178784);
    let cases = [
        Pose::new(2.043615447350641, 3.7807922347071954, 1.1046572763302023),
        // Near-start goals whose atlas bin held one seed (the table's tests).
        Pose::new(0.0, 0.125, 0.0654),
        Pose::new(0.0, 0.125, 0.07),
        Pose::new(0.0, 0.12, 0.0654),
        Pose::new(-0.237, 0.116, 0.0053),
        m.relative(&a),
        a.relative(&m),
        // Interpolated states of the OMPL test whose canonical goal's tangent
        // search missed a root at the end of the first arc (u0 = π/3): 5.8224
        // and 8.0991 instead of 5.5647 and 8.0140.
        Pose::new(-6.435900989397921, 0.1909109203416337, 0.10523063964130497),
        Pose::new(4.317008334459068, -8.484845605823711, 0.6504008509799174),
    ];
    for g in cases {
        let t = solve_relative(&g).unwrap_or_else(|e| panic!("{g:?}: {e}"));
        let e = integrate_independent(t.segments());
        let err = (e.0 - g.x).hypot(e.1 - g.y).max(angle_diff(e.2, g.theta).abs());
        assert!(err < 1e-7, "{g:?}: endpoint off by {err:e}");
        let back = solve_relative(&g.inverse()).unwrap().time();
        assert!(
            (back - t.time()).abs() <= 1e-9 * t.time(),
            "{g:?}: {} vs reversed {back}",
            t.time()
        );
    }
}

/// Each goal's solution reaches it (independent integrator, 1e-9) no
/// slower than the verified time beside it (relative 1e-9).
fn meets_verified_bounds(cases: &[(Pose, f64)]) {
    for &(g, bound) in cases {
        let t = solve_relative(&g).unwrap_or_else(|e| panic!("{g:?}: {e}"));
        let e = integrate_independent(t.segments());
        let err = (e.0 - g.x).hypot(e.1 - g.y).max(angle_diff(e.2, g.theta).abs());
        assert!(err < 1e-9, "{g:?}: endpoint off by {err:e}");
        assert!(t.time() <= bound * (1.0 + 1e-9), "{g:?}: {} > {bound}", t.time());
    }
}

/// Short, nearly straight moves (`|p| < 0.3`, `|θ| ≪ |p|`) where the solver
/// returned a slower shuffle (up to 0.5%): it skipped seeds next to one
/// converged solution as sharing its basin, and there they converge to
/// another, faster one. Each time beside it is that of a trajectory found
/// with every seed refined (and checked here to reach its goal), an upper
/// bound the solver must meet.
#[test]
fn regression_goals_short_nearly_straight_moves() {
    let cases = [
        (
            Pose::new(-0.10004796966279339, 0.08028517745552415, -0.01133505728079945),
            0.137267347369,
        ),
        (
            Pose::new(0.2491421599484252, -0.10231864263604365, -0.0035217654980617837),
            0.260788974777,
        ),
        (Pose::new(0.01300078801118713, 0.11731850061534504, 0.013165482921829565), 0.129510865114),
        (
            Pose::new(0.23379015492776706, -0.11581597430109748, -0.000663825424904699),
            0.257520753314,
        ),
        (
            Pose::new(-0.09587755973252848, -0.05042864056218315, 0.008827357908452158),
            0.116459858556,
        ),
        (
            Pose::new(0.05430376707778991, -0.019254734647917146, 0.005924291312276046),
            0.062397259209,
        ),
    ];
    meets_verified_bounds(&cases);
}

/// Short moves with a large turn (and one nearly straight one) where the
/// solver found a slower roll before the extremal atlas was rebuilt with the
/// switch trigonometry taken from the crossings' geometry (2.3e-5 slower for
/// the last, 2–5e-8 for the others): the times beside them are of
/// trajectories checked here to reach their goals, upper bounds to meet.
#[test]
fn regression_goals_short_moves_with_a_large_turn() {
    let cases = [
        (
            Pose::new(-0.05251801136606164, -0.014169616279632822, -3.026794109675588),
            3.0539921378325605,
        ),
        (
            Pose::new(0.017828815270057318, -0.03850573946242242, 3.0029457777926516),
            3.024162297569154,
        ),
        (
            Pose::new(0.006179463736313352, -0.04135867041159599, 3.107174589414942),
            3.1280834952436813,
        ),
        (
            Pose::new(0.008413053149688586, 0.050591989222673675, 3.0893800387123216),
            3.115023448418317,
        ),
        (
            Pose::new(-0.014323951827202207, 0.008124718196094552, 2.174518710176792e-05),
            0.01643806151531357,
        ),
    ];
    meets_verified_bounds(&cases);
}

/// `T(g) = T(g⁻¹)` (time reversal) on 2,000 seeded random goals in the
/// disc `|p| ≤ 12`, all headings: the solver's searches of a goal and of its
/// reversal are different computations (different canonical goals), so a
/// root one of them misses shows up here.
#[test]
fn time_reversal_gives_the_same_time_on_random_goals() {
    use rayon::prelude::*;
    let mut rng = Rng(0xFAC7_0001);
    let goals: Vec<Pose> = (0..2000)
        .map(|_| {
            let (r, a) = (12.0 * rng.unit().sqrt(), rng.range(-PI, PI));
            Pose::new(r * a.cos(), r * a.sin(), rng.range(-PI, PI))
        })
        .collect();
    let bad: Vec<String> = goals
        .par_iter()
        .filter_map(|g| {
            let (t, back) =
                (solve_relative(g).unwrap().time(), solve_relative(&g.inverse()).unwrap().time());
            ((t - back).abs() > 1e-9 * t.max(1.0)).then(|| format!("{g:?}: {t} vs reversed {back}"))
        })
        .collect();
    assert!(
        bad.is_empty(),
        "{} of 2000 goals differ from their reversal:\n{}",
        bad.len(),
        bad.join("\n")
    );
}
