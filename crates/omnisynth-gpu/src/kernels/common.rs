//! Per-node building blocks shared by the twins: the node's goal, the D3
//! canonicalisation, body twists and the extremal integrator, in `F`. WGSL
//! twin: `shaders/common.wgsl`, function for function.

use super::fmath::{asin, atan2, rem_euclid, sincos, wrap};
use super::layout::{Fams, GridParams, Rec};
use super::{
    BIG, F, INV_SQRT3, MAX_PIECES, PI, SALTATION_MIN, SIN_120, SWITCH_EPS, TWO_PI, ZERO_PHI,
};

/// A pose `(x, y, θ)` in `F` (WGSL `vec3<F>` in spirit; a struct here).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct P3 {
    /// x.
    pub x: F,
    /// y.
    pub y: F,
    /// θ.
    pub th: F,
}

/// The goal's size `max(|p|, |wrap θ|)`, which tolerances are relative to.
#[inline]
pub fn goal_size(g: P3) -> F {
    (g.x * g.x + g.y * g.y).sqrt().max(wrap(g.th).abs())
}

/// No candidate of any family.
#[inline]
pub fn no_fams() -> Fams {
    Fams::none()
}

/// A kernel record of these fields (no bound, no family seen yet).
#[inline]
pub fn rec_of(time: F, theta0: F, y0: F, label: u32) -> Rec {
    Rec::new(time, theta0, y0, BIG, label)
}

/// The best candidate of each family (1 roll, 2 shuffle, 3 tangent) with
/// the candidate `cand` noted.
#[inline]
pub fn note_family(fams: Fams, cand: Rec) -> Fams {
    let mut out = fams;
    let f = cand.label & 0xFF;
    if (1..=3).contains(&f) && cand.time < out.t[f as usize - 1] {
        let k = f as usize - 1;
        out.t[k] = cand.time;
        out.th[k] = cand.theta0;
        out.y[k] = cand.y0;
        out.label[k] = cand.label;
    }
    out
}

/// `cos a_i` of wheel `i`'s angle, `a = (0, 2π/3, 4π/3)`.
#[inline]
pub fn wheel_cos(i: usize) -> F {
    if i == 0 {
        1.0
    } else {
        -0.5
    }
}

/// `sin a_i` of wheel `i`'s angle.
#[inline]
pub fn wheel_sin(i: usize) -> F {
    if i == 1 {
        SIN_120
    } else if i == 2 {
        -SIN_120
    } else {
        0.0
    }
}

/// `(i, j, k)` of the dispatch's local node `l` (see [`GridParams`]).
#[inline]
pub fn node_ijk(p: &GridParams, l: u32) -> (u32, u32, u32) {
    let r = p.rem_base + l;
    let k = p.k_base + r / p.slice_len;
    let s = r % p.slice_len;
    (s % p.nx, s / p.nx, k)
}

/// The goal of the dispatch's local node `l`: `(i·h, (j − 1)·h, −π + k·dθ)`.
#[inline]
pub fn node_goal(p: &GridParams, l: u32) -> P3 {
    let (i, j, k) = node_ijk(p, l);
    P3 { x: i as F * p.h, y: (j as F - 1.0) * p.h, th: -PI + k as F * p.dtheta }
}

/// A goal folded into the canonical wedge, with the D3 element used.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Canon {
    /// The canonical goal.
    pub c: P3,
    /// 120° rotations applied (0..3).
    pub rot: u32,
    /// Mirrored after rotating.
    pub reflect: bool,
}

/// Rotate a position by `rot · 120°`.
#[inline]
pub fn rot120(x: F, y: F, rot: u32) -> (F, F) {
    if rot == 1 {
        (-0.5 * x - SIN_120 * y, SIN_120 * x - 0.5 * y)
    } else if rot == 2 {
        (-0.5 * x + SIN_120 * y, -SIN_120 * x - 0.5 * y)
    } else {
        (x, y)
    }
}

