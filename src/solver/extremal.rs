//! Extremals of the Maximum Principle in switching-line coordinates (docs/MATH.md §4).
//!
//! In a frame whose X axis is the switching line, wheel `i` runs at
//! `v_i = −sign(φ_i)` with `φ_i(y, θ) = y − 2 sin(θ + a_i)`: the y coordinate of
//! the switching point `S_i`, the body point at distance 2 opposite wheel `i`.
//! Between switches the control is constant, so `S_i` moves on a circle about
//! the instantaneous centre (or on a line) and its `y` is a sinusoid (or affine)
//! in time: switch times are closed-form roots, no time stepping.
//!
//! A switch flips exactly one wheel: `φ̇_i` does not depend on `v_i` itself, so
//! the switching function keeps its direction through its zero.

use crate::model::{Controls, Pose, Twist, WHEEL_ANGLES, WHEEL_COS, WHEEL_SIN};
use std::f64::consts::TAU;

/// The switching functions `φ_i = y − 2 sin(θ + a_i)` at a line-frame `(y, θ)`.
#[must_use]
pub fn switching_functions(y: f64, theta: f64) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (i, o) in out.iter_mut().enumerate() {
        *o = y - 2.0 * (theta + WHEEL_ANGLES[i]).sin();
    }
    out
}

/// `λ0 = |φ1| + |φ2| + |φ3|`, constant along an extremal (minus the Hamiltonian).
#[must_use]
pub fn lambda0(y: f64, theta: f64) -> f64 {
    switching_functions(y, theta).iter().map(|p| p.abs()).sum()
}

/// A switching function this close to 0 is on its switch: the wheel takes
/// the sign its derivative gives.
pub const ZERO_PHI: f64 = 1e-13;
/// A control turning slower than this is a straight line.
pub const STRAIGHT_OMEGA: f64 = 1e-12;
/// A switching point this close to the instantaneous centre does not move.
pub const ZERO_RHO: f64 = 1e-14;
/// A switch due within this of a full turn is due now.
pub const PERIOD_EPS: f64 = 1e-13;
/// An extremal integrated to within this of the requested time reached it
/// (shorter means it chattered past [`MAX_PIECES`]).
pub const DONE_EPS: f64 = 1e-12;

/// `√3`-related constant: `2√3`, the tangent level of `λ0`.
pub const LAMBDA_TANGENT: f64 = 3.464_101_615_137_754_6;

/// Derivative of `φ_i` along the flow; it does not depend on `v_i`.
fn phi_rate(i: usize, theta: f64, v: &Controls) -> f64 {
    let ci = (theta + WHEEL_ANGLES[i]).cos();
    let mut r = 0.0;
    for j in 0..3 {
        if j != i {
            r += ((theta + WHEEL_ANGLES[j]).cos() - ci) * v[j];
        }
    }
    2.0 / 3.0 * r
}

/// The extremal control at a line-frame `(y, θ)`; a zero switching function
/// takes the sign its derivative gives.
#[must_use]
pub fn extremal_controls(y: f64, theta: f64) -> Controls {
    let phi = switching_functions(y, theta);
    let mut v = [0.0; 3];
    for i in 0..3 {
        v[i] = if phi[i] > 0.0 { -1.0 } else { 1.0 };
    }
    for i in 0..3 {
        if phi[i].abs() < ZERO_PHI {
            let r = phi_rate(i, theta, &v);
            v[i] = if r > 0.0 { -1.0 } else { 1.0 };
        }
    }
    v
}

/// Switching functions at least this far from 0, computed from the
/// heading's sine and cosine, have the sign [`switching_functions`] gives
/// them (the two differ by rounding, ~1e-15).
const PHI_SIGN_MARGIN: f64 = 1e-9;

/// [`extremal_controls`] at heading `θ` of sine and cosine `(st, ct)`, bit
/// for bit: the switching functions `y − 2 sin(θ + a_i)` from them and the
/// wheels' (no library call; the three `sin` calls of
/// [`switching_functions`] were a twentieth of the table-seeded solve's
/// time), and [`extremal_controls`] itself where one is within
/// [`PHI_SIGN_MARGIN`] of 0.
#[inline]
fn extremal_controls_trig(y: f64, theta: f64, st: f64, ct: f64) -> Controls {
    let phi = [0, 1, 2].map(|i| y - 2.0 * (st * WHEEL_COS[i] + ct * WHEEL_SIN[i]));
    if phi.iter().any(|p| p.abs() < PHI_SIGN_MARGIN) {
        return extremal_controls(y, theta);
    }
    phi.map(|p| if p > 0.0 { -1.0 } else { 1.0 })
}

/// A pose in the switching-line frame: `(X, y, θ)`.
pub type LinePose = Pose;

/// A constant-control piece of an extremal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Wheel controls (each ±1).
    pub controls: Controls,
    /// Duration.
    pub duration: f64,
}

/// Most pieces an extremal may have: beyond the 18-switch bound of optimal
/// trajectories, with room for the near-`λ0 = 3` chatter the sweeps cap.
pub const MAX_PIECES: usize = 24;

/// Crossings with `|cos γ|` above this (nearly tangential: `γ`, hence the
/// switch time, is ill-conditioned there) get the trigonometry of their turn
/// from the computed time, not from the crossing's geometry.
const TRIG_MAX_COS: f64 = 0.9;

/// Crossings whose turns' pseudo-angles ([`turn_rank`]) are within this
/// of each other, or of a full turn, are ranked by their exact switch
/// times ([`earliest_switch_exact`]): far above the few `1e-15` by which
/// the crossing's geometry and the switch-time formula can disagree, so
/// every other ranking is the exact one.
const RANK_MARGIN: f64 = 1e-9;

