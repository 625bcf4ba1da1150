//! Twin of the `refine_node` kernel: the roll/shuffle search of
//! [`omnisynth::internal::solver::newton`] in `F`, seeded from the atlas
//! ([`omnisynth::internal::solver::atlas`]) and the tangent roots for the
//! canonical goal and for its time reversal, improving the tangent kernel's
//! record; the words stage ([`super::words`]) takes it from there.
//!
//! WGSL twin: `shaders/refine.wgsl` (`refine_eval` there is [`refine_node`]
//! here, the entry point `refine_node` is in `shaders/entry.wgsl`).

use super::common::{
    apply_line, canonicalize, extremal_end, goal_size, inverse, lambda0, node_goal, note_family,
    rec_of, unfold_line, Canon, P3,
};
use super::fmath::{sincos, wrap};
use super::layout::{AtlasView, GpuSeed, GridParams, Rec};
use super::tangent::TangentOut;
use super::{
    ACCEPT, ACCEPT_REL, BIG, BIN, DET_MAX, DET_MIN, F, GIVE_UP_FACTOR, GIVE_UP_ITER,
    LAMBDA_TANGENT, LM_TRIES, MAX_SEEDS, NEWTON_ITERS, PI, POLISH, POLISH_REL, REVERSE_MARGIN,
    SEED_SLACK, STEP_MAX, STEP_PER_SIZE, TAN_SEEDS, TIE_REL, WORDS_OVERFLOW, Y0_CLAMP,
};

/// The atlas bin level of a goal of size `r`: 0 for `r ≥ 1`, else
/// `⌊−log₂ r⌋ + 1` clamped to 1..=30, from the float's bits (exact).
pub fn bin_level(r: F) -> u32 {
    if r >= 1.0 {
        return 0;
    }
    let bits = (r as f32).to_bits();
    let e = ((bits >> 23) & 0xff) as i32 - 127;
    let mant = bits & 0x7f_ffff;
    let f = if mant == 0 { -e } else { -e - 1 };
    (f + 1).clamp(1, 30) as u32
}

/// One 16-bit key field: `⌊v / s⌋` clamped to ±30000, offset by 32768.
#[inline]
pub fn key_field(v: F, s: F) -> u32 {
    ((v / s).floor().clamp(-30000.0, 30000.0) as i32 + 32768) as u32
}

/// [`omnisynth::internal::solver::atlas::bin_key`] of a canonical goal, as `[lo, hi]` words.
pub fn bin_key(c: P3) -> [u32; 2] {
    let r = (c.x * c.x + c.y * c.y).sqrt().max(c.th.abs());
    let level = bin_level(r);
    let s = BIN / (1u32 << level) as F;
    let hi = (level << 16) | key_field(c.x, s);
    let lo = (key_field(c.y, s) << 16) | key_field(c.th, s);
    [lo, hi]
}

/// Face neighbour `n` (0..6: x+1, x−1, y+1, y−1, θ+1, θ−1) of a key, as
/// [`omnisynth::internal::solver::atlas::neighbour_keys`].
pub fn neighbour_key(key: [u32; 2], n: u32) -> [u32; 2] {
    let d: u32 = if n & 1 == 0 { 1 } else { 0xFFFF };
    let [lo, hi] = key;
    if n < 2 {
        let f = (hi.wrapping_add(d)) & 0xFFFF;
        [lo, (hi & 0xFFFF_0000) | f]
    } else if n < 4 {
        let f = ((lo >> 16).wrapping_add(d)) & 0xFFFF;
        [(lo & 0xFFFF) | (f << 16), hi]
    } else {
        let f = (lo.wrapping_add(d)) & 0xFFFF;
        [(lo & 0xFFFF_0000) | f, hi]
    }
}

/// `a < b` for keys compared as 64-bit numbers.
#[inline]
pub fn key_less(a: [u32; 2], b: [u32; 2]) -> bool {
    a[1] < b[1] || (a[1] == b[1] && a[0] < b[0])
}