/// [`omnisynth::internal::symmetry::Sym::canonicalize`] in F.
pub fn canonicalize(g: P3) -> Canon {
    let ang = atan2(g.y, g.x);
    let q = ((-ang + PI / 3.0) / (2.0 * PI / 3.0)).floor();
    let rot = (((q as i32) % 3 + 3) % 3) as u32;
    let (x, y) = rot120(g.x, g.y, rot);
    let mut c = P3 { x, y, th: g.th };
    let mut reflect = false;
    if c.y < 0.0 || (c.y == 0.0 && c.th < 0.0) {
        reflect = true;
        c = P3 { x: c.x, y: -c.y, th: -c.th };
    }
    Canon { c, rot, reflect }
}

/// Group inverse `q⁻¹ = (−R(−θ)·p, −θ)`, heading wrapped.
pub fn inverse(g: P3) -> P3 {
    let (s, c) = sincos(g.th);
    P3 { x: -(c * g.x + s * g.y), y: -(-s * g.x + c * g.y), th: wrap(-g.th) }
}

/// Map a canonical-frame switching line back to the frame of the goal that
/// was canonicalised with `(rot, reflect)`: the inverse element's
/// [`omnisynth::internal::symmetry::Sym::apply_line`].
pub fn unfold_line(rot: u32, reflect: bool, theta0: F, y0: F) -> (F, F) {
    // (refl ∘ rot^k)⁻¹ = refl ∘ rot^k when reflecting, rot^{-k} otherwise.
    let inv_rot = if reflect { rot } else { (3 - rot) % 3 };
    let t = theta0 - (2.0 * PI / 3.0) * inv_rot as F;
    if reflect {
        (-t, -y0)
    } else {
        (t, y0)
    }
}

/// [`omnisynth::internal::symmetry::Sym::apply_line`] of the element `(rot, reflect)`.
pub fn apply_line(rot: u32, reflect: bool, theta0: F, y0: F) -> (F, F) {
    let t = theta0 - (2.0 * PI / 3.0) * rot as F;
    if reflect {
        (-t, -y0)
    } else {
        (t, y0)
    }
}

/// Body twist `(ux, uy, ω)` of wheel speeds `v`.
#[inline]
pub fn twist(v: [F; 3]) -> [F; 3] {
    [
        -(v[1] - v[2]) * INV_SQRT3,
        (2.0 / 3.0) * (v[0] - 0.5 * v[1] - 0.5 * v[2]),
        (v[0] + v[1] + v[2]) * (1.0 / 3.0),
    ]
}

/// The SE(2) exponential of a twist for time `t`: `(x, y, θ, sin θ, 1 − cos θ)`
/// (`1 − cos` as `2 sin²(θ/2)`, no cancellation).
#[inline]
pub fn twist_exp(tw: [F; 3], t: F) -> [F; 5] {
    let a = tw[2] * t;
    let (sh, ch) = sincos(0.5 * a);
    let sa = 2.0 * sh * ch;
    let omc = 2.0 * sh * sh;
    if tw[2].abs() < 1e-6 {
        return [tw[0] * t, tw[1] * t, a, sa, omc];
    }
    let so = sa / tw[2];
    let co = omc / tw[2];
    [so * tw[0] - co * tw[1], co * tw[0] + so * tw[1], a, sa, omc]
}

/// Switching functions `φ_i = y − 2 sin(θ + a_i)` from `sin θ`, `cos θ`.
#[inline]
pub fn switching(y: F, st: F, ct: F) -> [F; 3] {
    let mut out = [0.0; 3];
    for i in 0..3 {
        out[i] = y - 2.0 * (st * wheel_cos(i) + ct * wheel_sin(i));
    }
    out
}

/// `λ0 = Σ |φ_i|` at a switching line `(θ0, y0)`.
pub fn lambda0(theta0: F, y0: F) -> F {
    let (s, c) = sincos(theta0);
    let f = switching(y0, s, c);
    f[0].abs() + f[1].abs() + f[2].abs()
}

