//! The generic (roll and shuffle) search: damped Newton (Levenberg–Marquardt)
//! on the extremal parameters `(θ0, y0, T)` so that the extremal from the
//! identity ends exactly at the goal. Seeds come from the [`crate::solver::atlas`]
//! and from tangent roots whose dwell came out negative.
//!
//! The map `(θ0, y0, T) → goal` is degenerate before the second switch (every
//! line through the first switching point gives the same trajectory); the
//! damping keeps the step finite there and the least-squares step still makes
//! progress along the directions that matter.

use crate::model::{wrap_angle, Pose, Segment};
use crate::solver::extremal::{integrate, lambda0, Piece, LAMBDA_TANGENT, MAX_PIECES};
use crate::solver::limits::PRECISION_FLOOR;
use crate::trajectory::{Family, SwitchingLine, Trajectory};

/// A converged generic extremal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution {
    /// Switching line of the start.
    pub theta0: f64,
    /// Offset of the start.
    pub y0: f64,
    /// Duration.
    pub t: f64,
}

/// Newton stops when the residual is below this fraction of the goal's size
/// ([`crate::model::goal_size`]).
pub const TOL: f64 = 1e-11;
/// A refinement is accepted when its residual is below this fraction of the
/// goal's size.
pub const ACCEPT_REL: f64 = 1e-10;
/// Absolute floor of the acceptance tolerance. Tiny goals accepted at this
/// floor are polished in duration space ([`crate::solver::words::polish`]) by the
/// solver, which never returns a trajectory that misses by more than
/// [`crate::ENDPOINT_REL`] of the goal's size.
pub const ACCEPT_FLOOR: f64 = 1e-13;
/// Largest Newton step (norm in `(θ0, y0, T)`), so a seed stays near its basin.
pub const STEP_MAX: f64 = 0.5;
/// The step is also at most this multiple of the goal's size (or of the
/// seed's duration, if longer): the extremals that reach a goal of size `s`
/// start within `O(s)` of where its seeds do.
pub const STEP_PER_SIZE: f64 = 8.0;
/// Bound of `|y0|` during the search (a little beyond the `|y0| ≤ 2` of
/// non-spin extremals, so rolls near `λ0 = 6` can converge from either side).
pub const Y0_CLAMP: f64 = 2.2;
/// Iteration after which a seed that has not gained [`GIVE_UP_GAIN`] is dropped.
pub const GIVE_UP_ITER: usize = 5;
/// Required residual reduction factor by [`GIVE_UP_ITER`].
pub const GIVE_UP_GAIN: f64 = 0.25;
/// Levenberg–Marquardt damping at the start, and its bounds and factors.
pub const LM_MU0: f64 = 1e-3;
/// Smallest damping.
pub const LM_MU_MIN: f64 = 1e-12;
/// Damping factor after an accepted step.
pub const LM_MU_DOWN: f64 = 0.3;
/// Damping factor after a rejected step.
pub const LM_MU_UP: f64 = 8.0;
/// Damped solves tried per Newton iteration.
pub const LM_TRIES: usize = 8;

/// The end `e`'s offset from goal `g`, heading wrapped.
#[inline]
fn residual(e: &Pose, g: &Pose) -> [f64; 3] {
    [e.x - g.x, e.y - g.y, wrap_angle(e.theta - g.theta)]
}

#[inline]
fn residual_and_jacobian(z: &[f64; 3], g: &Pose) -> Option<([f64; 3], [[f64; 3]; 3])> {
    let (e, jac) = crate::solver::extremal::endpoint_and_jacobian(z[0], z[1], z[2])?;
    Some((residual(&e, g), jac))
}

/// [`residual_and_jacobian`] at `z`, keeping the pieces where asked
/// ([`KeptPieces::eval`]).
#[inline]
fn evaluate(
    kept: &mut Option<&mut KeptPieces>,
    z: &[f64; 3],
    g: &Pose,
    trial: bool,
) -> Option<([f64; 3], [[f64; 3]; 3])> {
    match kept.as_deref_mut() {
        Some(k) => k.eval(z, g, trial),
        None => residual_and_jacobian(z, g),
    }
}

/// The pieces of a refinement's current iterate, kept so that its
/// trajectory needs no second integration ([`refine_close`]): two buffers,
/// the current iterate's and the trial step's.
pub(crate) struct KeptPieces {
    buf: [[Piece; MAX_PIECES]; 2],
    count: [usize; 2],
    current: usize,
}

impl KeptPieces {
    fn new() -> KeptPieces {
        let empty = Piece { controls: [0.0; 3], duration: 0.0 };
        KeptPieces { buf: [[empty; MAX_PIECES]; 2], count: [0; 2], current: 0 }
    }