/// A pseudo-angle of the unit vector `(c, s)`: increasing with its angle
/// on `[0, 2π)`, onto `[0, 4)`, with slope between 1/2 and 1 (the
/// "diamond angle", without branches or a library call).
#[inline(always)]
fn turn_rank(c: f64, s: f64) -> f64 {
    // On (−π/2, 3π/2): s/(|c| + |s|) on the right half, 2 minus it on the left.
    let r = s / (c.abs() + s.abs());
    let p = if c >= 0.0 { r } else { 2.0 - r };
    if p < 0.0 {
        p + 4.0
    } else {
        p
    }
}

/// One wheel's next crossing under a turning control, from the crossing's
/// geometry (no library call): `cos γ` (`u`), the sign of `γ` in `β ± γ`,
/// and the sine and cosine of `β ± γ`. `None` when the wheel never crosses.
#[inline(always)]
fn crossing(cy: f64, st: f64, ct: f64, v: &Controls, vd: &Vertex, i: usize) -> Option<Crossing> {
    // d = R(θ)·e with e = b_i − ic fixed in the body: |d| = ρ_i and the
    // angle of d from the y axis is β = π/2 − θ − α_i.
    let rho = vd.rho[i];
    if rho < ZERO_RHO || cy.abs() >= rho {
        return None;
    }
    let u = -cy / rho;
    // dφ/dt at ωt = β ± γ has the sign of ∓ω; we need the sign of v_i.
    let sign = if vd.tw.omega * v[i] < 0.0 { 1.0 } else { -1.0 };
    // sin β = cos(θ + α), cos β = sin(θ + α).
    let (sa, ca) = vd.alpha_trig[i];
    let (sin_b, cos_b) = (ct * ca - st * sa, st * ca + ct * sa);
    let sin_g = ((1.0 - u) * (1.0 + u)).sqrt();
    let s = sin_b * u + sign * cos_b * sin_g;
    let c = cos_b * u - sign * sin_b * sin_g;
    Some(Crossing { u, sign, s, c })
}

/// See [`crossing`].
#[derive(Clone, Copy)]
struct Crossing {
    u: f64,
    sign: f64,
    s: f64,
    c: f64,
}

/// The switch time of a crossing from heading `θ`: `((β ± γ)/ω) mod` the
/// period, with `γ = acos u`, and whether it was snapped to now (due
/// within [`PERIOD_EPS`] of a full turn).
#[inline]
fn switch_time(th: f64, vd: &Vertex, i: usize, cr: &Crossing) -> (f64, bool) {
    let beta = std::f64::consts::FRAC_PI_2 - th - vd.alpha[i];
    let gamma = cr.u.acos();
    let x = if cr.sign > 0.0 { beta + gamma } else { beta - gamma };
    let period = vd.period;
    let dt = rem_period(x / vd.tw.omega, x * vd.turns_per_x, vd);
    if dt > period - PERIOD_EPS {
        (0.0, true)
    } else {
        (dt, false)
    }
}

/// The earliest switch from line pose `(x, y)` with heading `θ` (sine and
/// cosine `(st, ct)`) under control `v`: `(dt, wheel)`, or `(∞, 3)`.
///
/// With `ω ≠ 0` the switching point `S_i` turns about the instantaneous
/// centre `c`: `φ_i(t) = c_y + A cos ωt + B sin ωt = c_y + ρ cos(ωt − β)`,
/// so the crossings are `ωt = β ± acos(−c_y/ρ)`; the sign of `dφ/dt` picks
/// the one that leaves the side `sign(−v_i)`.
///
/// The wheels' crossings are ranked by the pseudo-angle ([`turn_rank`]) of
/// their turns `|ω|·dt`, whose sine and cosine the crossing's geometry gives
/// without a library call, and only the earliest one's switch time is
/// computed (one `acos` and one `rem_euclid` instead of three: they were a
/// seventh of the table-seeded solve's time). Near-ties and crossings
/// within [`RANK_MARGIN`] of a full turn are ranked by their exact switch
/// times ([`earliest_switch_exact`]), so the answer is that of
/// [`earliest_switch_exact`] bit for bit.
///
/// With `TRIG`, also the sine and cosine of the turn `ω·dt` up to the switch
/// where the crossing's geometry gives them without a library call:
/// `ω·dt ≡ β ± γ (mod 2π)` with `cos γ = −c_y/ρ` and `β = π/2 − θ − α`, so
/// they are those of `β ± γ`, from `(sin θ, cos θ)`, the wheel's
/// `(sin α, cos α)` and `cos γ` (within a few ulps of `sin_cos(ω·dt)`; a
/// quarter of the near-start solver's time went to `sin_cos`). `None` on
/// straight controls, at a switch snapped to now, and for crossings steeper
/// than [`TRIG_MAX_COS`].
#[inline]
fn earliest_switch_with<const TRIG: bool>(
    y: f64,
    th: f64,
    st: f64,
    ct: f64,
    v: &Controls,
    vd: &Vertex,
) -> (f64, usize, Option<(f64, f64)>) {
    let tw = &vd.tw;
    if tw.omega.abs() < STRAIGHT_OMEGA {
        let (dt, who) = straight_switch(y, st, ct, v, tw);
        return (dt, who, None);
    }
    let cy = y + st * vd.icx + ct * vd.icy;
    let omega_sign = if tw.omega > 0.0 { 1.0 } else { -1.0 };
    let mut crossings = [None; 3];
    let mut count = 0;
    let mut only = 3;
    for (i, slot) in crossings.iter_mut().enumerate() {
        *slot = crossing(cy, st, ct, v, vd, i);
        if slot.is_some() {
            count += 1;
            only = i;
        }
    }
    if count < 2 {
        // Nothing to rank: the one crossing's time (or none).
        let Some(cr) = crossings.get(only).copied().flatten() else {
            return (f64::INFINITY, 3, None);
        };
        let (dt, snapped) = switch_time(th, vd, only, &cr);
        return (dt, only, switch_trig::<TRIG>(&cr, snapped));
    }
    // The two smallest ranks and the first one's wheel.
    let (mut first, mut second, mut who) = (f64::INFINITY, f64::INFINITY, 3);
    for (i, cr) in crossings.iter().enumerate() {
        let Some(cr) = cr else { continue };
        let rank = turn_rank(cr.c, omega_sign * cr.s);
        if !(RANK_MARGIN..=4.0 - RANK_MARGIN).contains(&rank) {
            // At a full turn (or NaN): the exact times decide.
            return earliest_switch_exact::<TRIG>(th, &crossings, vd);
        }
        if rank < first {
            (second, first, who) = (first, rank, i);
        } else if rank < second {
            second = rank;
        }
    }
    if second - first <= RANK_MARGIN {
        return earliest_switch_exact::<TRIG>(th, &crossings, vd);
    }
    let cr = crossings[who].expect("the earliest wheel crosses");
    let (dt, snapped) = switch_time(th, vd, who, &cr);
    (dt, who, switch_trig::<TRIG>(&cr, snapped))
}

