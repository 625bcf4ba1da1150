//! One-dimensional root finding for the walk search: a Lipschitz-safe scan
//! of an interval (sign changes bracketed, intervals the Lipschitz bound
//! cannot exclude split, runs where the residual vanishes identically taken
//! as one root) and Brent's method to machine precision.

use crate::model::Pose;

/// Sample `[lo, hi]` and report every root found, skipping the parts where
/// `hopeless(a, b)`.
pub(super) fn scan_interval(
    f_of: &dyn Fn(f64) -> f64,
    hopeless: &dyn Fn(f64, f64) -> bool,
    lo: f64,
    hi: f64,
    n: usize,
    g: &Pose,
    emit: &mut dyn FnMut(f64),
) {
    // |df/du0| ≤ 4 + 4 + |p|: |dy/du| ≤ (4/3)/(1/3) on arcs (0 on spins),
    // and the goal term turns with θ0 at rate |p|. An interval whose end
    // values have one sign and sum to more than L·width holds no root.
    let lip = 8.0 + g.x.hypot(g.y);
    let mut flat = Flat { tol: FLAT_ULPS * f64::EPSILON * (2.0 + g.x.hypot(g.y)), end: None };
    let mut prev_u = lo;
    let mut prev_f = f_of(lo);
    // The interval's ends are offered whatever their sign: a root exactly at
    // an end (the heading equation pins the first arc to be used up, u0 =
    // π/3, e.g. a dwell from a node) has no sign change next to it, and its
    // residual is rounding-small rather than 0 (`emit` checks the tolerance).
    // Without this, (3.3833, 5.4782, 0.1052) missed its optimum 5.5647 and
    // took 5.8224, while its 120° rotations found it.
    emit(lo);
    for k in 1..=n {
        let u = lo + (hi - lo) * k as f64 / n as f64;
        let f = f_of(u);
        if f == 0.0 || k == n {
            emit(u);
        }
        if !hopeless(prev_u, u) {
            scan(f_of, hopeless, prev_u, u, prev_f, f, lip, 0, &mut flat, emit);
        }
        prev_u = u;
        prev_f = f;
    }
}

/// The flat runs of one scan ([`is_flat`]): the rounding level below which
/// the residual counts as zero, and the end of the last flat interval
/// reported (a run of adjacent flat intervals is one root).
struct Flat {
    tol: f64,
    end: Option<f64>,
}

/// The residual is taken to vanish identically on an interval when it is
/// below this many ulps of `2 + |p|` (the scale of its terms) at five evenly
/// spaced points: rounding, a hundred times the noise seen on such runs.
pub const FLAT_ULPS: f64 = 64.0;

/// Intervals narrower than this are never taken as flat: a residual with a
/// double root has `|f| ≤ c·(u − r)²`, so five points below the flat level
/// over this width would need a curvature `c` below about `1e-4`, far under
/// the residual's (of order 1 to `|p|`).
pub const FLAT_MIN_WIDTH: f64 = 1e-4;

/// Whether `f` vanishes (to rounding, [`Flat::tol`]) at `a`, `b` and three
/// inner points of `[a, b]`: a continuum of roots. It happens when the walk's
/// first and last pieces and everything between them make one constant
/// control segment (a roll that is also a zero-dwell tangent walk, such as
/// `(4, 4, −π/2)`, a roll of time `3π/2`), or more generally when the part of
/// the walk between its two end pieces commutes with their common motion:
/// sliding the start along the first piece then slides the end along the last
/// and changes neither the trajectory's time nor its dwell, only where its
/// switching line lies. Splitting such an interval down to [`MAX_SPLIT_DEPTH`]
/// cost `2^18` evaluations per sample interval (0.2–0.6 s per goal) and found
/// only the same root again.
fn is_flat(f: &dyn Fn(f64) -> f64, a: f64, b: f64, fa: f64, fb: f64, fm: f64, tol: f64) -> bool {
    b - a >= FLAT_MIN_WIDTH
        && fa.abs() <= tol
        && fb.abs() <= tol
        && fm.abs() <= tol
        && f(0.75 * a + 0.25 * b).abs() <= tol
        && f(0.25 * a + 0.75 * b).abs() <= tol
}