    /// [`residual_and_jacobian`], the pieces into the current buffer
    /// (`trial` false) or the other one.
    fn eval(&mut self, z: &[f64; 3], g: &Pose, trial: bool) -> Option<([f64; 3], [[f64; 3]; 3])> {
        let slot = self.current ^ usize::from(trial);
        let (e, jac, n) = crate::solver::extremal::endpoint_jacobian_and_pieces(
            z[0],
            z[1],
            z[2],
            &mut self.buf[slot],
        )?;
        self.count[slot] = n;
        Some((residual(&e, g), jac))
    }

    /// The trial step was accepted: its pieces are the current iterate's.
    fn accept_trial(&mut self) {
        self.current ^= 1;
    }

    /// The current iterate's pieces.
    fn current(&self) -> &[Piece] {
        &self.buf[self.current][..self.count[self.current]]
    }
}

/// Endpoint of the extremal `(θ0, y0)` after `t`, without allocating.
#[must_use]
#[inline]
pub fn endpoint_fast(theta0: f64, y0: f64, t: f64) -> Option<Pose> {
    if !(t >= 0.0) {
        return None;
    }
    crate::solver::extremal::endpoint_of(theta0, y0, t)
}

fn norm(r: &[f64; 3]) -> f64 {
    (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
}

/// `a x = b` by Cramer's rule; `None` when singular or not finite.
#[must_use]
pub(crate) fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    if det.abs() < 1e-300 || !det.is_finite() {
        return None;
    }
    let mut x = [0.0; 3];
    for (c, xc) in x.iter_mut().enumerate() {
        let mut m = a;
        for r in 0..3 {
            m[r][c] = b[r];
        }
        *xc = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
            / det;
    }
    Some(x)
}

/// Refine a seed to an exact solution for goal `g` (relative pose from the
/// identity): damped Newton (Levenberg–Marquardt) with the exact Jacobian of
/// [`crate::solver::extremal::endpoint_and_jacobian`]. Tolerances are relative to the
/// goal's size ([`TOL`], [`ACCEPT_REL`], floored at [`PRECISION_FLOOR`]).
/// Gives up after `max_iter` iterations or when the duration would exceed
/// `t_cap`.
///
/// The solution's end is within [`ACCEPT_REL`] of the goal's size: goals so
/// small that the parametrisation cannot place them that well (below about
/// 1e-5) get `None` (the solver accepts rougher ends there and polishes them).
#[must_use]
pub fn refine(seed: (f64, f64, f64), g: &Pose, max_iter: usize, t_cap: f64) -> Option<Solution> {
    let accept = ACCEPT_REL * crate::model::goal_size(g);
    match refine_with(seed, g, max_iter, t_cap, accept, f64::INFINITY, LM_MU0, None) {
        Refined::Converged(s) => Some(s),
        Refined::Slower(_) | Refined::Failed => None,
    }
}

/// [`refine`] from a seed already close to the solution (interpolated
/// between table nodes of one basin), starting with damping `mu0` instead of
/// [`LM_MU0`] (the default damping shortens the first Newton steps by about
/// `LM_MU0`, which from such a seed costs one more evaluation), and
/// returning the solution's trajectory, built from the pieces of the last
/// evaluation (the same as [`Solution::trajectory`], without integrating
/// the extremal again).
#[must_use]
pub(crate) fn refine_close(
    seed: (f64, f64, f64),
    g: &Pose,
    max_iter: usize,
    mu0: f64,
) -> Option<Trajectory> {
    match refine_close_beating(seed, g, max_iter, mu0, f64::INFINITY) {
        Close::Converged(t) => Some(t),
        Close::Slower | Close::Failed => None,
    }
}

/// The outcome of [`refine_close_beating`].
#[derive(Clone, Debug)]
pub(crate) enum Close {
    /// Converged: the trajectory reaches the goal.
    Converged(Trajectory),
    /// Abandoned while converging to a solution no faster than the time it
    /// had to beat ([`SLOWER_CONTRACTION`]).
    Slower,
    /// Did not converge.
    Failed,
}

/// [`refine_close`] that gives up ([`Close::Slower`]) on a seed converging
/// to a solution no faster than `beat` ([`SLOWER_CONTRACTION`]), as the
/// solver's refinements do.
#[must_use]
pub(crate) fn refine_close_beating(
    seed: (f64, f64, f64),
    g: &Pose,
    max_iter: usize,
    mu0: f64,
    beat: f64,
) -> Close {
    let accept = ACCEPT_REL * crate::model::goal_size(g);
    let mut kept = KeptPieces::new();
    match refine_with(seed, g, max_iter, f64::INFINITY, accept, beat, mu0, Some(&mut kept)) {
        Refined::Converged(s) => Close::Converged(s.trajectory_of(kept.current())),
        Refined::Slower(_) => Close::Slower,
        Refined::Failed => Close::Failed,
    }
}