/// [`omnisynth::internal::solver::extremal::extremal_controls`]: `v_i = −sign φ_i`, a (nearly) zero
/// `φ_i` taking the sign its rate gives.
pub fn extremal_controls(y: F, st: F, ct: F) -> [F; 3] {
    let phi = switching(y, st, ct);
    let mut v = [0.0; 3];
    for i in 0..3 {
        v[i] = if phi[i] > 0.0 { -1.0 } else { 1.0 };
    }
    for i in 0..3 {
        if phi[i].abs() < ZERO_PHI {
            let ci = ct * wheel_cos(i) - st * wheel_sin(i);
            let mut r = 0.0;
            for j in 0..3 {
                if j != i {
                    r += (ct * wheel_cos(j) - st * wheel_sin(j) - ci) * v[j];
                }
            }
            v[i] = if r > 0.0 { -1.0 } else { 1.0 };
        }
    }
    v
}

/// The switch-time root of [`omnisynth::internal::solver::extremal::integrate`] in F: time until wheel `i`'s switching
/// function next crosses zero in the direction that flips `v_i`, from line
/// offset `y` and heading `θ` (as `sin θ`, `cos θ`); [`BIG`] when never.
pub fn next_switch(y: F, st: F, ct: F, v: [F; 3], tw: [F; 3], i: usize) -> F {
    let bx = -2.0 * wheel_cos(i);
    let by = -2.0 * wheel_sin(i);
    let want = v[i];
    if tw[2].abs() < 1e-6 {
        let rate = st * tw[0] + ct * tw[1];
        if rate * want <= 0.0 {
            return BIG;
        }
        let sy = y + st * bx + ct * by;
        return (-sy / rate).max(0.0);
    }
    // Instantaneous centre (body), the switching point relative to it (line frame).
    let icx = -tw[1] / tw[2];
    let icy = tw[0] / tw[2];
    let ex = bx - icx;
    let ey = by - icy;
    let dx = ct * ex - st * ey;
    let dy = st * ex + ct * ey;
    let cy = y + st * icx + ct * icy;
    let rho = (ex * ex + ey * ey).sqrt();
    if rho < 1e-6 || cy.abs() >= rho {
        return BIG;
    }
    let alpha = atan2(dy, dx);
    let s = asin(-cy / rho);
    // The root with cos ψ of the sign that makes ω·cos ψ·v_i > 0.
    let psi = if tw[2] * want > 0.0 { s } else { PI - s };
    let period = TWO_PI / tw[2].abs();
    let mut dt = rem_euclid((psi - alpha) / tw[2], period);
    if dt > period - SWITCH_EPS {
        dt = 0.0;
    }
    dt
}

/// The first switch of any wheel from line offset `y` and heading (as
/// `sin θ`, `cos θ`) under controls `v` (twist `tw`): its time and wheel,
/// or ([`BIG`], 3).
#[inline]
pub fn earliest_switch(y: F, st: F, ct: F, v: [F; 3], tw: [F; 3]) -> (F, usize) {
    let mut best = (BIG, 3);
    for i in 0..3 {
        let d = next_switch(y, st, ct, v, tw, i);
        if d < best.0 {
            best = (d, i);
        }
    }
    best
}

/// The end of the extremal `(θ0, y0)` after `t` from the identity, as a goal
/// (relative pose), integrated piece by piece in closed form
/// ([`omnisynth::internal::solver::extremal::integrate`] then the goal map of docs/MATH.md §4), with its
/// derivatives: `rate = ∂g/∂T` (the end velocity) and `jac = ∂g/∂(θ0, y0)`,
/// propagated through every piece (the SE(2) flow's Jacobian) and every
/// switch (the saltation matrix of the switching surface `φ_i = 0`).
/// `ok` is false when the extremal needs more than [`MAX_PIECES`] pieces.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct End {
    /// The goal reached.
    pub g: P3,
    /// `∂g/∂T`.
    pub rate: P3,
    /// `∂g/∂θ0`.
    pub d_theta0: P3,
    /// `∂g/∂y0`.
    pub d_y0: P3,
    /// Reached within the piece cap.
    pub ok: bool,
}