/// The sine and cosine of the turn up to the switch of crossing `cr`
/// where [`earliest_switch_with`] offers them.
#[inline]
fn switch_trig<const TRIG: bool>(cr: &Crossing, snapped: bool) -> Option<(f64, f64)> {
    if !TRIG || snapped || cr.u.abs() > TRIG_MAX_COS {
        return None;
    }
    Some((cr.s, cr.c))
}

/// [`earliest_switch_with`] on a straight control: `φ_i` is affine in time.
#[inline]
fn straight_switch(y: f64, st: f64, ct: f64, v: &Controls, tw: &Twist) -> (f64, usize) {
    let mut best = (f64::INFINITY, 3);
    let rate = st * tw.ux + ct * tw.uy;
    for i in 0..3 {
        let (bx, by) = (-2.0 * WHEEL_COS[i], -2.0 * WHEEL_SIN[i]);
        let sy = y + st * bx + ct * by;
        if rate * v[i] > 0.0 {
            let dt = (-sy / rate).max(0.0);
            if dt < best.0 {
                best = (dt, i);
            }
        }
    }
    best
}

/// [`earliest_switch_with`] on a turning control from every wheel's exact
/// switch time ([`switch_time`]): the earliest, the first wheel on ties.
#[inline(never)]
fn earliest_switch_exact<const TRIG: bool>(
    th: f64,
    crossings: &[Option<Crossing>; 3],
    vd: &Vertex,
) -> (f64, usize, Option<(f64, f64)>) {
    let mut best = (f64::INFINITY, 3, None);
    for (i, cr) in crossings.iter().enumerate() {
        let Some(cr) = cr else { continue };
        let (dt, snapped) = switch_time(th, vd, i, cr);
        if dt < best.0 {
            best = (dt, i, switch_trig::<TRIG>(cr, snapped));
        }
    }
    best
}

/// Body-frame constants of a bang-bang control: its instantaneous centre and,
/// per wheel, the polar form `(ρ_i, α_i)` of `b_i − ic` (switching point
/// relative to the centre).
struct Vertex {
    /// The control (each ±1).
    controls: Controls,
    /// The control's twist ([`Twist::from_controls`]).
    tw: Twist,
    icx: f64,
    icy: f64,
    rho: [f64; 3],
    alpha: [f64; 3],
    /// `(sin α_i, cos α_i)`.
    alpha_trig: [(f64, f64); 3],
    /// The time of a full turn, `2π/|ω|`, and its split for [`rem_period`]:
    /// `period_hi` its leading 26 significant bits, `period_lo` the rest.
    period: f64,
    period_hi: f64,
    period_lo: f64,
    /// `1/(ω·period)`, `±1/2π`: the turns of a turn angle `x`, whose time
    /// is `x/ω`, are about `x·turns_per_x`.
    turns_per_x: f64,
}

/// The eight bang-bang controls' [`Vertex`], indexed by [`vertex_index`].
fn vertices() -> &'static [Vertex; 8] {
    static TABLE: std::sync::OnceLock<[Vertex; 8]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        std::array::from_fn(|m| {
            let c: Controls = [0, 1, 2].map(|i| if m >> i & 1 == 1 { 1.0 } else { -1.0 });
            let tw = Twist::from_controls(&c);
            let (icx, icy) = (-tw.uy / tw.omega, tw.ux / tw.omega);
            let mut rho = [0.0; 3];
            let mut alpha = [0.0; 3];
            for i in 0..3 {
                let ex = -2.0 * WHEEL_COS[i] - icx;
                let ey = -2.0 * WHEEL_SIN[i] - icy;
                rho[i] = ex.hypot(ey);
                alpha[i] = ey.atan2(ex);
            }
            let period = TAU / tw.omega.abs();
            let period_hi = f64::from_bits(period.to_bits() & !PERIOD_LO_MASK);
            Vertex {
                controls: c,
                tw,
                icx,
                icy,
                rho,
                alpha,
                alpha_trig: alpha.map(f64::sin_cos),
                period,
                period_hi,
                period_lo: period - period_hi,
                turns_per_x: 1.0 / (tw.omega * period),
            }
        })
    })
}

