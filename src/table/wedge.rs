//! The canonical wedge of any wheel layout's table, and where a layout
//! table's nodes lie (docs/MATH.md §8, §11.3; docs/format.md, version 3).
//!
//! A layout's symmetry group ([`Layout::symmetries`]) is a finite group of
//! plane rotations and reflections: the cyclic group `C_n` of its `n`
//! rotations, with or without `n` mirrors. A goal's optimal time is
//! invariant under the group (headings negated by the mirrors), so a table
//! stores one *wedge* of goal positions, all headings:
//!
//! - with mirrors, the wedge between two neighbouring mirror axes, of angle
//!   `π/n`, starting at the first axis `φ0 ∈ [0, π/n)` (the kiwi's 60°, the
//!   X drive's and mecanum's 45°, a half plane for a lone mirror);
//! - without, the rotation sector of angle `2π/n` starting at `φ0 = 0`
//!   (the full circle for a layout with no symmetry).
//!
//! [`Wedge::fold`] brings any goal into it (one `atan2`, a rotation from a
//! table and at most one mirror). A layout table's grid has the same node
//! counts and order as the kiwi's ([`GridSpec`]: `(N + 1)·(J + 1)·M` nodes,
//! `J = ⌈N·√3/2⌉ + 1`); only the positions differ ([`Geometry`]): the
//! `N + 1` columns and the rows `1..=J` span the bounding box of the wedge's
//! sector `|p| ≤ R` evenly, with row 0 one spacing below it. So shards,
//! merges, validation and the file layout are the kiwi's unchanged.

use super::grid::GridSpec;
use crate::layout::Layout;
use crate::model::Pose;
use std::f64::consts::{PI, TAU};

/// Mirror axes within this angle (radians) of a multiple of the wedge angle
/// are taken to lie on it (the symmetry search's angles are within about
/// 1e-15 of the exact ones).
const AXIS_TOL: f64 = 1e-9;

/// The canonical wedge of a layout: where [`Wedge::fold`] puts every goal.
#[derive(Clone, Debug, PartialEq)]
pub struct Wedge {
    /// Polar angle where the wedge starts (a mirror axis, or 0).
    start: f64,
    /// Rotations in the group, `n ≥ 1`.
    rotations: u32,
    /// Whether the group has mirrors (then the wedge is half a rotation sector).
    mirror: bool,
    /// `(cos, sin)` of `−2πk/n`, `k = 0..n`: the rotation taking rotation
    /// sector `k` (counted from `start`) back to sector 0.
    back: Vec<(f64, f64)>,
    /// `(cos 2α, sin 2α)` of the mirror axis `α = start + π/n` that folds the
    /// upper half of rotation sector 0 onto the wedge.
    fold_mirror: (f64, f64),
}

impl Wedge {
    /// The wedge of a layout's symmetry group.
    ///
    /// ```
    /// use omnisynth::internal::table::wedge::Wedge;
    /// use omnisynth::Layout;
    /// let w = Wedge::of(&Layout::xdrive());
    /// assert!((w.angle() - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    /// assert!((Wedge::of(&Layout::kiwi()).angle() - std::f64::consts::FRAC_PI_3).abs() < 1e-15);
    /// ```
    #[must_use]
    pub fn of(layout: &Layout) -> Wedge {
        let syms = layout.symmetries();
        let rotations = syms.iter().filter(|s| !s.reflect).count().max(1) as u32;
        let half = PI / rotations as f64;
        // The first mirror axis at or after 0, modulo the wedge angle π/n.
        let start = syms
            .iter()
            .filter(|s| s.reflect)
            .map(|s| {
                let a = (0.5 * s.angle).rem_euclid(half);
                if a < AXIS_TOL || a > half - AXIS_TOL {
                    0.0
                } else {
                    a
                }
            })
            .min_by(f64::total_cmp);
        Wedge::new(rotations, start)
    }

    /// The wedge of the group `C_n` (`mirror_start: None`) or of `D_n` with a
    /// mirror axis at polar angle `mirror_start` (in `[0, π/n)`).
    fn new(rotations: u32, mirror_start: Option<f64>) -> Wedge {
        let n = rotations as f64;
        let start = mirror_start.unwrap_or(0.0);
        let back = (0..rotations)
            .map(|k| {
                let (s, c) = (-(k as f64) * TAU / n).sin_cos();
                (c, s)
            })
            .collect();
        let (s2, c2) = (2.0 * (start + PI / n)).sin_cos();
        Wedge { start, rotations, mirror: mirror_start.is_some(), back, fold_mirror: (c2, s2) }
    }

    /// The polar angle where the wedge starts.
    #[must_use]
    pub fn start(&self) -> f64 {
        self.start
    }

