//! The generic (roll and shuffle) search: damped Newton (Levenberg–Marquardt)
//! on the extremal parameters `(θ0, y0, T)` so that the extremal from the
//! identity ends exactly at the goal. Seeds come from the [`crate::atlas`]
//! and from tangent roots whose dwell came out negative.
//!
//! The map `(θ0, y0, T) → goal` is degenerate before the second switch (every
//! line through the first switching point gives the same trajectory); the
//! damping keeps the step finite there and the least-squares step still makes
//! progress along the directions that matter.

use crate::extremal::{integrate, lambda0, Piece, LAMBDA_TANGENT, MAX_PIECES};
use crate::model::{wrap_angle, Pose, Segment};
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

/// Residual tolerance for convergence (position and heading).
pub const TOL: f64 = 1e-11;

#[inline]
fn residual(z: &[f64; 3], g: &Pose) -> Option<[f64; 3]> {
    let e = endpoint_fast(z[0], z[1], z[2])?;
    Some([e.x - g.x, e.y - g.y, wrap_angle(e.theta - g.theta)])
}

/// The residual at `z` and d(goal)/dT there: the last piece's twist, turned
/// into the start's frame (one integration for both).
fn residual_and_rate(z: &[f64; 3], g: &Pose) -> Option<([f64; 3], [f64; 3])> {
    if !(z[2] >= 0.0) {
        return None;
    }
    let (e, v) = crate::extremal::endpoint_and_control(z[0], z[1], z[2])?;
    let tw = crate::model::Twist::from_controls(&v);
    let (s, c) = e.theta.sin_cos();
    Some((
        [e.x - g.x, e.y - g.y, wrap_angle(e.theta - g.theta)],
        [c * tw.ux - s * tw.uy, s * tw.ux + c * tw.uy, tw.omega],
    ))
}

/// Endpoint of the extremal `(θ0, y0)` after `t`, without allocating.
#[inline]
pub fn endpoint_fast(theta0: f64, y0: f64, t: f64) -> Option<Pose> {
    if !(t >= 0.0) {
        return None;
    }
    crate::extremal::endpoint_of(theta0, y0, t)
}

fn norm(r: &[f64; 3]) -> f64 {
    (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
}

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
/// identity). Gives up after `max_iter` iterations or when the duration would
/// exceed `t_cap`.
pub fn refine(seed: (f64, f64, f64), g: &Pose, max_iter: usize, t_cap: f64) -> Option<Solution> {
    let mut z = [seed.0, seed.1, seed.2];
    let (mut r, mut rate) = residual_and_rate(&z, g)?;
    let mut rn = norm(&r);
    let mut mu = 1e-3;
    let r0 = rn;
    for it in 0..max_iter {
        if rn < TOL {
            break;
        }
        // A seed that has not gained a factor 4 after five steps is in
        // another basin or a degenerate region: give up early.
        if it == 5 && rn > 0.25 * r0 && rn > 1e-6 {
            return None;
        }
        // Jacobian: forward differences in θ0 and y0; the T column is the
        // end velocity of the last piece.
        let mut jac = [[0.0; 3]; 3];
        for row in 0..3 {
            jac[row][2] = rate[row];
        }
        for c in 0..2 {
            let h = 1e-7 * (1.0 + z[c].abs());
            let mut zp = z;
            zp[c] += h;
            let rp = residual(&zp, g)?;
            for row in 0..3 {
                jac[row][c] = (rp[row] - r[row]) / h;
            }
        }
        // JᵀJ and Jᵀr
        let mut jtj = [[0.0; 3]; 3];
        let mut jtr = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                jtj[i][j] = (0..3).map(|k| jac[k][i] * jac[k][j]).sum();
            }
            jtr[i] = (0..3).map(|k| jac[k][i] * r[k]).sum();
        }
        let mut improved = false;
        for _ in 0..8 {
            let mut a = jtj;
            for (i, row) in a.iter_mut().enumerate() {
                row[i] += mu * (jtj[i][i] + 1e-9);
            }
            let Some(d) = solve3(a, [-jtr[0], -jtr[1], -jtr[2]]) else {
                mu *= 10.0;
                continue;
            };
            // Limit the step so a seed stays near its basin.
            let scale = (0.5 / norm(&d)).min(1.0);
            let zn = [
                z[0] + d[0] * scale,
                (z[1] + d[1] * scale).clamp(-2.2, 2.2),
                (z[2] + d[2] * scale).max(0.0),
            ];
            if zn[2] > t_cap {
                return None;
            }
            if let Some((rn_vec, rate_n)) = residual_and_rate(&zn, g) {
                let nn = norm(&rn_vec);
                if nn < rn {
                    z = zn;
                    r = rn_vec;
                    rate = rate_n;
                    rn = nn;
                    mu = (mu * 0.3).max(1e-12);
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
    if rn < 1e-10 {
        Some(Solution { theta0: z[0], y0: z[1], t: z[2] })
    } else {
        None
    }
}

impl Solution {
    /// The family of the extremal: roll above the tangent level of `λ0`, shuffle below.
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
    pub fn trajectory(&self) -> Trajectory {
        let mut buf = [Piece { controls: [0.0; 3], duration: 0.0 }; MAX_PIECES];
        let n = integrate(self.theta0, self.y0, self.t, &mut buf);
        let segments = buf[..n].iter().map(|p| Segment::new(p.controls, p.duration)).collect();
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