/// Index of a bang-bang control in [`vertices`]: bit `i` set when wheel
/// `i` runs forward (flipping wheel `i` flips bit `i`).
#[inline]
fn vertex_index(v: &Controls) -> usize {
    usize::from(v[0] > 0.0) | usize::from(v[1] > 0.0) << 1 | usize::from(v[2] > 0.0) << 2
}

/// The significand bits of a period left out of its leading part: a
/// product of that part and an integer below 2^27 is exact.
const PERIOD_LO_MASK: u64 = (1 << 27) - 1;

/// Quotients up to this many periods take [`rem_period`]'s fast path.
const REM_FAST_TURNS: f64 = 1_048_576.0;

/// `a.rem_euclid(vd.period)` bit for bit, given `turns ≈ a/p` (to a few
/// ulps: [`Vertex::turns_per_x`] gives it without waiting for the division
/// that makes `a`), without `fmod`'s bitwise long division (a fiftieth of
/// the table-seeded solve's time). With `q` the truncated `turns`,
/// `(a − q·p_hi) − q·p_lo` is `fmod`'s exact `a − q·p`: both products are
/// exact (26- and 27-bit factors times `|q| < 2^20`) and so are both
/// differences (multiples of `ulp(p)` below `2p` in size, `a` being in
/// `p`'s binade or above when `q ≠ 0`); a `q` one off where `turns`
/// rounded across an integer is corrected by one period (exactly, the
/// result being `fmod`'s); then a negative remainder gets `p` added, as in
/// `rem_euclid`. Beyond [`REM_FAST_TURNS`] periods, or not finite:
/// `rem_euclid` itself.
#[inline]
fn rem_period(a: f64, turns: f64, vd: &Vertex) -> f64 {
    let p = vd.period;
    if !(a.abs() < REM_FAST_TURNS * p) {
        return a.rem_euclid(p);
    }
    let q = turns as i64 as f64;
    let mut r = (a - q * vd.period_hi) - q * vd.period_lo;
    // `fmod(a, p)`: the sign of `a`, below `p` in size.
    if a >= 0.0 {
        if r < 0.0 {
            r += p;
        } else if r >= p {
            r -= p;
        }
    } else if r > 0.0 {
        r -= p;
    } else if r <= -p {
        r += p;
    }
    if r == 0.0 {
        r = 0.0f64.copysign(a);
    }
    if r < 0.0 {
        r + p
    } else {
        r
    }
}

/// Integrate the extremal with switching line `(θ0, y0)` for `t_total`,
/// calling `piece` for each constant-control piece. Returns the final
/// line-frame pose and the number of pieces; stops early (short of
/// `t_total`) after [`MAX_PIECES`] pieces.
#[inline]
fn run(
    theta0: f64,
    y0: f64,
    t_total: f64,
    mut piece: impl FnMut(&Controls, f64),
) -> (LinePose, usize, f64) {
    let (mut st, mut ct) = theta0.sin_cos();
    let (mut x, mut y, mut th) = (0.0, y0, theta0);
    let table = vertices();
    let mut m = vertex_index(&extremal_controls_trig(y0, theta0, st, ct));
    let mut t = 0.0;
    let mut n = 0;
    while t < t_total && n < MAX_PIECES {
        let vd = &table[m];
        let (v, tw) = (&vd.controls, vd.tw);
        let (dt, who, trig) = earliest_switch_with::<true>(y, th, st, ct, v, vd);
        let step = dt.min(t_total - t);
        piece(v, step);
        n += 1;
        // As in endpoint_and_jacobian (the two stay bit for bit the same).
        let (d, sw, cw) = match trig {
            Some((sw, cw)) if step == dt => (tw.exp_with_trig(step, sw, cw), sw, cw),
            _ => tw.exp_trig(step),
        };
        x += ct * d.x - st * d.y;
        y += st * d.x + ct * d.y;
        th += d.theta;
        (st, ct) = (st * cw + ct * sw, ct * cw - st * sw);
        t += step;
        if who < 3 && step == dt {
            m ^= 1 << who;
        }
    }
    (LinePose::new(x, y, th), n, t)
}

/// Integrate the extremal from the identity with switching line `(θ0, y0)` for
/// a total time `t_total`, writing its pieces into `out`. Returns the number
/// of pieces (capped at [`MAX_PIECES`]; a capped extremal stops early: check
/// [`total_time`]).
pub fn integrate(theta0: f64, y0: f64, t_total: f64, out: &mut [Piece; MAX_PIECES]) -> usize {
    let mut n = 0;
    run(theta0, y0, t_total, |v, d| {
        out[n] = Piece { controls: *v, duration: d };
        n += 1;
    });
    n
}

/// [`endpoint_of`] with the control of the last piece.
#[must_use]
pub fn endpoint_and_control(theta0: f64, y0: f64, t: f64) -> Option<(Pose, Controls)> {
    let mut last = [0.0; 3];
    let (end, _, done) = run(theta0, y0, t, |v, _| last = *v);
    if done < t - DONE_EPS {
        return None;
    }
    let (s, c) = theta0.sin_cos();
    let dy = end.y - y0;
    Some((Pose::new(c * end.x + s * dy, -s * end.x + c * dy, end.theta - theta0), last))
}