/// Line-frame velocity `(Ẋ, ẏ, θ̇)` of the twist of controls `v` at heading θ.
#[inline]
pub fn line_velocity(v: [F; 3], st: F, ct: F) -> [F; 3] {
    let tw = twist(v);
    [ct * tw[0] - st * tw[1], st * tw[0] + ct * tw[1], tw[2]]
}

/// See [`End`].
pub fn extremal_end(theta0: F, y0: F, t_total: F) -> End {
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN durations fail too, as in WGSL
    if !(t_total >= 0.0) {
        return End::default();
    }
    let mut px: F = 0.0;
    let mut py = y0;
    let mut pth = wrap(theta0);
    let (s0, c0) = sincos(pth);
    let mut v = extremal_controls(y0, s0, c0);
    // Sensitivities of the line-frame state (X, y, θ) to (θ0, y0).
    let mut sx: [F; 2] = [0.0, 0.0];
    let mut sy: [F; 2] = [0.0, 1.0];
    let mut sth: [F; 2] = [1.0, 0.0];
    let (mut st, mut ct) = (s0, c0);
    let mut t: F = 0.0;
    let mut n = 0u32;
    let mut done = false;
    while !done && n < MAX_PIECES {
        let tw = twist(v);
        let (dt, who) = earliest_switch(py, st, ct, v, tw);
        let rest = t_total - t;
        let mut step = dt;
        if dt >= rest {
            step = rest;
            done = true;
        }
        let d = twist_exp(tw, step);
        let dx = ct * d[0] - st * d[1];
        let dy = st * d[0] + ct * d[1];
        px += dx;
        py += dy;
        pth = wrap(pth + d[2]);
        for c in 0..2 {
            sx[c] -= dy * sth[c];
            sy[c] += dx * sth[c];
        }
        t += step;
        n += 1;
        let sc = sincos(pth);
        st = sc.0;
        ct = sc.1;
        if !done && who < 3 {
            let fm = line_velocity(v, st, ct);
            v[who] = -v[who];
            let fp = line_velocity(v, st, ct);
            // ∇φ = (0, 1, −2 cos(θ + a_i)); saltation S += (f⁺ − f⁻)(∇φ·S)/(∇φ·f⁻).
            let gth = -2.0 * (ct * wheel_cos(who) - st * wheel_sin(who));
            let den = fm[1] + gth * fm[2];
            if den.abs() > SALTATION_MIN {
                for c in 0..2 {
                    let k = (sy[c] + gth * sth[c]) / den;
                    sx[c] += (fp[0] - fm[0]) * k;
                    sy[c] += (fp[1] - fm[1]) * k;
                    sth[c] += (fp[2] - fm[2]) * k;
                }
            }
        }
    }
    let yy = py - y0;
    let g = P3 { x: c0 * px + s0 * yy, y: -s0 * px + c0 * yy, th: wrap(pth - wrap(theta0)) };
    let tw = twist(v);
    let (sg, cg) = sincos(g.th);
    let rate = P3 { x: cg * tw[0] - sg * tw[1], y: sg * tw[0] + cg * tw[1], th: tw[2] };
    let d_theta0 = P3 {
        x: c0 * sx[0] + s0 * sy[0] + g.y,
        y: -s0 * sx[0] + c0 * sy[0] - g.x,
        th: sth[0] - 1.0,
    };
    let d_y0 =
        P3 { x: c0 * sx[1] + s0 * (sy[1] - 1.0), y: -s0 * sx[1] + c0 * (sy[1] - 1.0), th: sth[1] };
    End { g, rate, d_theta0, d_y0, ok: done }
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth::internal::model::Pose;
    use omnisynth::internal::symmetry::Sym;

    #[test]
    fn extremal_end_matches_f64() {
        let mut worst = 0.0f64;
        for (th, y0) in
            [(0.3, 0.4), (1.9, -1.2), (-0.7, 1.7), (2.5, 0.05), (0.52, 1.0), (4.0, -1.9)]
        {
            for t in [0.01, 0.5, 1.7, 4.0, 9.0, 12.0] {
                let Some(want) = omnisynth::internal::solver::extremal::endpoint(th, y0, t) else {
                    continue;
                };
                let e = extremal_end(th as F, y0 as F, t as F);
                assert!(e.ok);
                let d = (e.g.x as f64 - want.x)
                    .abs()
                    .max((e.g.y as f64 - want.y).abs())
                    .max(omnisynth::internal::model::wrap_angle(e.g.th as f64 - want.theta).abs());
                worst = worst.max(d);
                assert!(d < 2e-4, "({th},{y0},{t}): {e:?} vs {want:?}");
            }
        }
        eprintln!("extremal_end worst {worst:e}");
    }

    #[test]
    fn derivatives_match_f64_differences() {
        let mut worst = 0.0f64;
        for (th, y0) in [
            (0.3, 0.4),
            (1.9, -1.2),
            (-0.7, 1.7),
            (2.5, 0.05),
            (0.52, 1.0),
            (-3.9560797, 0.5512747),
        ] {
            for t in [0.3, 1.7, 3.6, 6.0, 9.0] {
                let e = extremal_end(th as F, y0 as F, t as F);
                let f = |a: f64, b: f64, c: f64| {
                    omnisynth::internal::solver::extremal::endpoint(a, b, c).unwrap()
                };
                let h = 1e-6;
                if omnisynth::internal::solver::extremal::endpoint(th, y0, t).is_none() {
                    continue;
                }
                let e0 = f(th, y0, t);
                for (k, (da, db, dc)) in
                    [(h, 0.0, 0.0), (0.0, h, 0.0), (0.0, 0.0, h)].into_iter().enumerate()
                {
                    let e1 = f(th + da, y0 + db, t + dc);
                    let want = [
                        (e1.x - e0.x) / h,
                        (e1.y - e0.y) / h,
                        omnisynth::internal::model::wrap_angle(e1.theta - e0.theta) / h,
                    ];
                    let got = [e.d_theta0, e.d_y0, e.rate][k];
                    let got = [got.x as f64, got.y as f64, got.th as f64];
                    for r in 0..3 {
                        let err = (got[r] - want[r]).abs() / (1.0 + want[r].abs());
                        worst = worst.max(err);
                        assert!(
                            err < 2e-3,
                            "({th},{y0},{t}) column {k} row {r}: {} vs {}",
                            got[r],
                            want[r]
                        );
                    }
                }
            }
        }
        eprintln!("derivatives worst relative error {worst:e}");
    }

    #[test]
    fn canonicalize_matches_f64() {
        for i in 0..720 {
            let a = (i as f64 * 0.5 + 0.25).to_radians();
            for th in [-3.0, -0.4, 0.0, 1.2] {
                let g = Pose::new(2.5 * a.cos(), 2.5 * a.sin(), th);
                let (s, c) = Sym::canonicalize(&g);
                let k = canonicalize(P3 { x: g.x as F, y: g.y as F, th: g.theta as F });
                assert_eq!((k.rot as u8, k.reflect), (s.rot, s.reflect), "{i}");
                assert!((k.c.x as f64 - c.x).abs() < 1e-5 && (k.c.y as f64 - c.y).abs() < 1e-5);
                assert!((k.c.th as f64 - c.theta).abs() < 1e-6);
                // unfold_line is the inverse element's apply_line
                let inv = s.inverse();
                let (t0, y0) = inv.apply_line(0.7, -0.3);
                let (u0, v0) = unfold_line(k.rot, k.reflect, 0.7, -0.3);
                assert!((t0 - u0 as f64).abs() < 1e-5 && (y0 - v0 as f64).abs() < 1e-6);
            }
        }
    }
}