/// The seeds `start..end` of the bin with `key` (empty when absent): binary search.
pub fn find_bin(atlas: &AtlasView<'_>, key: [u32; 2]) -> (u32, u32) {
    let mut lo = 0u32;
    let mut hi = atlas.keys.len() as u32;
    while lo < hi {
        let mid = (lo + hi) / 2;
        if key_less(atlas.keys[mid as usize], key) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    if lo < atlas.keys.len() as u32 && atlas.keys[lo as usize] == key {
        (atlas.starts[lo as usize], atlas.starts[lo as usize + 1])
    } else {
        (0, 0)
    }
}

/// The [`MAX_SEEDS`] shortest seeds of a goal, sorted by duration.
#[derive(Clone, Copy, Debug)]
pub struct SeedList {
    /// `(θ0, y0, t)`.
    pub s: [[F; 3]; MAX_SEEDS as usize],
    /// How many.
    pub n: u32,
}

/// Insert a seed, keeping the list sorted by duration and at most [`MAX_SEEDS`] long.
pub fn seed_insert(list: &mut SeedList, s: [F; 3]) {
    let cap = MAX_SEEDS as usize;
    if list.n as usize == cap && s[2] >= list.s[cap - 1][2] {
        return;
    }
    let mut k = (list.n as usize).min(cap - 1);
    if (list.n as usize) < cap {
        list.n += 1;
    }
    while k > 0 && list.s[k - 1][2] > s[2] {
        list.s[k] = list.s[k - 1];
        k -= 1;
    }
    list.s[k] = s;
}

/// Seeds of a canonical goal: its bin and its six face neighbours.
pub fn collect_seeds(atlas: &AtlasView<'_>, c: P3) -> SeedList {
    let mut list = SeedList { s: [[0.0; 3]; MAX_SEEDS as usize], n: 0 };
    let key = bin_key(c);
    for n in 0..7u32 {
        let k = if n == 0 { key } else { neighbour_key(key, n - 1) };
        let (a, b) = find_bin(atlas, k);
        for i in a..b {
            let sd: GpuSeed = atlas.seeds[i as usize];
            seed_insert(&mut list, [sd.theta0 as F, sd.y0 as F, sd.t as F]);
        }
    }
    list
}

/// Residual of the extremal `z = (θ0, y0, T)` at goal `g`, its Jacobian
/// (`jac[row][col]`, columns θ0, y0, T), and whether it could be integrated.
#[inline]
pub fn residual(z: [F; 3], g: P3) -> ([F; 3], [[F; 3]; 3], bool) {
    let e = extremal_end(z[0], z[1], z[2]);
    let jac = [
        [e.d_theta0.x, e.d_y0.x, e.rate.x],
        [e.d_theta0.y, e.d_y0.y, e.rate.y],
        [e.d_theta0.th, e.d_y0.th, e.rate.th],
    ];
    ([e.g.x - g.x, e.g.y - g.y, wrap(e.g.th - g.th)], jac, e.ok)
}

#[inline]
fn norm3(r: [F; 3]) -> F {
    (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
}

#[inline]
fn det3(a: [[F; 3]; 3]) -> F {
    a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
}

/// `a x = b` by Cramer's rule; `false` when (nearly) singular.
pub fn solve3(a: [[F; 3]; 3], b: [F; 3]) -> ([F; 3], bool) {
    let det = det3(a);
    if !(det.abs() >= DET_MIN && det.abs() <= DET_MAX) {
        return ([0.0; 3], false);
    }
    let mut x = [0.0; 3];
    for c in 0..3 {
        let mut m = a;
        for r in 0..3 {
            m[r][c] = b[r];
        }
        x[c] = det3(m) / det;
    }
    (x, true)
}

/// A refined seed.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Sol {
    /// Switching-line angle.
    pub theta0: F,
    /// Switching-line offset.
    pub y0: F,
    /// Duration.
    pub t: F,
    /// Converged (final residual below the acceptance).
    pub ok: bool,
    /// Converged and faster than the best time by the margin
    /// ([`try_seed`]).
    pub win: bool,
}

/// [`omnisynth::internal::solver::newton::refine`] in `F`: damped Newton from `seed` towards goal
/// `g`, giving up when the duration would exceed `t_cap`; stops below
/// `max(POLISH_REL·size, POLISH)`, converged below `max(ACCEPT_REL·size, ACCEPT)`.
pub fn refine_seed(seed: [F; 3], g: P3, t_cap: F) -> Sol {
    let fail = Sol::default();
    let size = goal_size(g);
    let tol = (POLISH_REL * size).max(POLISH);
    let accept = (ACCEPT_REL * size).max(ACCEPT);
    let step_max = STEP_MAX.min(STEP_PER_SIZE * size.max(seed[2].abs()));
    let mut z = seed;
    let (mut r, mut jac, ok) = residual(z, g);
    if !ok {
        return fail;
    }
    let mut rn = norm3(r);
    let r0 = rn;
    let mut mu: F = 1.0e-3;
    for it in 0..NEWTON_ITERS {
        if rn < tol {
            break;
        }
        // A seed that has not gained a factor 4 after a few steps is in
        // another basin or a degenerate region: give up early.
        if it == GIVE_UP_ITER && rn > 0.25 * r0 && rn > GIVE_UP_FACTOR * accept.max(tol) {
            return fail;
        }
        let mut jtj: [[F; 3]; 3] = [[0.0; 3]; 3];
        let mut jtr: [F; 3] = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                jtj[i][j] = jac[0][i] * jac[0][j] + jac[1][i] * jac[1][j] + jac[2][i] * jac[2][j];
            }
            jtr[i] = jac[0][i] * r[0] + jac[1][i] * r[1] + jac[2][i] * r[2];
        }
        let mut improved = false;
        for _ in 0..LM_TRIES {
            let mut a = jtj;
            for i in 0..3 {
                a[i][i] += mu * (jtj[i][i] + 1.0e-9);
            }
            let (d, okd) = solve3(a, [-jtr[0], -jtr[1], -jtr[2]]);
            if !okd {
                mu *= 10.0;
                continue;
            }
            let scale = (step_max / norm3(d)).min(1.0);
            let zn = [
                z[0] + d[0] * scale,
                (z[1] + d[1] * scale).clamp(-Y0_CLAMP, Y0_CLAMP),
                (z[2] + d[2] * scale).max(0.0),
            ];
            if zn[2] > t_cap {
                return fail;
            }
            let (rv, jv, okn) = residual(zn, g);
            if okn {
                let nn = norm3(rv);
                if nn < rn {
                    z = zn;
                    r = rv;
                    jac = jv;
                    rn = nn;
                    mu = (mu * 0.3).max(1.0e-12);
                    improved = true;
                    break;
                }
            }
            mu *= 8.0;
        }
        if !improved {
            break;
        }
    }
    Sol { theta0: z[0], y0: z[1], t: z[2], ok: rn < accept, win: false }
}