/// The goal reached by the extremal `(θ0, y0)` after time `t` (no allocation),
/// or `None` if it chatters past [`MAX_PIECES`] first:
/// `goal_θ = θ − θ0`, `(goal_x, goal_y) = R(−θ0)·(X, y − y0)`.
#[inline]
#[must_use]
pub fn endpoint_of(theta0: f64, y0: f64, t: f64) -> Option<Pose> {
    let (end, _, done) = run(theta0, y0, t, |_, _| {});
    if done < t - DONE_EPS {
        return None;
    }
    let (s, c) = theta0.sin_cos();
    let dy = end.y - y0;
    Some(Pose::new(c * end.x + s * dy, -s * end.x + c * dy, end.theta - theta0))
}

/// Smallest `|∇φ·f⁻|` (the rate at which a switching function crosses zero)
/// for which the saltation of a switch is applied to the sensitivities: a
/// switch met tangentially has no well-defined jump.
pub const SALTATION_MIN_RATE: f64 = 1e-12;

/// The goal reached by the extremal `(θ0, y0)` after time `t`, with its exact
/// Jacobian: `jac[row][col]`, rows the goal's `(x, y, θ)`, columns `θ0`, `y0`
/// and `T`. The line-frame state's sensitivities to `(θ0, y0)` are carried
/// through every piece (the SE(2) flow of a constant control) and through
/// every switch (the saltation `S ← S + (f⁺ − f⁻)(∇φ·S)/(∇φ·f⁻)`, with
/// `∇φ_i = (0, 1, −2 cos(θ + a_i))` in `(X, y, θ)`); the `T` column is the
/// last piece's velocity. `None` if the extremal chatters past
/// [`MAX_PIECES`] before `t`, or `t` is negative or NaN. The f32 twin is
/// `omnisynth_gpu::kernels::common::extremal_end`.
#[must_use]
pub fn endpoint_and_jacobian(theta0: f64, y0: f64, t_total: f64) -> Option<(Pose, [[f64; 3]; 3])> {
    endpoint_and_jacobian_with(theta0, y0, t_total, |_, _| {})
}

/// [`endpoint_and_jacobian`] that also writes the extremal's pieces into
/// `out` (the pieces [`integrate`] gives, bit for bit) and returns their count.
#[must_use]
pub fn endpoint_jacobian_and_pieces(
    theta0: f64,
    y0: f64,
    t_total: f64,
    out: &mut [Piece; MAX_PIECES],
) -> Option<(Pose, [[f64; 3]; 3], usize)> {
    let mut n = 0;
    let (g, jac) = endpoint_and_jacobian_with(theta0, y0, t_total, |v, d| {
        out[n] = Piece { controls: *v, duration: d };
        n += 1;
    })?;
    Some((g, jac, n))
}

/// [`endpoint_and_jacobian`], calling `piece` for each constant-control piece.
#[inline]
fn endpoint_and_jacobian_with(
    theta0: f64,
    y0: f64,
    t_total: f64,
    mut piece: impl FnMut(&Controls, f64),
) -> Option<(Pose, [[f64; 3]; 3])> {
    if !(t_total >= 0.0) {
        return None;
    }
    let line_velocity = |tw: &Twist, st: f64, ct: f64| -> [f64; 3] {
        [ct * tw.ux - st * tw.uy, st * tw.ux + ct * tw.uy, tw.omega]
    };
    let (s0, c0) = theta0.sin_cos();
    let (mut st, mut ct) = (s0, c0);
    let (mut x, mut y, mut th) = (0.0, y0, theta0);
    let table = vertices();
    let mut m = vertex_index(&extremal_controls_trig(y0, theta0, s0, c0));
    // Sensitivities of the line-frame (X, y, θ) to (θ0, y0).
    let mut sx = [0.0, 0.0];
    let mut sy = [0.0, 1.0];
    let mut sth = [1.0, 0.0];
    let mut t = 0.0;
    let mut n = 0;
    let mut tw = table[m].tw;
    while t < t_total && n < MAX_PIECES {
        let vd = &table[m];
        let v = &vd.controls;
        tw = vd.tw;
        let (dt, who, trig) = earliest_switch_with::<true>(y, th, st, ct, v, vd);
        let step = dt.min(t_total - t);
        piece(v, step);
        n += 1;
        // exp_trig is exp with the sine and cosine of its turn (bit for bit);
        // a piece that ends at a well-conditioned switch has them already.
        let (d, sw, cw) = match trig {
            Some((sw, cw)) if step == dt => (tw.exp_with_trig(step, sw, cw), sw, cw),
            _ => tw.exp_trig(step),
        };
        let dx = ct * d.x - st * d.y;
        let dy = st * d.x + ct * d.y;
        x += dx;
        y += dy;
        th += d.theta;
        // A change of the piece's start heading turns its displacement.
        for c in 0..2 {
            sx[c] -= dy * sth[c];
            sy[c] += dx * sth[c];
        }
        (st, ct) = (st * cw + ct * sw, ct * cw - st * sw);
        t += step;
        if who < 3 && step == dt {
            let fm = line_velocity(&tw, st, ct);
            m ^= 1 << who;
            tw = table[m].tw;
            let fp = line_velocity(&tw, st, ct);
            let gth = -2.0 * (ct * WHEEL_COS[who] - st * WHEEL_SIN[who]);
            let den = fm[1] + gth * fm[2];
            if den.abs() > SALTATION_MIN_RATE {
                for c in 0..2 {
                    let k = (sy[c] + gth * sth[c]) / den;
                    sx[c] += (fp[0] - fm[0]) * k;
                    sy[c] += (fp[1] - fm[1]) * k;
                    sth[c] += (fp[2] - fm[2]) * k;
                }
            }
        }
    }
    if t < t_total - DONE_EPS {
        return None;
    }
    let yy = y - y0;
    let g = Pose::new(c0 * x + s0 * yy, -s0 * x + c0 * yy, th - theta0);
    // sin and cos of the goal's heading θ − θ0, from those of θ and θ0.
    let (sg, cg) = (st * c0 - ct * s0, ct * c0 + st * s0);
    let rate = [cg * tw.ux - sg * tw.uy, sg * tw.ux + cg * tw.uy, tw.omega];
    let d_theta0 = [c0 * sx[0] + s0 * sy[0] + g.y, -s0 * sx[0] + c0 * sy[0] - g.x, sth[0] - 1.0];
    let d_y0 = [c0 * sx[1] + s0 * (sy[1] - 1.0), -s0 * sx[1] + c0 * (sy[1] - 1.0), sth[1]];
    let mut jac = [[0.0; 3]; 3];
    for row in 0..3 {
        jac[row] = [d_theta0[row], d_y0[row], rate[row]];
    }
    Some((g, jac))
}

