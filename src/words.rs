//! Short bang-bang words solved directly in their durations.
//!
//! An extremal with two switches is three constant-control segments; its
//! durations `(t1, t2, t3)` map to the goal without the first-switch
//! degeneracy that stalls Newton in `(θ0, y0, T)` (MATH.md §7, first trap).
//! Short goals whose optimum has a very short first, middle or last segment
//! are found this way. Each converged word is turned back into its switching
//! line (the line through the two switching points), checked against the
//! switching law, and handed to [`crate::search::refine`] so the result is a
//! genuine extremal with its `(θ0, y0, T)`.

use crate::extremal::switching_functions;
use crate::model::{wrap_angle, Controls, Pose, Twist, WHEEL_ANGLES};
use crate::extremal::{lambda0, LAMBDA_TANGENT};
use crate::search;
use crate::trajectory::{Family, SwitchingLine, Trajectory};
use crate::model::Segment;
use std::sync::OnceLock;

/// The 72 three-segment words whose consecutive controls differ in one wheel.
fn words() -> &'static [([Controls; 3], [usize; 2])] {
    static W: OnceLock<Vec<([Controls; 3], [usize; 2])>> = OnceLock::new();
    W.get_or_init(|| {
        let vert = |m: usize| -> Controls {
            [0, 1, 2].map(|i| if m >> i & 1 == 1 { 1.0 } else { -1.0 })
        };
        let mut out = Vec::new();
        for a in 0..8usize {
            for i in 0..3 {
                let b = a ^ (1 << i);
                for j in 0..3 {
                    let c = b ^ (1 << j);
                    out.push(([vert(a), vert(b), vert(c)], [i, j]));
                }
            }
        }
        out
    })
}

/// End pose of the word and its Jacobian in the durations. Lengthening
/// segment `k` turns everything after it about that segment's instantaneous
/// centre `c_k` at rate `ω_k`: `∂p/∂t_k = ω_k·J(p − c_k)`, `∂θ/∂t_k = ω_k`.
fn end_and_jacobian(tw: &[Twist; 3], t: &[f64; 3]) -> (Pose, [[f64; 3]; 3]) {
    let mut p = Pose::IDENTITY;
    let mut centres = [(0.0, 0.0); 3];
    for k in 0..3 {
        let (s, c) = p.theta.sin_cos();
        let (icx, icy) = (-tw[k].uy / tw[k].omega, tw[k].ux / tw[k].omega);
        centres[k] = (p.x + c * icx - s * icy, p.y + s * icx + c * icy);
        p = p.compose(&tw[k].exp(t[k]));
    }
    let mut j = [[0.0; 3]; 3];
    for k in 0..3 {
        let w = tw[k].omega;
        j[0][k] = -w * (p.y - centres[k].1);
        j[1][k] = w * (p.x - centres[k].0);
        j[2][k] = w;
    }
    (p, j)
}

fn newton(tw: &[Twist; 3], g: &Pose, mut t: [f64; 3]) -> Option<[f64; 3]> {
    let mut first = f64::INFINITY;
    for it in 0..30 {
        let (e, j) = end_and_jacobian(tw, &t);
        let r = [e.x - g.x, e.y - g.y, wrap_angle(e.theta - g.theta)];
        let rn = r[0].abs().max(r[1].abs()).max(r[2].abs());
        if rn < 1e-13 {
            return Some(t);
        }
        if it == 0 {
            first = rn;
        } else if it == 6 && rn > 1e-2 * first && rn > 1e-8 {
            return None;
        }
        let d = search::solve3(j, [-r[0], -r[1], -r[2]])?;
        for k in 0..3 {
            t[k] = (t[k] + d[k]).max(0.0);
        }
        if t.iter().any(|x| !x.is_finite() || *x > 50.0) {
            return None;
        }
    }
    let (e, _) = end_and_jacobian(tw, &t);
    let err = (e.x - g.x).hypot(e.y - g.y).max(wrap_angle(e.theta - g.theta).abs());
    (err < 1e-11).then_some(t)
}

/// Switching point of wheel `i` at pose `p` (start frame).
fn switch_point(p: &Pose, i: usize) -> (f64, f64) {
    let a = p.theta + WHEEL_ANGLES[i];
    (p.x - 2.0 * a.cos(), p.y - 2.0 * a.sin())
}

/// The switching line `(θ0, y0)` through the two switching points of a
/// three-segment word, oriented so the switching law holds, if it does.
fn line_of(ctrl: &[Controls; 3], flips: [usize; 2], t: &[f64; 3]) -> Option<(f64, f64)> {
    let tw = [0, 1, 2].map(|k| Twist::from_controls(&ctrl[k]));
    let p1 = tw[0].exp(t[0]);
    let p2 = p1.compose(&tw[1].exp(t[1]));
    let s1 = switch_point(&p1, flips[0]);
    let s2 = switch_point(&p2, flips[1]);
    let (dx, dy) = (s2.0 - s1.0, s2.1 - s1.1);
    if dx.hypot(dy) < 1e-9 {
        return None;
    }
    for sign in [1.0, -1.0] {
        let psi = (sign * dy).atan2(sign * dx); // line direction in the start frame
        let theta0 = wrap_angle(-psi);
        // signed distance of the origin from the line through s1 with direction psi
        let (sp, cp) = psi.sin_cos();
        // signed distance (left positive) of the origin from the directed line
        let y0 = s1.0 * sp - s1.1 * cp;
        let sol = (theta0, y0);
        if law_holds(ctrl, t, sol) {
            return Some(sol);
        }
    }
    None
}

