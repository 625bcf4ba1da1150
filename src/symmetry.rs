//! The symmetries of docs/MATH.md §3: the dihedral group D3 (rotation of the goal by
//! 120° with a relabelling of the wheels, reflection with a mirrored control)
//! and time reversal. Tables store one 60° wedge; solvers solve the wedge's goal
//! and map the trajectory back.

use crate::model::{Controls, Pose};
use glam::DVec2;
use std::f64::consts::PI;

const THIRD_TURN: f64 = 2.0 * PI / 3.0;

/// An element of D3 acting on goals: rotate the position by `rot · 120°`, then
/// (if `reflect`) mirror `(x, y, θ) → (x, −y, −θ)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Sym {
    /// Number of 120° rotations, 0..3.
    pub rot: u8,
    /// Mirror after rotating.
    pub reflect: bool,
}

impl Sym {
    /// The identity element.
    pub const IDENTITY: Sym = Sym { rot: 0, reflect: false };

    /// The inverse element of D3.
    #[must_use]
    pub fn inverse(self) -> Sym {
        // (refl ∘ rot^k)⁻¹ = rot^{-k} ∘ refl = refl ∘ rot^{k} when reflecting.
        if self.reflect {
            self
        } else {
            Sym { rot: (3 - self.rot) % 3, reflect: false }
        }
    }

    /// Apply to a goal (relative pose).
    #[must_use]
    pub fn apply_goal(&self, g: &Pose) -> Pose {
        let p = rotate(g.position(), THIRD_TURN * self.rot as f64);
        if self.reflect {
            Pose::new(p.x, -p.y, -g.theta)
        } else {
            Pose::new(p.x, p.y, g.theta)
        }
    }

    /// Apply to wheel controls: the trajectory with mapped controls reaches the mapped goal.
    #[must_use]
    pub fn apply_controls(&self, v: &Controls) -> Controls {
        let mut v = *v;
        for _ in 0..self.rot {
            v = [v[2], v[0], v[1]];
        }
        if self.reflect {
            v = [-v[0], -v[2], -v[1]];
        }
        v
    }

    /// Undo [`Sym::apply_controls`].
    #[must_use]
    pub fn invert_controls(&self, v: &Controls) -> Controls {
        let mut v = *v;
        if self.reflect {
            v = [-v[0], -v[2], -v[1]];
        }
        for _ in 0..self.rot {
            v = [v[1], v[2], v[0]];
        }
        v
    }

    /// Apply to the switching-line parameters `(θ0, y0)` of an extremal from the
    /// identity: the mapped extremal reaches the mapped goal.
    #[must_use]
    pub fn apply_line(&self, theta0: f64, y0: f64) -> (f64, f64) {
        let t = theta0 - THIRD_TURN * self.rot as f64;
        if self.reflect {
            (-t, -y0)
        } else {
            (t, y0)
        }
    }

    /// The element that takes `g` into the canonical wedge (polar angle of the
    /// position in `[0, π/3]`), and the canonical goal.
    #[must_use]
    pub fn canonicalize(g: &Pose) -> (Sym, Pose) {
        let ang = g.y.atan2(g.x); // (-π, π]
                                  // rotation bringing the polar angle into [-π/3, π/3)
        let k = ((-(ang) + PI / 3.0) / THIRD_TURN).floor().rem_euclid(3.0) as u8;
        let mut s = Sym { rot: k, reflect: false };
        let mut c = s.apply_goal(g);
        if c.y < 0.0 || (c.y == 0.0 && c.theta < 0.0) {
            s.reflect = true;
            c = s.apply_goal(g);
        }
        (s, c)
    }

    /// All six elements.
    #[must_use]
    pub fn all() -> [Sym; 6] {
        let mut out = [Sym::IDENTITY; 6];
        for (i, o) in out.iter_mut().enumerate() {
            *o = Sym { rot: (i % 3) as u8, reflect: i >= 3 };
        }
        out
    }
}

/// Rotate a vector by `a`.
#[must_use]
pub fn rotate(p: DVec2, a: f64) -> DVec2 {
    let (s, c) = a.sin_cos();
    DVec2::new(c * p.x - s * p.y, s * p.x + c * p.y)
}

/// Time reversal of a goal: `q⁻¹ = (−R(−θ)·p, −θ)`.
#[must_use]
pub fn reverse_goal(g: &Pose) -> Pose {
    g.inverse()
}

/// Time reversal of a control sequence: reverse the order and negate every control.
#[must_use]
pub fn reverse_segments(segs: &[crate::model::Segment]) -> Vec<crate::model::Segment> {
    segs.iter()
        .rev()
        .map(|s| {
            crate::model::Segment::new([-s.controls[0], -s.controls[1], -s.controls[2]], s.duration)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Segment;

    fn end(segs: &[Segment]) -> Pose {
        segs.iter().fold(Pose::IDENTITY, |p, s| p.compose(&s.displacement(s.duration)))
    }

    fn sample_segments() -> Vec<Segment> {
        vec![
            Segment::new([1.0, -1.0, -1.0], 0.7),
            Segment::new([-1.0, -1.0, -1.0], 0.3),
            Segment::new([0.0, 1.0, -1.0], 1.1),
            Segment::new([-1.0, 1.0, 1.0], 2.0),
        ]
    }

    #[test]
    fn control_maps_match_goal_maps() {
        let segs = sample_segments();
        let g = end(&segs);
        for s in Sym::all() {
            let mapped: Vec<Segment> = segs
                .iter()
                .map(|x| Segment::new(s.apply_controls(&x.controls), x.duration))
                .collect();
            let want = s.apply_goal(&g);
            assert!(end(&mapped).wrapped().distance(&want.wrapped()) < 1e-12, "{s:?}");
            for x in &segs {
                let back = s.invert_controls(&s.apply_controls(&x.controls));
                assert_eq!(back, x.controls);
            }
        }
    }

    #[test]
    fn time_reversal_reaches_inverse() {
        let segs = sample_segments();
        let g = end(&segs);
        let r = end(&reverse_segments(&segs));
        assert!(r.wrapped().distance(&reverse_goal(&g).wrapped()) < 1e-12);
    }

    #[test]
    fn canonical_wedge() {
        for i in 0..360 {
            let a = (i as f64 + 0.5).to_radians();
            let g = Pose::new(2.0 * a.cos(), 2.0 * a.sin(), 0.3);
            let (s, c) = Sym::canonicalize(&g);
            let ang = c.y.atan2(c.x);
            assert!((-1e-12..=PI / 3.0 + 1e-12).contains(&ang), "{i} {ang}");
            assert!(s.apply_goal(&g).distance(&c) < 1e-12);
        }
    }
}
