//! One-dimensional root finding for the walk search: a Lipschitz-safe scan
//! of an interval (sign changes bracketed, intervals the Lipschitz bound
//! cannot exclude split) and Brent's method to machine precision.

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
            scan(f_of, hopeless, prev_u, u, prev_f, f, lip, 0, emit);
        }
        prev_u = u;
        prev_f = f;
    }
}

/// Find the roots of `f` in `(a, b)` given the end values: bisect sign
/// changes, split intervals the Lipschitz bound cannot exclude.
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
    if !hopeless(a, m) {
        scan(f, hopeless, a, m, fa, fm, lip, depth + 1, out);
    }
    if !hopeless(m, b) {
        scan(f, hopeless, m, b, fm, fb, lip, depth + 1, out);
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