/// The outcome of [`refine_rough`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Refined {
    /// Converged: the end is within the acceptance tolerance of the goal.
    Converged(Solution),
    /// Abandoned while converging fast to a solution no faster than the
    /// time it had to beat (see [`SLOWER_CONTRACTION`]); the last iterate.
    Slower(Solution),
    /// Did not converge.
    Failed,
}

/// A refinement that must beat a time `b` is abandoned once an accepted
/// Newton step has cut the residual by at least this factor (quadratic
/// convergence) and its duration, less [`SLOWER_MARGIN_STEPS`] times that
/// step's length, is still above `b`: the remaining steps shrink at least
/// as fast, so the solution it is converging to cannot beat `b`. A third of
/// the near-start solver's Newton evaluations went to such seeds.
pub const SLOWER_CONTRACTION: f64 = 0.3;

/// Multiples of the last step's length that the duration may still move
/// (the geometric sum of the remaining steps, with a wide margin).
pub const SLOWER_MARGIN_STEPS: f64 = 4.0;

/// [`refine`] accepting ends within [`ACCEPT_FLOOR`] (absolute) of tiny
/// goals, for the solver to polish in duration space, and abandoning seeds
/// that converge to solutions no faster than `beat` ([`Refined::Slower`]).
#[must_use]
pub(crate) fn refine_rough(
    seed: (f64, f64, f64),
    g: &Pose,
    max_iter: usize,
    t_cap: f64,
    beat: f64,
) -> Refined {
    let accept = (ACCEPT_REL * crate::model::goal_size(g)).max(ACCEPT_FLOOR);
    refine_with(seed, g, max_iter, t_cap, accept, beat, LM_MU0, None)
}

#[allow(clippy::too_many_arguments)]
fn refine_with(
    seed: (f64, f64, f64),
    g: &Pose,
    max_iter: usize,
    t_cap: f64,
    accept: f64,
    beat: f64,
    mu0: f64,
    mut kept: Option<&mut KeptPieces>,
) -> Refined {
    let size = crate::model::goal_size(g);
    let tol = (TOL * size).max(PRECISION_FLOOR);
    let step_max = STEP_MAX.min(STEP_PER_SIZE * size.max(seed.2.abs()));
    let mut z = [seed.0, seed.1, seed.2];
    let Some((mut r, mut jac)) = evaluate(&mut kept, &z, g, false) else {
        return Refined::Failed;
    };
    let mut rn = norm(&r);
    let mut mu = mu0;
    let r0 = rn;
    for it in 0..max_iter {
        if rn < tol {
            break;
        }
        // A seed that has not gained a factor 4 after five steps is in
        // another basin or a degenerate region: give up early.
        if it == GIVE_UP_ITER && rn > GIVE_UP_GAIN * r0 && rn > 1e4 * accept.max(tol) {
            return Refined::Failed;
        }
        // JᵀJ and Jᵀr
        let mut jtj = [[0.0; 3]; 3];
        let mut jtr = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                jtj[i][j] = jac[0][i] * jac[0][j] + jac[1][i] * jac[1][j] + jac[2][i] * jac[2][j];
            }
            jtr[i] = jac[0][i] * r[0] + jac[1][i] * r[1] + jac[2][i] * r[2];
        }
        let mut improved = false;
        for _ in 0..LM_TRIES {
            let mut a = jtj;
            for (i, row) in a.iter_mut().enumerate() {
                row[i] += mu * (jtj[i][i] + 1e-9);
            }
            let Some(d) = solve3(a, [-jtr[0], -jtr[1], -jtr[2]]) else {
                mu *= 10.0;
                continue;
            };
            let scale = (step_max / norm(&d)).min(1.0);
            let zn = [
                z[0] + d[0] * scale,
                (z[1] + d[1] * scale).clamp(-Y0_CLAMP, Y0_CLAMP),
                (z[2] + d[2] * scale).max(0.0),
            ];
            if zn[2] > t_cap {
                return Refined::Failed;
            }
            if let Some((rn_vec, jac_n)) = evaluate(&mut kept, &zn, g, true) {
                let nn = norm(&rn_vec);
                if nn < rn {
                    let step = norm(&[zn[0] - z[0], zn[1] - z[1], zn[2] - z[2]]);
                    if nn <= SLOWER_CONTRACTION * rn
                        && nn >= accept
                        && zn[2] - SLOWER_MARGIN_STEPS * step > beat
                    {
                        return Refined::Slower(Solution { theta0: zn[0], y0: zn[1], t: zn[2] });
                    }
                    if let Some(k) = kept.as_deref_mut() {
                        k.accept_trial();
                    }
                    z = zn;
                    r = rn_vec;
                    jac = jac_n;
                    rn = nn;
                    mu = (mu * LM_MU_DOWN).max(LM_MU_MIN);
                    improved = true;
                    break;
                }
            }
            mu *= LM_MU_UP;
        }
        if !improved {
            break;
        }
    }
    if rn < accept {
        Refined::Converged(Solution { theta0: z[0], y0: z[1], t: z[2] })
    } else {
        Refined::Failed
    }
}