    /// The wedge's angle: `π/n` with mirrors, `2π/n` without.
    #[must_use]
    pub fn angle(&self) -> f64 {
        if self.mirror {
            PI / self.rotations as f64
        } else {
            TAU / self.rotations as f64
        }
    }

    /// How many group elements fold onto the wedge (`2n` with mirrors, `n` without).
    #[must_use]
    pub fn order(&self) -> u32 {
        self.rotations * if self.mirror { 2 } else { 1 }
    }

    /// The canonical form of the relative goal `(x, y, θ)`: rotated into
    /// the rotation sector from `start`, then mirrored into the wedge when
    /// past its middle (the heading negated). Headings are kept as given
    /// (a mirror negates them).
    #[inline]
    #[must_use]
    pub fn fold(&self, x: f64, y: f64, theta: f64) -> (f64, f64, f64) {
        let step = TAU / self.rotations as f64;
        let mut a = (y.atan2(x) - self.start).rem_euclid(TAU);
        let k = ((a / step) as u32).min(self.rotations - 1);
        let (c, s) = self.back[k as usize];
        let (x, y) = (c * x - s * y, s * x + c * y);
        a -= k as f64 * step;
        if self.mirror && a > 0.5 * step {
            let (c2, s2) = self.fold_mirror;
            (x * c2 + y * s2, x * s2 - y * c2, -theta)
        } else {
            (x, y, theta)
        }
    }

    /// The bounding box `[x_lo, x_hi, y_lo, y_hi]` of the wedge's sector of
    /// radius `r` (the origin included).
    #[must_use]
    pub fn bounding_box(&self, r: f64) -> [f64; 4] {
        let (a0, a1) = (self.start, self.start + self.angle());
        let mut angles = vec![a0, a1];
        // The quarter turns strictly inside the sector, where cos or sin peaks.
        let first = (a0 / (0.5 * PI)).floor() as i64 + 1;
        for q in first.. {
            let a = q as f64 * 0.5 * PI;
            if a >= a1 {
                break;
            }
            angles.push(a);
        }
        let (mut b, exact) = ([0.0f64; 4], |v: f64| if v.abs() < 1e-15 { 0.0 } else { v });
        for a in angles {
            let (s, c) = a.sin_cos();
            let (s, c) = (exact(s), exact(c));
            b = [b[0].min(c), b[1].max(c), b[2].min(s), b[3].max(s)];
        }
        b.map(|v| v * r)
    }

    /// Distance from the point `(x, y)` to the wedge's sector of radius `r`.
    #[must_use]
    pub fn distance(&self, x: f64, y: f64, r: f64) -> f64 {
        let a = (y.atan2(x) - self.start).rem_euclid(TAU);
        if a <= self.angle() {
            return (x.hypot(y) - r).max(0.0);
        }
        // Otherwise the nearest point is on one of the two edge segments.
        let edge = |phi: f64| {
            let (s, c) = phi.sin_cos();
            let t = (x * c + y * s).clamp(0.0, r);
            (x - t * c).hypot(y - t * s)
        };
        edge(self.start).min(edge(self.start + self.angle()))
    }
}

/// Where the nodes of one grid of a layout table lie: the `N + 1` columns
/// and rows `1..=J` of [`GridSpec`]'s node rectangle spread evenly over the
/// wedge's bounding box (row 0 one spacing below), headings as the kiwi's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// x of column 0.
    pub x0: f64,
    /// y of row 1 (row 0 lies one spacing below).
    pub y0: f64,
    /// Column spacing.
    pub hx: f64,
    /// Row spacing.
    pub hy: f64,
    /// Heading spacing `2π/M`.
    pub dtheta: f64,
}

impl Geometry {
    /// The node positions of grid `spec` over `wedge`.
    #[must_use]
    pub fn new(spec: &GridSpec, wedge: &Wedge) -> Geometry {
        let [x_lo, x_hi, y_lo, y_hi] = wedge.bounding_box(spec.extent);
        Geometry {
            x0: x_lo,
            y0: y_lo,
            hx: (x_hi - x_lo) / spec.xy_cells as f64,
            hy: (y_hi - y_lo) / (spec.j_max() - 1) as f64,
            dtheta: spec.dtheta(),
        }
    }

    /// The goal at node `(i, j, k)`: `(x0 + i·hx, y0 + (j − 1)·hy, −π + k·Δθ)`.
    #[inline]
    #[must_use]
    pub fn node_pose_ijk(&self, i: u32, j: u32, k: u32) -> Pose {
        Pose::new(
            self.x0 + i as f64 * self.hx,
            self.y0 + (j as f64 - 1.0) * self.hy,
            -PI + k as f64 * self.dtheta,
        )
    }