/// Sum of the pieces' durations.
#[must_use]
pub fn total_time(pieces: &[Piece]) -> f64 {
    pieces.iter().map(|p| p.duration).sum()
}

/// The goal (relative pose from the identity) reached by pieces.
#[must_use]
pub fn pieces_end(pieces: &[Piece]) -> Pose {
    let mut g = Pose::IDENTITY;
    for pc in pieces {
        g = g.compose(&Twist::from_controls(&pc.controls).exp(pc.duration));
    }
    g
}

/// The goal reached by the extremal `(θ0, y0)` after time `t`, or `None` if
/// the extremal chatters past [`MAX_PIECES`] first.
#[must_use]
pub fn endpoint(theta0: f64, y0: f64, t: f64) -> Option<Pose> {
    let mut buf = [Piece { controls: [0.0; 3], duration: 0.0 }; MAX_PIECES];
    let n = integrate(theta0, y0, t, &mut buf);
    let done = total_time(&buf[..n]);
    if done < t - DONE_EPS {
        return None;
    }
    Some(pieces_end(&buf[..n]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth_testkit::unit;
    use std::f64::consts::TAU;

    fn vertex(v: &Controls) -> &'static Vertex {
        &vertices()[vertex_index(v)]
    }

    /// The turn's trigonometry from the crossing's geometry is that of the
    /// switch time, `sin_cos(ω·dt)`, to a few ulps, on seeded random states
    /// and controls, and is offered for most switches.
    #[test]
    fn switch_trig_matches_the_switch_time() {
        let mut rng = 0x5EED_7216;
        let (mut offered, mut switches) = (0, 0);
        for _ in 0..200_000 {
            let m = (unit(&mut rng) * 8.0) as usize % 8;
            let v: Controls = [0, 1, 2].map(|i| if m >> i & 1 == 1 { 1.0 } else { -1.0 });
            let y = 4.0 * (2.0 * unit(&mut rng) - 1.0);
            let th = 40.0 * (2.0 * unit(&mut rng) - 1.0);
            let (st, ct) = th.sin_cos();
            let vd = vertex(&v);
            let (dt, who, trig) = earliest_switch_with::<true>(y, th, st, ct, &v, vd);
            assert_eq!((dt.to_bits(), who), {
                let (d, w, _) = earliest_switch_with::<false>(y, th, st, ct, &v, vd);
                (d.to_bits(), w)
            });
            if who < 3 {
                switches += 1;
            }
            if let Some((s, c)) = trig {
                offered += 1;
                let (s0, c0) = (vd.tw.omega * dt).sin_cos();
                let err = (s - s0).abs().max((c - c0).abs());
                assert!(err < 1e-13 * (1.0 + th.abs()), "y {y}, θ {th}, v {v:?}: off by {err:e}");
            }
        }
        assert!(offered * 2 > switches, "trig offered for {offered} of {switches} switches");
    }

    /// The earliest switch as it was before the ranking by pseudo-angle:
    /// every wheel's switch time computed and compared.
    fn exhaustive_switch(
        y: f64,
        th: f64,
        st: f64,
        ct: f64,
        v: &Controls,
        vd: &Vertex,
    ) -> (f64, usize, Option<(f64, f64)>) {
        let tw = &vd.tw;
        let mut best = (f64::INFINITY, 3);
        let cy = y + st * vd.icx + ct * vd.icy;
        let period = TAU / tw.omega.abs();
        let mut geometry = (0.0, 0.0);
        for i in 0..3 {
            let rho = vd.rho[i];
            if rho < ZERO_RHO || cy.abs() >= rho {
                continue;
            }
            let beta = std::f64::consts::FRAC_PI_2 - th - vd.alpha[i];
            let u = -cy / rho;
            let gamma = u.acos();
            let sign = if tw.omega * v[i] < 0.0 { 1.0 } else { -1.0 };
            let x = if sign > 0.0 { beta + gamma } else { beta - gamma };
            let mut dt = (x / tw.omega).rem_euclid(period);
            let mut snapped = false;
            if dt > period - PERIOD_EPS {
                dt = 0.0;
                snapped = true;
            }
            if dt < best.0 {
                best = (dt, i);
                geometry = (u, if snapped { 0.0 } else { sign });
            }
        }
        let (u, sign) = geometry;
        if best.1 == 3 || sign == 0.0 || u.abs() > TRIG_MAX_COS {
            return (best.0, best.1, None);
        }
        let (sa, ca) = vd.alpha_trig[best.1];
        let (sin_b, cos_b) = (ct * ca - st * sa, st * ca + ct * sa);
        let sin_g = ((1.0 - u) * (1.0 + u)).sqrt();
        let s = sin_b * u + sign * cos_b * sin_g;
        let c = cos_b * u - sign * sin_b * sin_g;
        (best.0, best.1, Some((s, c)))
    }

    /// Whether [`earliest_switch_with`] ranks the wheels by their exact
    /// switch times at this state (a crossing at a full turn or a near-tie).
    fn needs_exact(y: f64, st: f64, ct: f64, v: &Controls, vd: &Vertex) -> bool {
        let cy = y + st * vd.icx + ct * vd.icy;
        let mut ranks: Vec<f64> = (0..3)
            .filter_map(|i| crossing(cy, st, ct, v, vd, i))
            .map(|c| turn_rank(c.c, vd.tw.omega.signum() * c.s))
            .collect();
        ranks.sort_by(f64::total_cmp);
        ranks.iter().any(|r| *r < RANK_MARGIN || *r > 4.0 - RANK_MARGIN)
            || ranks.windows(2).any(|w| w[1] - w[0] <= RANK_MARGIN)
    }

    /// The earliest switch ranked by pseudo-angle is the exhaustive one
    /// (every wheel's switch time compared) bit for bit, trigonometry
    /// included: on seeded random states, and along seeded extremals, some
    /// started exactly on a switch, where the wheels' crossings meet at a
    /// full turn and near-ties are common (the exhaustive fallback must
    /// have been taken there, or this test proves nothing about it).
    #[test]
    fn ranked_switch_is_the_exhaustive_one() {
        let key = |r: (f64, usize, Option<(f64, f64)>)| {
            (r.0.to_bits(), r.1, r.2.map(|(s, c)| (s.to_bits(), c.to_bits())))
        };
        let mut rng = 0x5EED_2727;
        let (mut compared, mut at_full_turn, mut on_path) = (0, 0, 0);
        for k in 0..100_000 {
            let m = (unit(&mut rng) * 8.0) as usize % 8;
            let v: Controls = [0, 1, 2].map(|i| if m >> i & 1 == 1 { 1.0 } else { -1.0 });
            let th = 40.0 * (2.0 * unit(&mut rng) - 1.0);
            let (st, ct) = th.sin_cos();
            let y = if k % 4 == 0 {
                // On wheel (k/4 mod 3)'s switch.
                2.0 * (th + WHEEL_ANGLES[k / 4 % 3]).sin()
            } else {
                4.0 * (2.0 * unit(&mut rng) - 1.0)
            };
            let vd = vertex(&v);
            let got = earliest_switch_with::<true>(y, th, st, ct, &v, vd);
            assert_eq!(key(got), key(exhaustive_switch(y, th, st, ct, &v, vd)), "y {y}, θ {th}");
            compared += 1;
            at_full_turn += usize::from(needs_exact(y, st, ct, &v, vd));
        }
        for _ in 0..20_000 {
            let th0 = TAU * unit(&mut rng);
            let wheel = (unit(&mut rng) * 4.0) as usize;
            // A quarter start on no switch, the rest on one.
            let y0 = if wheel < 3 {
                2.0 * (th0 + WHEEL_ANGLES[wheel]).sin()
            } else {
                4.0 * unit(&mut rng) - 2.0
            };
            let (mut st, mut ct) = th0.sin_cos();
            let (mut y, mut th) = (y0, th0);
            let mut v = extremal_controls(y0, th0);
            for _ in 0..MAX_PIECES {
                let vd = vertex(&v);
                let got = earliest_switch_with::<true>(y, th, st, ct, &v, vd);
                let want = exhaustive_switch(y, th, st, ct, &v, vd);
                assert_eq!(key(got), key(want), "y {y}, θ {th}, v {v:?}");
                compared += 1;
                on_path += usize::from(needs_exact(y, st, ct, &v, vd));
                let (dt, who, trig) = got;
                if who == 3 {
                    break;
                }
                let (d, sw, cw) = match trig {
                    Some((sw, cw)) => (vd.tw.exp_with_trig(dt, sw, cw), sw, cw),
                    None => vd.tw.exp_trig(dt),
                };
                y += st * d.x + ct * d.y;
                th += d.theta;
                (st, ct) = (st * cw + ct * sw, ct * cw - st * sw);
                v[who] = -v[who];
            }
        }
        eprintln!("{compared} switches compared, {at_full_turn} + {on_path} ranked exactly");
        assert!(at_full_turn > 1000, "only {at_full_turn} random states ranked exactly");
    }

    /// [`rem_period`] is `rem_euclid` bit for bit, for both periods, on
    /// seeded random values of every size and sign, on values a few ulps
    /// from multiples of the period (where the quotient rounds across an
    /// integer), on zeros and beyond the fast path.
    #[test]
    fn rem_period_is_rem_euclid() {
        let mut rng = 0x5EED_FD0D;
        let mut checked = 0;
        for vd in vertices() {
            let p = vd.period;
            let mut xs = vec![0.0, -0.0, p, -p, 1e-300, -1e-300, f64::MIN_POSITIVE];
            xs.extend([1e7 * p, -3e9, f64::INFINITY, f64::NAN, REM_FAST_TURNS * p]);
            for _ in 0..200_000 {
                let mag = 10f64.powf(8.0 * unit(&mut rng) - 6.0);
                xs.push(if unit(&mut rng) < 0.5 { -mag } else { mag });
                let k = (400.0 * unit(&mut rng)) as i64 - 200;
                let near = k as f64 * p;
                let ulps = (unit(&mut rng) * 9.0) as i64 - 4;
                xs.push(f64::from_bits((near.to_bits() as i64 + ulps) as u64));
            }
            for a in xs {
                // The turns as switch_time gives them, rounded differently from a/p.
                let turns = a * vd.tw.omega * vd.turns_per_x;
                let (got, want) = (rem_period(a, turns, vd), a.rem_euclid(p));
                let same = got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan());
                assert!(same, "{a:e} mod {p}: {got:e}, rem_euclid {want:e}");
                checked += 1;
            }
        }
        assert!(checked > 3_000_000);
    }

    /// The start's controls from the heading's sine and cosine are
    /// [`extremal_controls`]' on seeded random lines, on lines through a
    /// wheel's switch and on the atlas' grid headings (where switching
    /// functions and their rates vanish exactly).
    #[test]
    fn start_controls_from_trig_are_extremal_controls() {
        let mut rng = 0x5EED_C0DE;
        let mut lines = Vec::new();
        for k in 0..200_000 {
            let th = 20.0 * (2.0 * unit(&mut rng) - 1.0);
            let y = match k % 3 {
                0 => 4.0 * unit(&mut rng) - 2.0,
                1 => 2.0 * (th + WHEEL_ANGLES[k % 3]).sin(),
                _ => 2.0 * (th + WHEEL_ANGLES[k % 3]).sin() + 1e-10 * (unit(&mut rng) - 0.5),
            };
            lines.push((th, y));
        }
        for i in 0..=12 {
            let th = std::f64::consts::FRAC_PI_6 * i as f64;
            lines.extend([(th, 0.0), (th, 1.0), (th, -1.0), (th, 2.0), (th, 3f64.sqrt())]);
        }
        for (th, y) in lines {
            let (st, ct) = th.sin_cos();
            assert_eq!(
                extremal_controls_trig(y, th, st, ct),
                extremal_controls(y, th),
                "{th}, {y}"
            );
        }
    }

    /// Integrate the line-frame state and check v = −sign φ at every piece's middle
    /// and λ0 constant at every switch.
    #[test]
    fn integrated_extremal_obeys_switching_law() {
        let mut buf = [Piece { controls: [0.0; 3], duration: 0.0 }; MAX_PIECES];
        for (th, y0) in [(0.3, 0.4), (1.9, -1.2), (-0.7, 1.7), (2.5, 0.05)] {
            let n = integrate(th, y0, 9.0, &mut buf);
            let l0 = lambda0(y0, th);
            let mut p = LinePose::new(0.0, y0, th);
            for pc in &buf[..n] {
                let tw = Twist::from_controls(&pc.controls);
                let mid = p.compose(&tw.exp(pc.duration / 2.0));
                let phi = switching_functions(mid.y, mid.theta);
                for i in 0..3 {
                    assert!(phi[i] * pc.controls[i] < 0.0, "wheel {i} law broken at ({th},{y0})");
                }
                p = p.compose(&tw.exp(pc.duration));
                assert!((lambda0(p.y, p.theta) - l0).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn exact_jacobian_matches_differences() {
        let mut worst: f64 = 0.0;
        for (th, y0) in [(0.3, 0.4), (1.9, -1.2), (-0.7, 1.7), (2.5, 0.05), (0.52, 1.0)] {
            for t in [0.01, 0.3, 1.7, 3.6, 6.0, 9.0] {
                let Some((g, jac)) = endpoint_and_jacobian(th, y0, t) else { continue };
                let e0 = endpoint(th, y0, t).unwrap();
                assert!(g.distance(&e0) < 1e-12, "({th},{y0},{t}): {:e}", g.distance(&e0));
                let h = 1e-6;
                for (col, (da, db, dc)) in
                    [(h, 0.0, 0.0), (0.0, h, 0.0), (0.0, 0.0, h)].into_iter().enumerate()
                {
                    let Some(ep) = endpoint(th + da, y0 + db, t + dc) else { continue };
                    let Some(em) = endpoint(th - da, y0 - db, t - dc) else { continue };
                    let want = [
                        (ep.x - em.x) / (2.0 * h),
                        (ep.y - em.y) / (2.0 * h),
                        crate::model::wrap_angle(ep.theta - em.theta) / (2.0 * h),
                    ];
                    for row in 0..3 {
                        let err = (jac[row][col] - want[row]).abs() / (1.0 + want[row].abs());
                        worst = worst.max(err);
                        assert!(err < 1e-4, "({th},{y0},{t}) [{row}][{col}]: {jac:?} vs {want:?}");
                    }
                }
            }
        }
        eprintln!("exact Jacobian: worst relative gap to central differences {worst:e}");
    }

    #[test]
    fn goal_map_matches_line_frame() {
        // (goal_x, goal_y) = R(−θ0)·(X, y − y0), goal_θ = θ − θ0.
        let (th, y0, t) = (0.8, -0.3, 5.0);
        let g = endpoint(th, y0, t).unwrap();
        let mut buf = [Piece { controls: [0.0; 3], duration: 0.0 }; MAX_PIECES];
        let n = integrate(th, y0, t, &mut buf);
        let mut p = LinePose::new(0.0, y0, th);
        for pc in &buf[..n] {
            p = p.compose(&Twist::from_controls(&pc.controls).exp(pc.duration));
        }
        let (s, c) = (-th).sin_cos();
        let gx = c * p.x - s * (p.y - y0);
        let gy = s * p.x + c * (p.y - y0);
        assert!((gx - g.x).abs() < 1e-12 && (gy - g.y).abs() < 1e-12);
        assert!((crate::model::wrap_angle(p.theta - th - g.theta)).abs() < 1e-12);
    }
}