impl Solution {
    /// The family of the extremal: roll above the tangent level of `λ0`, shuffle below.
    #[must_use]
    pub fn family(&self) -> Family {
        if self.y0.abs() > 2.0 {
            return Family::Spin;
        }
        if lambda0(self.y0, self.theta0) > LAMBDA_TANGENT {
            Family::Roll
        } else {
            Family::Shuffle
        }
    }

    /// The trajectory from the identity.
    #[must_use]
    pub fn trajectory(&self) -> Trajectory {
        let mut buf = [Piece { controls: [0.0; 3], duration: 0.0 }; MAX_PIECES];
        let n = integrate(self.theta0, self.y0, self.t, &mut buf);
        self.trajectory_of(&buf[..n])
    }

    /// The trajectory of this extremal's integrated `pieces`.
    fn trajectory_of(&self, pieces: &[Piece]) -> Trajectory {
        let segments = pieces.iter().map(|p| Segment::new(p.controls, p.duration)).collect();
        let mut t = Trajectory {
            start: Pose::IDENTITY,
            segments,
            family: self.family(),
            line: Some(SwitchingLine { theta0: self.theta0, y0: self.y0 }),
        };
        t.normalize();
        if t.segments.iter().all(|s| s.kind() == crate::model::SegmentKind::Spin) {
            t.family = Family::Spin;
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth_testkit::unit;
    use std::f64::consts::TAU;

    /// A refinement that keeps its pieces ([`refine_close`]) returns, for
    /// the solver's damping, the solution [`refine`] finds, and its
    /// trajectory is [`Solution::trajectory`] bit for bit: the kept pieces
    /// follow the accepted iterates (it fails if a trial's are never made
    /// current). Seeded extremals, goals at their ends, seeds perturbed by
    /// up to 0.05, and far seeds.
    #[test]
    fn kept_pieces_are_the_solutions_trajectory() {
        let mut rng = 0x5EED_4E1F;
        let (mut compared, mut far_converged) = (0, 0);
        for _ in 0..3000 {
            let z = (TAU * unit(&mut rng), 4.0 * unit(&mut rng) - 2.0, 0.2 + 6.0 * unit(&mut rng));
            let Some(g) = endpoint_fast(z.0, z.1, z.2) else { continue };
            let d = |r: &mut u64| 0.1 * unit(r) - 0.05;
            let seed = (z.0 + d(&mut rng), z.1 + d(&mut rng), z.2 + d(&mut rng));
            let (Some(plain), kept) =
                (refine(seed, &g, 20, f64::INFINITY), refine_close(seed, &g, 20, LM_MU0))
            else {
                continue;
            };
            let kept = kept.expect("refine_close converges where refine does");
            let again = plain.trajectory();
            assert_eq!(kept.segments.len(), again.segments.len(), "{seed:?} → {g:?}");
            for (a, b) in kept.segments.iter().zip(&again.segments) {
                assert_eq!(a.controls, b.controls, "{seed:?} → {g:?}");
                assert_eq!(a.duration.to_bits(), b.duration.to_bits(), "{seed:?} → {g:?}");
            }
            assert_eq!(kept.family, again.family);
            assert_eq!(kept.line, again.line);
            compared += 1;
            // Far seeds, where the damped search rejects trial steps too.
            let far = (z.0 + 0.4, z.1 - 0.3, z.2 + 0.5);
            if let (Some(p), Some(k)) =
                (refine(far, &g, 20, f64::INFINITY), refine_close(far, &g, 20, LM_MU0))
            {
                assert_eq!(k.segments, p.trajectory().segments, "{far:?} → {g:?}");
                far_converged += 1;
            }
        }
        assert!(compared > 1500, "only {compared} seeds converged");
        assert!(far_converged > 100, "only {far_converged} far seeds converged");
    }
}