fn law_holds(ctrl: &[Controls; 3], t: &[f64; 3], (theta0, y0): (f64, f64)) -> bool {
    let mut p = Pose::new(0.0, y0, theta0);
    for k in 0..3 {
        let tw = Twist::from_controls(&ctrl[k]);
        if t[k] > 1e-9 {
            let mid = p.compose(&tw.exp(t[k] / 2.0));
            let phi = switching_functions(mid.y, mid.theta);
            if (0..3).any(|i| phi[i] * ctrl[k][i] > 1e-9) {
                return false;
            }
        }
        p = p.compose(&tw.exp(t[k]));
    }
    true
}

/// Every two-switch extremal reaching `g` (relative goal) faster than `bound`.
/// The trajectories come straight from the duration-space Newton (which stays
/// well conditioned where `(θ0, y0, T)` is not, e.g. rolls whose arc is a few
/// milliseconds long and whose start lies within 1e-6 of `|y0| = 2`), with the
/// switching line that certifies them as extremals.
pub fn solve_short(g: &Pose, bound: f64, out: &mut Vec<Trajectory>) {
    let scale = g.x.hypot(g.y).max(g.theta.abs()).max(1e-3);
    for (ctrl, flips) in words() {
        let tw = [0, 1, 2].map(|k| Twist::from_controls(&ctrl[k]));
        for start in STARTS {
            let t0 = start.map(|s| s * scale);
            let Some(t) = newton(&tw, g, t0) else { continue };
            let total = t[0] + t[1] + t[2];
            if total >= bound {
                continue;
            }
            if let Some(traj) = certified(ctrl, *flips, t) {
                out.push(traj);
            }
        }
    }
}

/// Refine a three-segment trajectory (e.g. a tangent walk whose dwell came
/// out slightly negative: its neighbouring shuffle or roll, with `λ0` a hair
/// off `2√3`, has a basin far too thin for Newton in `(θ0, y0, T)`) to an
/// exact extremal reaching `g`, in duration space.
pub fn refine_word(segs: &[Segment], g: &Pose) -> Option<Trajectory> {
    if segs.len() != 3 {
        return None;
    }
    let ctrl = [segs[0].controls, segs[1].controls, segs[2].controls];
    if ctrl.iter().flatten().any(|v| v.abs() != 1.0) {
        return None;
    }
    let flip = |a: &Controls, b: &Controls| -> Option<usize> {
        let d: Vec<usize> = (0..3).filter(|&i| a[i] != b[i]).collect();
        (d.len() == 1).then(|| d[0])
    };
    let flips = [flip(&ctrl[0], &ctrl[1])?, flip(&ctrl[1], &ctrl[2])?];
    let tw = [0, 1, 2].map(|k| Twist::from_controls(&ctrl[k]));
    let t = newton(&tw, g, [segs[0].duration, segs[1].duration, segs[2].duration])?;
    certified(&ctrl, flips, t)
}

/// The trajectory of a solved word, if its switching line certifies it.
fn certified(ctrl: &[Controls; 3], flips: [usize; 2], t: [f64; 3]) -> Option<Trajectory> {
    let (theta0, y0) = line_of(ctrl, flips, &t)?;
    let family = if lambda0(y0, theta0) > LAMBDA_TANGENT { Family::Roll } else { Family::Shuffle };
    let mut traj = Trajectory {
        start: Pose::IDENTITY,
        segments: (0..3).map(|k| Segment::new(ctrl[k], t[k])).collect(),
        family,
        line: Some(SwitchingLine { theta0, y0 }),
    };
    traj.normalize();
    Some(traj)
}

/// Newton starts, as fractions of the goal's size.
const STARTS: [[f64; 3]; 6] =
    [[0.3, 0.3, 0.3], [0.1, 0.8, 0.1], [0.6, 0.1, 0.3], [0.3, 0.1, 0.6], [0.5, 0.02, 0.5], [0.02, 0.5, 0.5]];

#[cfg(test)]
mod tests {
    use super::*;

    /// A roll whose arc lasts 7 ms and whose start is 1.4e-6 from |y0| = 2:
    /// Newton in (θ0, y0, T) cannot hold it, the duration-space word can.
    #[test]
    fn near_spin_roll_is_found_as_a_word() {
        let g = Pose::new(0.00816732269622154, -0.004778283122313665, -2.6634051988407395);
        let mut out = Vec::new();
        solve_short(&g, f64::INFINITY, &mut out);
        let best = out.iter().min_by(|a, b| a.time().total_cmp(&b.time())).unwrap();
        assert!((best.time() - 2.668136404).abs() < 1e-8, "{}", best.time());
        assert!(best.end_pose_from_identity().wrapped().distance(&g) < 1e-11);
        assert_eq!(best.structure(), "PCP");
    }
}

#[cfg(test)]
mod near_tangent {
    use super::*;

    /// A shuffle with λ0 = 2√3 − 1.3e-7 next to a tangent walk whose dwell is
    /// −0.0016: found by refining the walk's three segments.
    #[test]
    fn near_tangent_shuffle_from_a_walk() {
        let g = Pose::new(3.625, 2.875, 0.3926990816987237);
        let t = crate::solve_relative(&g).unwrap();
        assert!((t.time() - 3.874062907).abs() < 1e-8, "{} {}", t.time(), t.structure());
        assert!(t.end_pose_from_identity().wrapped().distance(&g) < 1e-10);
    }
}