/// Family label of a generic extremal: roll (1) above the tangent level of
/// `λ0`, shuffle (2) below.
#[inline]
pub fn generic_family(theta0: F, y0: F) -> u32 {
    if lambda0(theta0, y0) > LAMBDA_TANGENT {
        1
    } else {
        2
    }
}

/// Refine one seed towards `target` unless it is longer than the best time
/// so far plus [`SEED_SLACK`]: the solution (`ok` when converged), with
/// `win` when it is faster than `best` by more than `margin` (and `best`
/// lowered).
pub fn try_seed(sd: [F; 3], target: P3, best: &mut F, margin: F) -> Sol {
    let bound = *best;
    if sd[2] > bound + SEED_SLACK {
        return Sol::default();
    }
    let mut sol = refine_seed(sd, target, bound + SEED_SLACK);
    if sol.ok && sol.t < bound - margin {
        *best = sol.t;
        sol.win = true;
    }
    sol
}

/// The record of a generic solution of the canonical goal, line mapped back
/// to the node's frame through `cn`.
pub fn generic_record(sol: Sol, cn: Canon) -> Rec {
    let (th, y) = unfold_line(cn.rot, cn.reflect, sol.theta0, sol.y0);
    rec_of(sol.t, th, y, generic_family(sol.theta0, sol.y0))
}

/// The record of a generic solution of the time-reversed goal `cr` (the
/// canonical form of `ci = c⁻¹`, or `ci` itself with the identity element):
/// the line of the extremal reaching `ci`, then of its reversal (reaching
/// `c`), mapped back to the node's frame.
pub fn reversed_record(sol: Sol, cr: Canon, ci: P3, cn: Canon) -> Rec {
    let (ta, ya) = unfold_line(cr.rot, cr.reflect, sol.theta0, sol.y0);
    let (s, co) = sincos(ta);
    let ey = ya + s * ci.x + co * ci.y;
    let tr = wrap(ta + ci.th + PI);
    let (th, y) = unfold_line(cn.rot, cn.reflect, tr, -ey);
    rec_of(sol.t, th, y, generic_family(sol.theta0, sol.y0) | (1 << 8))
}