    /// The goal at a linear node index of `spec` (this geometry's grid).
    #[inline]
    #[must_use]
    pub fn node_pose(&self, spec: &GridSpec, index: u64) -> Pose {
        let (i, j, k) = spec.ijk(index);
        self.node_pose_ijk(i, j, k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnisynth_testkit::unit;

    /// Each layout's wedge has the angle of its group, every goal folds into
    /// it by a group element (a symmetry: the same optimal time; checked by
    /// its action on the rows), keeping `|p|`, and the wedge lies in its
    /// bounding box.
    #[test]
    fn wedges_fold_into_themselves() {
        let cases = [
            (Layout::kiwi(), PI / 3.0, 0.0),
            (Layout::xdrive(), PI / 4.0, 0.0),
            (Layout::mecanum(0.5, 0.4).unwrap(), PI / 4.0, 0.0),
            (Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap(), PI, 0.0),
            (Layout::omni(&[10.0, 130.0, 250.0]).unwrap(), PI / 3.0, 10f64.to_radians()),
            (Layout::omni(&[0.0, 100.0, 250.0]).unwrap(), TAU, 0.0),
        ];
        let mut rng = 0x3ED6_E101;
        for (l, angle, start) in cases {
            let w = Wedge::of(&l);
            assert!((w.angle() - angle).abs() < 1e-12, "{:?}: {}", l.spec(), w.angle());
            assert!((w.start() - start).abs() < 1e-9, "{:?}: {}", l.spec(), w.start());
            assert_eq!(w.order() as usize, l.symmetries().len(), "{:?}", l.spec());
            let b = w.bounding_box(3.0);
            for _ in 0..5000 {
                let (r, a) = (3.0 * unit(&mut rng).sqrt(), TAU * unit(&mut rng));
                let g = Pose::new(r * a.cos(), r * a.sin(), PI * (2.0 * unit(&mut rng) - 1.0));
                let (x, y, th) = w.fold(g.x, g.y, g.theta);
                assert!((x.hypot(y) - r).abs() < 1e-12);
                assert!(w.distance(x, y, 3.0) < 1e-9, "{:?} {g:?} -> ({x}, {y})", l.spec());
                assert!(
                    x >= b[0] - 1e-9 && x <= b[1] + 1e-9 && y >= b[2] - 1e-9 && y <= b[3] + 1e-9
                );
                // Some group element maps g to the folded goal.
                let hit = l.symmetries().iter().any(|s| {
                    let c = s.apply_goal(&g);
                    (c.x - x).abs() + (c.y - y).abs() < 1e-9 && (c.theta - th).abs() < 1e-12
                });
                assert!(hit, "{:?}: {g:?} -> ({x}, {y}, {th}) by no symmetry", l.spec());
            }
        }
    }

    /// The bounding boxes of the usual wedges, and the distance to a sector.
    #[test]
    fn boxes_and_distances() {
        let b = Wedge::of(&Layout::xdrive()).bounding_box(2.0);
        let r2 = 2f64.sqrt();
        assert_eq!([b[0], b[2]], [0.0, 0.0]);
        assert!((b[1] - 2.0).abs() < 1e-15 && (b[3] - r2).abs() < 1e-15, "{b:?}");
        let full = Wedge::new(1, None);
        assert_eq!(full.bounding_box(1.0), [-1.0, 1.0, -1.0, 1.0]);
        let half = Wedge::new(1, Some(0.0));
        assert_eq!(half.bounding_box(1.0), [-1.0, 1.0, 0.0, 1.0]);
        let w = Wedge::of(&Layout::kiwi());
        assert_eq!(w.distance(1.0, 0.5, 2.0), 0.0);
        assert!((w.distance(3.0, 0.0, 2.0) - 1.0).abs() < 1e-15);
        assert!((w.distance(1.0, -0.5, 2.0) - 0.5).abs() < 1e-15);
        assert!((w.distance(-1.0, -1.0, 2.0) - 2f64.sqrt()).abs() < 1e-15);
    }

    /// Geometry: the columns span the box and rows 1..=J its height.
    #[test]
    fn geometry_spans_the_box() {
        let spec = GridSpec::new(12.0, 96, 48).unwrap();
        let w = Wedge::of(&Layout::xdrive());
        let g = Geometry::new(&spec, &w);
        let last = g.node_pose_ijk(96, spec.j_max(), 47);
        assert!((last.x - 12.0).abs() < 1e-12 && (last.y - 12.0 / 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(g.node_pose_ijk(0, 1, 0), Pose::new(0.0, 0.0, -PI));
        assert!((g.node_pose_ijk(0, 0, 0).y + g.hy).abs() < 1e-15);
    }
}