/// Find the roots of `f` in `(a, b)` given the end values: bisect sign
/// changes, split intervals the Lipschitz bound cannot exclude, and report
/// one root, the midpoint, for a run of intervals where `f` vanishes
/// identically ([`is_flat`]) instead of splitting them.
#[allow(clippy::too_many_arguments)]
fn scan(
    f: &dyn Fn(f64) -> f64,
    hopeless: &dyn Fn(f64, f64) -> bool,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    lip: f64,
    depth: u32,
    flat: &mut Flat,
    out: &mut dyn FnMut(f64),
) {
    if fa == 0.0 || fb == 0.0 {
        return;
    }
    if (fa > 0.0) != (fb > 0.0) {
        out(bisect(f, a, b, fa, fb));
        return;
    }
    if depth >= MAX_SPLIT_DEPTH || fa.abs() + fb.abs() > lip * (b - a) {
        return;
    }
    let m = 0.5 * (a + b);
    let fm = f(m);
    if fm == 0.0 {
        out(m);
        return;
    }
    if fa.abs() <= flat.tol && fb.abs() <= flat.tol && is_flat(f, a, b, fa, fb, fm, flat.tol) {
        if flat.end != Some(a) {
            out(m);
        }
        flat.end = Some(b);
        return;
    }
    if !hopeless(a, m) {
        scan(f, hopeless, a, m, fa, fm, lip, depth + 1, flat, out);
    }
    if !hopeless(m, b) {
        scan(f, hopeless, m, b, fm, fb, lip, depth + 1, flat, out);
    }
}

/// Admissible start-progress intervals shorter than this are a single point
/// (the heading equation pins the start, e.g. for headings at nodes).
pub const INTERVAL_EPS: f64 = 1e-12;
/// Deepest split of a sample interval that the Lipschitz bound cannot
/// exclude (2^-18 of it).
pub const MAX_SPLIT_DEPTH: u32 = 18;
/// Root-polishing steps at most (the Brent iteration stops far earlier, at machine
/// precision).
pub const MAX_BISECTIONS: usize = 200;

/// The root of `f` in a sign-change bracket `[x0, x1]` with `f(x0) = f0`
/// and `f(x1) = f1`, to machine precision: Brent's method (inverse quadratic
/// interpolation and secant steps, safeguarded by bisection), stopped when
/// the bracket is a few ulps wide ([`ROOT_ULPS`]) or `f` vanishes. It keeps a
/// bracket throughout, like plain bisection, so a sign change at a
/// discontinuity converges to the jump (whose large residual the caller
/// rejects); smooth roots take about ten evaluations instead of fifty.
/// Returns the bracket end with the smaller `|f|`.
fn bisect(f: &dyn Fn(f64) -> f64, x0: f64, x1: f64, f0: f64, f1: f64) -> f64 {
    // Brent (1973), `zeroin`: b is the best estimate, [b, c] the bracket,
    // a the previous b.
    let (mut a, mut b, mut fa, mut fb) = (x0, x1, f0, f1);
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..MAX_BISECTIONS {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = ROOT_ULPS * f64::EPSILON * b.abs() + f64::MIN_POSITIVE;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let sr = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * sr;
                q = 1.0 - sr;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = sr * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (sr - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
    }
    b
}

/// Width, in units of the root's ulp (`f64::EPSILON·|u|`), at which the root
/// bracket of [`bisect`] counts as closed (each side at most this).
const ROOT_ULPS: f64 = 2.0;

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// Scan `f` over `[0, 1]` with 16 samples (goal at the origin): the
    /// roots reported and the evaluations taken.
    fn scan_all(f: &dyn Fn(f64) -> f64) -> (Vec<f64>, u64) {
        let calls = Cell::new(0u64);
        let counted = |u: f64| {
            calls.set(calls.get() + 1);
            f(u)
        };
        let mut roots = Vec::new();
        let g = Pose::new(0.0, 0.0, 0.0);
        scan_interval(&counted, &|_, _| false, 0.0, 1.0, 16, &g, &mut |u| roots.push(u));
        (roots, calls.get())
    }

    /// A residual that is rounding noise on `[0.3, 0.7]` and a line
    /// elsewhere: the flat run is one root (besides the interval's ends and
    /// the line's roots), found in few evaluations, not 2^18 per sample.
    #[test]
    fn a_flat_run_is_one_root() {
        let f = |u: f64| {
            let noise = 1e-16 * (1.0 + (1e3 * u).sin().abs());
            if u < 0.3 {
                0.3 - u + noise
            } else if u > 0.7 {
                u - 0.7 + noise
            } else {
                noise
            }
        };
        let (roots, calls) = scan_all(&f);
        let inner: Vec<f64> = roots.iter().copied().filter(|u| (0.3..=0.7).contains(u)).collect();
        assert!(!inner.is_empty() && inner.len() <= 4, "{roots:?}");
        assert!(calls < 20_000, "{calls} evaluations");
    }

    /// A double root that is not flat (`f = (u − ½)²`) is not taken for a
    /// flat run: nothing is reported near it but what a sign change or an
    /// exact zero gives, and the scan still splits near it.
    #[test]
    fn a_double_root_is_not_a_flat_run() {
        let (roots, _) = scan_all(&|u: f64| (u - 0.5) * (u - 0.5) + 1e-30);
        assert!(roots.iter().all(|&u| u == 0.0 || u == 1.0 || (u - 0.5).abs() < 1e-6), "{roots:?}");
        let (flat_roots, _) = scan_all(&|_| 1e-17);
        // Identically flat: one root for the whole run plus the two ends.
        assert!(flat_roots.len() <= 3, "{flat_roots:?}");
    }
}