/// The `refine_node` kernel's twin: improve the tangent kernel's output
/// `tout` of local node `l` with the roll/shuffle search, returning the
/// improved record (time [`super::BIG`] if nothing was found at all) with
/// the best time of the goal's own direction as its `bound`.
///
/// Order (each seed skipped when longer than the best time plus
/// [`SEED_SLACK`]): the goal's atlas seeds by duration, its negative-dwell
/// tangent roots, the time-reversed goal's atlas seeds, the same roots
/// reversed. A solution replaces the record only when faster by more than
/// the exact solver's tie window `TIE_REL·size` (its `consider`), a
/// reversed one by [`REVERSE_MARGIN`] more: the reversal of the direct
/// optimum is the same trajectory, and rounding should not pick between
/// the two.
pub fn refine_node(p: &GridParams, atlas: &AtlasView<'_>, l: u32, tout: &TangentOut) -> Rec {
    let tan = tout.rec;
    if tan.label & 0xFF == 0 {
        return tan;
    }
    let g = node_goal(p, l);
    let cn = canonicalize(g);
    let c = cn.c;
    if (c.x * c.x + c.y * c.y).sqrt() > p.generic_radius {
        return tan;
    }
    let mut best = tan.time;
    let mut rec = tan;
    let mut fams = tan.fams;
    let tie = TIE_REL * goal_size(c);
    // The goal itself.
    let list = collect_seeds(atlas, c);
    for k in 0..list.n as usize {
        let sol = try_seed(list.s[k], c, &mut best, tie);
        if sol.ok {
            let cand = generic_record(sol, cn);
            fams = note_family(fams, cand);
            if sol.win {
                rec = cand;
            }
        }
    }
    for k in 0..TAN_SEEDS as usize {
        let ts = tout.seeds[k];
        if ts.t < BIG {
            let sol = try_seed([ts.theta0, ts.y0, ts.t], c, &mut best, tie);
            if sol.ok {
                let cand = generic_record(sol, cn);
                fams = note_family(fams, cand);
                if sol.win {
                    rec = cand;
                }
            }
        }
    }
    let direct = best;
    // Its time reversal.
    let ci = inverse(c);
    let cr = canonicalize(ci);
    let list = collect_seeds(atlas, cr.c);
    for k in 0..list.n as usize {
        let sol = try_seed(list.s[k], cr.c, &mut best, REVERSE_MARGIN + tie);
        if sol.ok {
            let cand = reversed_record(sol, cr, ci, cn);
            fams = note_family(fams, cand);
            if sol.win {
                rec = cand;
            }
        }
    }
    // The goal's tangent roots reversed are the reversal's: their end line,
    // direction flipped, mapped into the reversal's canonical frame.
    for k in 0..TAN_SEEDS as usize {
        let ts = tout.seeds[k];
        if ts.t < BIG {
            let (th, y) = apply_line(cr.rot, cr.reflect, wrap(ts.end_theta + PI), -ts.end_y);
            let sol = try_seed([th, y, ts.t], cr.c, &mut best, REVERSE_MARGIN + tie);
            if sol.ok {
                let cand = reversed_record(sol, cr, ci, cn);
                fams = note_family(fams, cand);
                if sol.win {
                    rec = cand;
                }
            }
        }
    }
    rec.bound = direct;
    rec.fams = fams;
    rec.label |= tan.label & WORDS_OVERFLOW;
    rec
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth::internal::model::Pose;
    use omnisynth::internal::solver::atlas;

    #[test]
    fn keys_match_atlas() {
        for i in 0..2000 {
            let f = i as f64;
            let c = Pose::new(
                (f * 0.37).sin().abs() * 3.0 * (0.5f64).powi(i % 9),
                (f * 0.11).cos().abs() * 0.2,
                (f * 0.77).sin() * 3.0,
            );
            let (x, y, t) = (c.x as F, c.y as F, c.theta as F);
            let c = Pose::new(x as f64, y as f64, t as f64);
            let want = atlas::bin_key(&c);
            let k = bin_key(P3 { x, y, th: t });
            let got = (k[1] as u64) << 32 | k[0] as u64;
            // f32 vs f64 division may straddle a bin edge; the level must agree
            assert_eq!(got >> 48, want >> 48, "{c:?}");
            if got == want {
                let nb = atlas::neighbour_keys(&c);
                for n in 0..6 {
                    let kk = neighbour_key(k, n);
                    assert_eq!((kk[1] as u64) << 32 | kk[0] as u64, nb[n as usize]);
                }
            }
        }
        assert_eq!(bin_level(0.5), 2);
        assert_eq!(bin_level(0.75), 1);
        assert_eq!(bin_level(1.0), 0);
        assert_eq!(bin_level(0.0), 30);
    }

    #[test]
    fn seed_list_keeps_shortest() {
        let mut l = SeedList { s: [[0.0; 3]; MAX_SEEDS as usize], n: 0 };
        for i in 0..100u32 {
            let t = ((i * 37) % 101) as F;
            seed_insert(&mut l, [0.0, 0.0, t]);
        }
        assert_eq!(l.n, MAX_SEEDS);
        for k in 0..MAX_SEEDS as usize {
            assert_eq!(l.s[k][2], k as F);
        }
    }
}
