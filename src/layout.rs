//! Wheel layouts (docs/MATH.md §11): a base given by its wheels, each
//! bounding one linear form of the body twist, `|m_i · ξ| ≤ 1`, so that the
//! admissible twists are the centrally symmetric polytope
//! `P = {ξ : ‖Mξ‖∞ ≤ 1}`.
//!
//! A [`Layout`] holds the rows `m_i`, how they were given (its [`LayoutSpec`],
//! recorded exactly so that a table header can name the layout), and what the
//! solver needs of `P`: its vertices, edges and facets, the translations at
//! the points where edges cross `ω = 0` (the singular controls), its class
//! (the kiwi, octahedral, or general) and its symmetry group, all computed
//! from `M` with explicit tolerances.
//!
//! ```
//! use omnisynth::Layout;
//! let x = Layout::xdrive();
//! assert_eq!(x.wheels(), 4);
//! assert_eq!(x.vertices().len(), 6); // two spins, four translations
//! assert!(Layout::omni(&[0.0, 10.0]).is_err()); // fewer than three wheels
//! ```

use crate::error::{LayoutError, Result};
use crate::model::{Pose, Segment, Twist};
use crate::solver::layouts::octa::Octa;
use std::f64::consts::TAU;
use std::sync::{Arc, OnceLock};

/// Most wheels a layout may have.
pub const MAX_WHEELS: usize = 16;
/// Fewest wheels a layout may have (fewer cannot bound all three twist components).
pub const MIN_WHEELS: usize = 3;
/// Relative tolerance of the polytope's combinatorics: a constraint is
/// active at a point when `|m_i·ξ| ≥ 1 − COMBINATORIAL_TOL`, two vertices
/// are one when they differ by less than this (times the polytope's size).
pub const COMBINATORIAL_TOL: f64 = 1e-9;
/// Smallest `|det|` of three rows (relative to the product of their norms)
/// for their planes to meet in a vertex; also the rank test of `M`.
pub const RANK_TOL: f64 = 1e-10;
/// Tolerance of the symmetry search: a map is a symmetry when it takes every
/// row to a signed row within this (relative to the rows' size).
pub const SYMMETRY_TOL: f64 = 1e-9;

/// How a layout was given: recorded exactly (the constructor's arguments),
/// so that a table header or a command line can name the layout and
/// rebuild it bit for bit ([`Layout::from_spec`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum LayoutSpec {
    /// The three-omniwheel kiwi of docs/MATH.md §1 (omniwheels at 0°, 120°, 240°).
    Kiwi,
    /// Four omniwheels at 45°, 135°, 225°, 315° (the X drive).
    XDrive,
    /// Four mecanum wheels at `(±a, ±b)` with 45° rollers.
    Mecanum {
        /// Half the wheelbase along the body x axis.
        a: f64,
        /// Half the track along the body y axis.
        b: f64,
    },
    /// Omniwheels at the given angles (degrees) from the body x axis, at
    /// distance 1, driving tangentially.
    Omni {
        /// The wheels' angles in degrees.
        degrees: Vec<f64>,
    },
    /// Rows `m_i = (m_x, m_y, m_ω)` given directly.
    Rows {
        /// The rows.
        rows: Vec<[f64; 3]>,
    },
}

impl std::fmt::Display for LayoutSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LayoutSpec::Kiwi => f.write_str("kiwi"),
            LayoutSpec::XDrive => f.write_str("xdrive"),
            LayoutSpec::Mecanum { a, b } => write!(f, "mecanum:{a},{b}"),
            LayoutSpec::Omni { degrees } => {
                let d: Vec<String> = degrees.iter().map(|d| d.to_string()).collect();
                write!(f, "omni:{}", d.join(","))
            }
            LayoutSpec::Rows { rows } => write!(f, "rows({} wheels)", rows.len()),
        }
    }
}

/// The class of a layout's polytope, which picks the solver (docs/MATH.md §11).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LayoutClass {
    /// The kiwi's own polytope (exactly, within a combinatorial tolerance of 1e-9): the
    /// kiwi solver of docs/MATH.md §4–§7.
    Kiwi,
    /// Six vertices: two pure spins `±(0, 0, w)` and four translations
    /// `±a`, `±b` (X drive, mecanum): the closed forms of docs/MATH.md §11.4.
    Octahedral {
        /// The spin rate `w` of the spin vertex.
        spin: f64,
        /// The two translation vertices `a`, `b` (their negatives are vertices too).
        translations: [[f64; 2]; 2],
    },
    /// Any other polytope: the general extremal search of docs/MATH.md §11.5.
    General,
}

/// A point where an edge of `P` crosses `ω = 0` (or a vertex with `ω = 0`):
/// a translation that can be a singular control (docs/MATH.md §11.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Translation {
    /// Its body velocity `(ux, uy)`.
    pub u: [f64; 2],
    /// The edge's two vertices (indices into [`Layout::vertices`]); for a
    /// vertex with `ω = 0`, both are that vertex.
    pub ends: [usize; 2],
}

/// A facet of `P`: where wheel `wheel` runs at its bound with sign `sign`.
#[derive(Clone, Debug, PartialEq)]
pub struct Facet {
    /// The wheel (0-based row index).
    pub wheel: usize,
    /// `+1` or `−1`: the facet is `m_wheel · ξ = sign`.
    pub sign: f64,
    /// Its vertices (indices into [`Layout::vertices`]), in order around the facet.
    pub vertices: Vec<usize>,
}

/// A symmetry of the layout (docs/MATH.md §11.3): a rotation of the body
/// plane by `angle` (ω kept) or, with `reflect`, the reflection across the
/// body axis at angle `angle / 2` (ω negated), with the signed wheel
/// permutation that realises it: wheel `i`'s row maps to `sign[i]` times row
/// `perm[i]`. It maps optimal trajectories to optimal trajectories.
#[derive(Clone, Debug, PartialEq)]
pub struct LayoutSym {
    /// Rotation angle, or twice the mirror axis's angle (radians, in `[0, 2π)`).
    pub angle: f64,
    /// A reflection (ω → −ω, headings negated) rather than a rotation.
    pub reflect: bool,
    /// The wheel each wheel's row is taken to.
    pub perm: Vec<usize>,
    /// The sign each wheel's row is taken with.
    pub sign: Vec<f64>,
}

impl LayoutSym {
    /// The plane part as a 2×2 matrix `[[a, b], [c, d]]`.
    fn matrix(&self) -> [[f64; 2]; 2] {
        let (s, c) = self.angle.sin_cos();
        if self.reflect {
            [[c, s], [s, -c]]
        } else {
            [[c, -s], [s, c]]
        }
    }

    /// Apply to a body twist.
    #[must_use]
    pub fn apply_twist(&self, t: &Twist) -> Twist {
        let m = self.matrix();
        Twist {
            ux: m[0][0] * t.ux + m[0][1] * t.uy,
            uy: m[1][0] * t.ux + m[1][1] * t.uy,
            omega: if self.reflect { -t.omega } else { t.omega },
        }
    }

    /// Undo [`LayoutSym::apply_twist`].
    #[must_use]
    pub fn invert_twist(&self, t: &Twist) -> Twist {
        let m = self.matrix();
        Twist {
            ux: m[0][0] * t.ux + m[1][0] * t.uy,
            uy: m[0][1] * t.ux + m[1][1] * t.uy,
            omega: if self.reflect { -t.omega } else { t.omega },
        }
    }

    /// Apply to a goal (relative pose): the mapped trajectory reaches it.
    #[must_use]
    pub fn apply_goal(&self, g: &Pose) -> Pose {
        let m = self.matrix();
        Pose::new(
            m[0][0] * g.x + m[0][1] * g.y,
            m[1][0] * g.x + m[1][1] * g.y,
            if self.reflect { -g.theta } else { g.theta },
        )
    }
}

/// A wheel layout: the rows of `M` and the polytope `P` they bound.
/// Cheap to clone (shared).
#[derive(Clone, Debug)]
pub struct Layout {
    inner: Arc<LayoutData>,
}

impl PartialEq for Layout {
    fn eq(&self, other: &Layout) -> bool {
        self.inner.rows == other.inner.rows
    }
}

#[derive(Debug)]
struct LayoutData {
    spec: LayoutSpec,
    rows: Vec<[f64; 3]>,
    vertices: Vec<[f64; 3]>,
    edges: Vec<[usize; 2]>,
    facets: Vec<Facet>,
    translations: Vec<Translation>,
    class: LayoutClass,
    symmetries: Vec<LayoutSym>,
    /// `max_i |m_i|`, the scale of the combinatorial tolerances.
    row_scale: f64,
    /// Largest `|ξ|` over `P` (its vertices).
    size: f64,
    /// The octahedral solver's tables, built on the first solve.
    octa: OnceLock<Octa>,
}

/// The X drive's wheel angles, degrees.
const XDRIVE_DEGREES: [f64; 4] = [45.0, 135.0, 225.0, 315.0];

/// The row of an omniwheel at angle `a` (radians) at distance 1, driving
/// tangentially: `m = (−sin a, cos a, 1)` (docs/MATH.md §1 and §11.1).
#[must_use]
pub fn omni_row(a: f64) -> [f64; 3] {
    let (s, c) = a.sin_cos();
    [-s, c, 1.0]
}

impl Layout {
    /// The kiwi (three omniwheels at 0°, 120°, 240°), today's model: the
    /// default everywhere.
    #[must_use]
    pub fn kiwi() -> Layout {
        static KIWI: std::sync::OnceLock<Layout> = std::sync::OnceLock::new();
        KIWI.get_or_init(|| {
            let rows = crate::model::WHEEL_ANGLES.map(omni_row).to_vec();
            Layout::build(LayoutSpec::Kiwi, rows).expect("the kiwi is a layout")
        })
        .clone()
    }

    /// Four omniwheels at 45°, 135°, 225°, 315° (the X drive):
    /// `P = {|ω| + (|ux| + |uy|)/√2 ≤ 1}`.
    #[must_use]
    pub fn xdrive() -> Layout {
        let rows = XDRIVE_DEGREES.iter().map(|d| omni_row(d.to_radians())).collect();
        Layout::build(LayoutSpec::XDrive, rows).expect("the X drive is a layout")
    }

    /// Four mecanum wheels with centres at `(±a, ±b)` and 45° rollers, rows
    /// (front-left, front-right, rear-left, rear-right)
    /// `(1, −1, −k)`, `(1, 1, k)`, `(1, 1, −k)`, `(1, −1, k)` with `k = a + b`:
    /// `P = {|ux| + |uy| + k|ω| ≤ 1}` (docs/MATH.md §11.1). `a`, `b` finite,
    /// non-negative, `a + b > 0`.
    pub fn mecanum(a: f64, b: f64) -> Result<Layout> {
        for (name, v) in [("a", a), ("b", b)] {
            if !v.is_finite() {
                return Err(LayoutError::BadParameter {
                    name,
                    value: v,
                    why: "a mecanum half-wheelbase must be finite",
                }
                .into());
            }
            if v < 0.0 {
                return Err(LayoutError::BadParameter {
                    name,
                    value: v,
                    why: "a mecanum half-wheelbase must be non-negative",
                }
                .into());
            }
        }
        let k = a + b;
        if !(k > 0.0) {
            return Err(LayoutError::BadParameter {
                name: "a + b",
                value: k,
                why: "must be positive (wheels all at the centre cannot turn the base)",
            }
            .into());
        }
        let rows = vec![[1.0, -1.0, -k], [1.0, 1.0, k], [1.0, 1.0, -k], [1.0, -1.0, k]];
        Layout::build(LayoutSpec::Mecanum { a, b }, rows)
    }

    /// Omniwheels at the given angles (degrees from the body x axis) at
    /// distance 1, each driving tangentially: row `(−sin a, cos a, 1)`.
    /// `omni(&[0.0, 120.0, 240.0])` is the kiwi's polytope (and is solved as
    /// the kiwi).
    pub fn omni(degrees: &[f64]) -> Result<Layout> {
        for (i, &d) in degrees.iter().enumerate() {
            if !d.is_finite() {
                return Err(
                    LayoutError::NonFinite { wheel: i + 1, entry: "angle", value: d }.into()
                );
            }
        }
        let rows = degrees.iter().map(|d| omni_row(d.to_radians())).collect();
        Layout::build(LayoutSpec::Omni { degrees: degrees.to_vec() }, rows)
    }

    /// A layout from its rows `m_i = (m_x, m_y, m_ω)`: wheel `i` bounds
    /// `|m_i · ξ| ≤ 1`. For a wheel at body point `c` whose rim drives along
    /// the unit vector `d` (rollers at angle `γ` to the rim, so the wheel
    /// measures the velocity of `c` along `e`, `e` the unit vector normal to
    /// the rollers, `e·d = cos γ`), in model units (lengths in the unit `L`,
    /// rim speeds in their bound): `m = (e_x, e_y, (c × e)/L)/cos γ`
    /// (docs/MATH.md §11.1); [`crate::Robot::layout`] computes these rows
    /// from wheels given in metres.
    pub fn rows(rows: &[[f64; 3]]) -> Result<Layout> {
        Layout::build(LayoutSpec::Rows { rows: rows.to_vec() }, rows.to_vec())
    }

    /// The layout a [`LayoutSpec`] names.
    pub fn from_spec(spec: &LayoutSpec) -> Result<Layout> {
        match spec {
            LayoutSpec::Kiwi => Ok(Layout::kiwi()),
            LayoutSpec::XDrive => Ok(Layout::xdrive()),
            LayoutSpec::Mecanum { a, b } => Layout::mecanum(*a, *b),
            LayoutSpec::Omni { degrees } => Layout::omni(degrees),
            LayoutSpec::Rows { rows } => Layout::rows(rows),
        }
    }

    fn build(spec: LayoutSpec, rows: Vec<[f64; 3]>) -> Result<Layout> {
        let n = rows.len();
        if n < MIN_WHEELS {
            return Err(LayoutError::TooFewWheels { wheels: n, min: MIN_WHEELS }.into());
        }
        if n > MAX_WHEELS {
            return Err(LayoutError::TooManyWheels { wheels: n, max: MAX_WHEELS }.into());
        }
        for (i, r) in rows.iter().enumerate() {
            for (k, name) in ["ux", "uy", "omega"].into_iter().enumerate() {
                if !r[k].is_finite() {
                    return Err(
                        LayoutError::NonFinite { wheel: i + 1, entry: name, value: r[k] }.into()
                    );
                }
            }
            if r.iter().all(|&v| v == 0.0) {
                return Err(LayoutError::ZeroRow { wheel: i + 1 }.into());
            }
        }
        let row_scale = rows.iter().map(norm3).fold(0.0, f64::max);
        rank_check(&rows, row_scale)?;
        let vertices = enumerate_vertices(&rows);
        let size = vertices.iter().map(norm3).fold(0.0, f64::max);
        let active = |v: &[f64; 3]| -> Vec<(usize, f64)> {
            rows.iter()
                .enumerate()
                .filter_map(|(i, r)| {
                    let s = dot3(r, v);
                    (s.abs() >= 1.0 - COMBINATORIAL_TOL).then_some((i, s.signum()))
                })
                .collect()
        };
        let act: Vec<Vec<(usize, f64)>> = vertices.iter().map(active).collect();
        let facets = facets_of(&rows, &vertices, &act);
        let edges = edges_of(&vertices, &facets);
        let translations = translations_of(&vertices, &edges, size);
        let class = classify(&vertices, size);
        let symmetries = find_symmetries(&rows, row_scale);
        let data = LayoutData {
            spec,
            rows,
            vertices,
            edges,
            facets,
            translations,
            class,
            symmetries,
            row_scale,
            size,
            octa: OnceLock::new(),
        };
        let mut layout = Layout { inner: Arc::new(data) };
        if layout.same_polytope_as_kiwi() {
            Arc::get_mut(&mut layout.inner).expect("fresh").class = LayoutClass::Kiwi;
        }
        Ok(layout)
    }

    /// True when `P` is the kiwi's polytope (vertices equal within
    /// [`COMBINATORIAL_TOL`]).
    fn same_polytope_as_kiwi(&self) -> bool {
        let kiwi_vertices = enumerate_vertices(&crate::model::WHEEL_ANGLES.map(omni_row));
        let tol = COMBINATORIAL_TOL * 4.0;
        self.inner.vertices.len() == kiwi_vertices.len()
            && kiwi_vertices.iter().all(|k| {
                self.inner.vertices.iter().any(|v| (0..3).all(|c| (v[c] - k[c]).abs() < tol))
            })
    }

    /// How the layout was given.
    #[must_use]
    pub fn spec(&self) -> &LayoutSpec {
        &self.inner.spec
    }

    /// The number of wheels `n` (rows of `M`).
    #[must_use]
    pub fn wheels(&self) -> usize {
        self.inner.rows.len()
    }

    /// The rows `m_i` of `M`.
    #[must_use]
    pub fn rows_of_m(&self) -> &[[f64; 3]] {
        &self.inner.rows
    }

    /// The vertices of `P` (body twists `(ux, uy, ω)`).
    #[must_use]
    pub fn vertices(&self) -> &[[f64; 3]] {
        &self.inner.vertices
    }

    /// The edges of `P`, as pairs of vertex indices.
    #[must_use]
    pub fn edges(&self) -> &[[usize; 2]] {
        &self.inner.edges
    }

    /// The facets of `P` (one per wheel and sign that bounds `P` in a face).
    #[must_use]
    pub fn facets(&self) -> &[Facet] {
        &self.inner.facets
    }

    /// The translations where edges of `P` cross `ω = 0`, and the vertices
    /// with `ω = 0` (docs/MATH.md §11.2): the vertices of the polygon
    /// `P ∩ {ω = 0}`.
    #[must_use]
    pub fn translations(&self) -> &[Translation] {
        &self.inner.translations
    }

    /// The polytope's class (which solver answers it).
    #[must_use]
    pub fn class(&self) -> LayoutClass {
        self.inner.class
    }

    /// The octahedral solver's data and tables (docs/MATH.md §11.4), built
    /// once per layout; `None` unless the class is octahedral.
    pub(crate) fn octa(&self) -> Option<&Octa> {
        let LayoutClass::Octahedral { spin, translations: [a, b] } = self.inner.class else {
            return None;
        };
        Some(self.inner.octa.get_or_init(|| Octa::new(spin, a, b)))
    }

    /// True when this layout is solved as the kiwi.
    #[must_use]
    pub fn is_kiwi(&self) -> bool {
        self.inner.class == LayoutClass::Kiwi
    }

    /// The symmetry group's elements (docs/MATH.md §11.3), the identity first.
    /// Time reversal is a symmetry of every layout besides these (`P = −P`).
    #[must_use]
    pub fn symmetries(&self) -> &[LayoutSym] {
        &self.inner.symmetries
    }

    /// Largest `|ξ|` over `P`.
    #[must_use]
    pub fn size(&self) -> f64 {
        self.inner.size
    }

    /// The wheel speeds `Mξ` of a body twist.
    #[must_use]
    pub fn wheel_speeds_of(&self, t: &Twist) -> Vec<f64> {
        self.inner.rows.iter().map(|r| r[0] * t.ux + r[1] * t.uy + r[2] * t.omega).collect()
    }

    /// The wheel speeds of a segment, one per wheel: for the kiwi its
    /// controls, for other layouts `Mξ` of its twist.
    #[must_use]
    pub fn wheel_speeds(&self, s: &Segment) -> Vec<f64> {
        if self.is_kiwi() && matches!(self.inner.spec, LayoutSpec::Kiwi) {
            return s.controls().to_vec();
        }
        self.wheel_speeds_of(&s.twist())
    }

    /// The largest `|m_i · ξ|` (1 on the boundary of `P`).
    #[must_use]
    pub fn gauge(&self, t: &Twist) -> f64 {
        self.wheel_speeds_of(t).iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    /// The support function `h_P(η) = max_{ξ∈P} ⟨η, ξ⟩` and a vertex attaining it.
    #[must_use]
    pub fn support(&self, eta: &[f64; 3]) -> (f64, usize) {
        let mut best = (f64::NEG_INFINITY, 0);
        for (i, v) in self.inner.vertices.iter().enumerate() {
            let s = dot3(eta, v);
            if s > best.0 {
                best = (s, i);
            }
        }
        best
    }

    /// The first-order time of a goal (docs/MATH.md §11.6): the gauge of `P`
    /// at `q` read as a twist, `max_i |m_i · (x, y, θ)|`, the time of the
    /// linearised problem and the limit of `T(s·q)/s` as `s → 0`.
    #[must_use]
    pub fn first_order_time(&self, q: &Pose) -> f64 {
        self.gauge(&Twist { ux: q.x, uy: q.y, omega: q.theta })
    }

    /// The fastest pure spin rate `max |ω|` over `P`.
    #[must_use]
    pub fn max_spin(&self) -> f64 {
        self.inner.vertices.iter().fold(0.0, |m, v| m.max(v[2].abs()))
    }

    /// The fastest linear speed `max |u|` over `P`.
    #[must_use]
    pub fn max_speed(&self) -> f64 {
        self.inner.vertices.iter().fold(0.0, |m, v| m.max(v[0].hypot(v[1])))
    }

    /// The element of the symmetry group taking goal `g` to its canonical
    /// form (the smallest key `(polar angle, heading)` over the group's
    /// images, polar angles in `[0, 2π)`), and that form.
    #[must_use]
    pub fn canonicalize(&self, g: &Pose) -> (LayoutSym, Pose) {
        let key = |p: &Pose| {
            let a = p.y.atan2(p.x).rem_euclid(TAU);
            // Angles within rounding of 2π are 0.
            let a = if a > TAU - 1e-12 { 0.0 } else { a };
            (a, p.theta)
        };
        let mut best = (self.inner.symmetries[0].clone(), *g);
        let mut best_key = key(g);
        for s in &self.inner.symmetries[1..] {
            let c = s.apply_goal(g);
            let k = key(&c);
            if k.0 < best_key.0 - 1e-12 || ((k.0 - best_key.0).abs() <= 1e-12 && k.1 < best_key.1) {
                best = (s.clone(), c);
                best_key = k;
            }
        }
        best
    }

    /// `max_i |m_i|`, the scale of the rows.
    #[must_use]
    pub fn row_scale(&self) -> f64 {
        self.inner.row_scale
    }
}

fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm3(a: &[f64; 3]) -> f64 {
    dot3(a, a).sqrt()
}

fn cross3(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn det3(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> f64 {
    dot3(a, &cross3(b, c))
}

/// `Ok` when `M` has rank 3, else [`LayoutError::Unbounded`] with a twist no
/// row bounds.
fn rank_check(rows: &[[f64; 3]], scale: f64) -> Result<()> {
    let unit: Vec<[f64; 3]> = rows
        .iter()
        .map(|r| {
            let n = norm3(r);
            [r[0] / n, r[1] / n, r[2] / n]
        })
        .collect();
    let mut best = 0.0f64;
    for i in 0..unit.len() {
        for j in i + 1..unit.len() {
            for k in j + 1..unit.len() {
                best = best.max(det3(&unit[i], &unit[j], &unit[k]).abs());
            }
        }
    }
    if best > RANK_TOL {
        return Ok(());
    }
    // Rank 1 or 2: a direction orthogonal to every row.
    let mut far = (0.0, [0.0; 3]);
    for i in 0..unit.len() {
        for j in i + 1..unit.len() {
            let c = cross3(&unit[i], &unit[j]);
            let n = norm3(&c);
            if n > far.0 {
                far = (n, c);
            }
        }
    }
    let (rank, direction) = if far.0 > RANK_TOL {
        let c = far.1;
        let n = norm3(&c);
        (2, [c[0] / n, c[1] / n, c[2] / n])
    } else {
        // Rank 1: any direction orthogonal to the first row.
        let r = unit[0];
        let other = if r[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
        let c = cross3(&r, &other);
        let n = norm3(&c);
        (1, [c[0] / n, c[1] / n, c[2] / n])
    };
    let _ = scale;
    Err(LayoutError::Unbounded { rank, direction }.into())
}

/// The vertices of `P`: every point where three independent constraint
/// planes `m_i·ξ = ±1` meet and no constraint is violated, merged within
/// [`COMBINATORIAL_TOL`].
fn enumerate_vertices(rows: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let n = rows.len();
    let mut out: Vec<[f64; 3]> = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let (a, b, c) = (&rows[i], &rows[j], &rows[k]);
                let det = det3(a, b, c);
                if det.abs() <= RANK_TOL * norm3(a) * norm3(b) * norm3(c) {
                    continue;
                }
                for signs in 0..8u32 {
                    let s = [0, 1, 2].map(|q| if signs >> q & 1 == 1 { -1.0 } else { 1.0 });
                    // Cramer: x = (s_a (b×c) + s_b (c×a) + s_c (a×b)) / det.
                    let (bc, ca, ab) = (cross3(b, c), cross3(c, a), cross3(a, b));
                    let x = [0, 1, 2].map(|q| (s[0] * bc[q] + s[1] * ca[q] + s[2] * ab[q]) / det);
                    if rows.iter().any(|r| dot3(r, &x).abs() > 1.0 + COMBINATORIAL_TOL) {
                        continue;
                    }
                    let scale = norm3(&x).max(1.0);
                    let tol = COMBINATORIAL_TOL * scale;
                    if !out.iter().any(|v| (0..3).all(|q| (v[q] - x[q]).abs() < tol)) {
                        out.push(x);
                    }
                }
            }
        }
    }
    // A fixed order (by ω, then angle) so that layouts built from the same
    // rows agree vertex for vertex.
    out.sort_by(|a, b| b[2].total_cmp(&a[2]).then(a[1].atan2(a[0]).total_cmp(&b[1].atan2(b[0]))));
    out
}

/// The facets: for each wheel and sign, the vertices on its plane, when they
/// span a 2-D face (at least three, not collinear); duplicate planes (two
/// wheels with the same row) give one facet.
fn facets_of(rows: &[[f64; 3]], vertices: &[[f64; 3]], act: &[Vec<(usize, f64)>]) -> Vec<Facet> {
    let mut out: Vec<Facet> = Vec::new();
    for (w, r) in rows.iter().enumerate() {
        for sign in [1.0, -1.0] {
            let on: Vec<usize> = (0..vertices.len())
                .filter(|&v| act[v].iter().any(|&(i, s)| i == w && s == sign))
                .collect();
            if on.len() < 3 || out.iter().any(|f| f.vertices_sorted() == on) {
                continue;
            }
            // Not collinear: some three span an area.
            let p0 = vertices[on[0]];
            let mut area = 0.0f64;
            for &a in &on[1..] {
                for &b in &on[1..] {
                    let d1 = [0, 1, 2].map(|q| vertices[a][q] - p0[q]);
                    let d2 = [0, 1, 2].map(|q| vertices[b][q] - p0[q]);
                    area = area.max(norm3(&cross3(&d1, &d2)));
                }
            }
            if area < COMBINATORIAL_TOL {
                continue;
            }
            // Order the vertices around the facet's centre, in its plane.
            let n = [r[0] * sign, r[1] * sign, r[2] * sign];
            let cen = on
                .iter()
                .fold([0.0; 3], |c, &v| [0, 1, 2].map(|q| c[q] + vertices[v][q] / on.len() as f64));
            let e1 = {
                let d = [0, 1, 2].map(|q| vertices[on[0]][q] - cen[q]);
                let l = norm3(&d);
                [d[0] / l, d[1] / l, d[2] / l]
            };
            let e2 = cross3(&n, &e1);
            let mut ordered = on.clone();
            ordered.sort_by(|&a, &b| {
                let ang = |v: usize| {
                    let d = [0, 1, 2].map(|q| vertices[v][q] - cen[q]);
                    dot3(&d, &e2).atan2(dot3(&d, &e1))
                };
                ang(a).total_cmp(&ang(b))
            });
            out.push(Facet { wheel: w, sign, vertices: ordered });
        }
    }
    out
}

impl Facet {
    fn vertices_sorted(&self) -> Vec<usize> {
        let mut v = self.vertices.clone();
        v.sort_unstable();
        v
    }
}

/// The edges: consecutive vertices around each facet (each edge lies on two facets).
fn edges_of(vertices: &[[f64; 3]], facets: &[Facet]) -> Vec<[usize; 2]> {
    let mut out: Vec<[usize; 2]> = Vec::new();
    for f in facets {
        let k = f.vertices.len();
        for i in 0..k {
            let (a, b) = (f.vertices[i], f.vertices[(i + 1) % k]);
            let e = [a.min(b), a.max(b)];
            if !out.contains(&e) {
                out.push(e);
            }
        }
    }
    let _ = vertices;
    out.sort_unstable();
    out
}

/// The vertices of `P ∩ {ω = 0}`: vertices with `ω = 0` and the points where
/// an edge's ends have `ω` of opposite signs.
fn translations_of(vertices: &[[f64; 3]], edges: &[[usize; 2]], size: f64) -> Vec<Translation> {
    let tol = COMBINATORIAL_TOL * size.max(1.0);
    let mut out = Vec::new();
    for (i, v) in vertices.iter().enumerate() {
        if v[2].abs() < tol {
            out.push(Translation { u: [v[0], v[1]], ends: [i, i] });
        }
    }
    for &[a, b] in edges {
        let (wa, wb) = (vertices[a][2], vertices[b][2]);
        if wa.abs() < tol || wb.abs() < tol || wa.signum() == wb.signum() {
            continue;
        }
        let t = wa / (wa - wb);
        let u = [0, 1].map(|q| vertices[a][q] + t * (vertices[b][q] - vertices[a][q]));
        out.push(Translation { u, ends: [a, b] });
    }
    out
}

/// The class of `P` from its vertices.
fn classify(vertices: &[[f64; 3]], size: f64) -> LayoutClass {
    let tol = COMBINATORIAL_TOL * size.max(1.0);
    if vertices.len() != 6 {
        return LayoutClass::General;
    }
    let spins: Vec<&[f64; 3]> =
        vertices.iter().filter(|v| v[0].abs() < tol && v[1].abs() < tol).collect();
    let trans: Vec<&[f64; 3]> = vertices.iter().filter(|v| v[2].abs() < tol).collect();
    if spins.len() != 2 || trans.len() != 4 {
        return LayoutClass::General;
    }
    let spin = spins[0][2].abs();
    let a = [trans[0][0], trans[0][1]];
    // b: a translation vertex that is not ±a.
    let b = trans.iter().map(|t| [t[0], t[1]]).find(|t| {
        ((t[0] - a[0]).abs() + (t[1] - a[1]).abs()) > tol
            && ((t[0] + a[0]).abs() + (t[1] + a[1]).abs()) > tol
    });
    match b {
        Some(b) => LayoutClass::Octahedral { spin, translations: [a, b] },
        None => LayoutClass::General,
    }
}

/// The symmetry group: plane rotations (ω kept) and reflections (ω negated)
/// that map the set of signed rows `{±m_i}` onto itself, each with its
/// signed wheel permutation. Candidates come from mapping the row with the
/// largest linear part onto each signed row; the identity is first.
fn find_symmetries(rows: &[[f64; 3]], scale: f64) -> Vec<LayoutSym> {
    let tol = SYMMETRY_TOL * scale.max(1.0);
    let pivot = (0..rows.len())
        .max_by(|&a, &b| rows[a][0].hypot(rows[a][1]).total_cmp(&rows[b][0].hypot(rows[b][1])))
        .expect("at least three rows");
    let pr = rows[pivot];
    let pa = pr[1].atan2(pr[0]);
    let mut out: Vec<LayoutSym> = Vec::new();
    for reflect in [false, true] {
        for (j, r) in rows.iter().enumerate() {
            for s in [1.0, -1.0] {
                let t = [r[0] * s, r[1] * s, r[2] * s];
                // The ω part must map: kept by rotations, negated by reflections.
                let want_w = if reflect { -pr[2] } else { pr[2] };
                if (t[2] - want_w).abs() > tol
                    || (t[0].hypot(t[1]) - pr[0].hypot(pr[1])).abs() > tol
                {
                    continue;
                }
                let ta = t[1].atan2(t[0]);
                // Rotation by (ta − pa); reflection R(angle)·diag(1, −1) maps
                // direction pa to angle − pa.
                let angle = if reflect { ta + pa } else { ta - pa }.rem_euclid(TAU);
                let angle = if angle > TAU - 1e-12 { 0.0 } else { angle };
                let _ = j;
                let cand = LayoutSym { angle, reflect, perm: Vec::new(), sign: Vec::new() };
                if let Some(sym) = realise(rows, cand, tol) {
                    if !out
                        .iter()
                        .any(|o| o.reflect == sym.reflect && angle_close(o.angle, sym.angle))
                    {
                        out.push(sym);
                    }
                }
            }
        }
    }
    out.sort_by(|a, b| a.reflect.cmp(&b.reflect).then(a.angle.total_cmp(&b.angle)));
    if out.is_empty() || out[0].reflect || out[0].angle != 0.0 {
        // Rounding can put the identity's angle a hair off 0: put it first, exactly.
        out.retain(|s| s.reflect || !angle_close(s.angle, 0.0));
        let n = rows.len();
        out.insert(
            0,
            LayoutSym { angle: 0.0, reflect: false, perm: (0..n).collect(), sign: vec![1.0; n] },
        );
    }
    out
}

fn angle_close(a: f64, b: f64) -> bool {
    let d = (a - b).rem_euclid(TAU);
    !(1e-9..=TAU - 1e-9).contains(&d)
}

/// The signed wheel permutation of a candidate plane map, if it maps every
/// row onto a signed row.
fn realise(rows: &[[f64; 3]], mut s: LayoutSym, tol: f64) -> Option<LayoutSym> {
    let mut perm = Vec::with_capacity(rows.len());
    let mut sign = Vec::with_capacity(rows.len());
    for r in rows {
        let t = s.apply_twist(&Twist { ux: r[0], uy: r[1], omega: r[2] });
        let img = [t.ux, t.uy, t.omega];
        let hit = rows.iter().enumerate().find_map(|(j, q)| {
            [1.0, -1.0]
                .into_iter()
                .find_map(|sg| (0..3).all(|c| (img[c] - sg * q[c]).abs() <= tol).then_some((j, sg)))
        })?;
        perm.push(hit.0);
        sign.push(hit.1);
    }
    s.perm = perm;
    s.sign = sign;
    Some(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn kiwi_polytope() {
        let k = Layout::kiwi();
        assert!(k.is_kiwi());
        assert_eq!(k.vertices().len(), 8);
        assert_eq!(k.edges().len(), 12);
        assert_eq!(k.facets().len(), 6);
        // Six translations at 2/√3 (the S segments), no translation vertex.
        assert_eq!(k.translations().len(), 6);
        for t in k.translations() {
            assert!((t.u[0].hypot(t.u[1]) - 2.0 / 3f64.sqrt()).abs() < 1e-12);
        }
        // D3: three rotations, three reflections.
        assert_eq!(k.symmetries().len(), 6);
        assert!(Layout::omni(&[0.0, 120.0, 240.0]).unwrap().is_kiwi());
        assert!(!Layout::omni(&[0.0, 120.0, 250.0]).unwrap().is_kiwi());
    }

    #[test]
    fn octahedral_layouts() {
        let x = Layout::xdrive();
        match x.class() {
            LayoutClass::Octahedral { spin, translations } => {
                assert!((spin - 1.0).abs() < 1e-12);
                for t in translations {
                    assert!((t[0].hypot(t[1]) - 2f64.sqrt()).abs() < 1e-12);
                }
            }
            c => panic!("{c:?}"),
        }
        assert_eq!(x.edges().len(), 12);
        assert_eq!(x.facets().len(), 8);
        // D4: four rotations and four reflections.
        assert_eq!(x.symmetries().len(), 8);
        let m = Layout::mecanum(0.5, 0.4).unwrap();
        match m.class() {
            LayoutClass::Octahedral { spin, .. } => assert!((spin - 1.0 / 0.9).abs() < 1e-12),
            c => panic!("{c:?}"),
        }
        assert_eq!(m.symmetries().len(), 8);
    }

    #[test]
    fn general_layout_60_135_225_300() {
        let l = Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap();
        assert_eq!(l.class(), LayoutClass::General);
        assert_eq!(l.vertices().len(), 8);
        // Two spins, six off-centre rotations, no translation vertex.
        assert_eq!(l.vertices().iter().filter(|v| v[0].hypot(v[1]) < 1e-12).count(), 2);
        assert!(l.vertices().iter().all(|v| v[2].abs() > 1e-3));
        // Eight singular translations (P ∩ {ω = 0} is an octagon), the
        // fastest ±(0, √2), then ±(2/√3, 0).
        assert_eq!(l.translations().len(), 8);
        let mut speeds: Vec<f64> = l.translations().iter().map(|t| t.u[0].hypot(t.u[1])).collect();
        speeds.sort_by(f64::total_cmp);
        assert!((speeds[7] - 2f64.sqrt()).abs() < 1e-9, "{speeds:?}");
        assert!((speeds[5] - 2.0 / 3f64.sqrt()).abs() < 1e-9, "{speeds:?}");
        // Only the mirror y → −y (ω negated) and the identity.
        assert_eq!(l.symmetries().len(), 2, "{:?}", l.symmetries());
        // Euler: V − E + F = 2.
        let (v, e, f) = (l.vertices().len(), l.edges().len(), l.facets().len());
        assert_eq!(v + f, e + 2, "{v} {e} {f}");
    }

    #[test]
    fn every_symmetry_maps_the_polytope() {
        for l in [
            Layout::kiwi(),
            Layout::xdrive(),
            Layout::mecanum(0.5, 0.4).unwrap(),
            Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap(),
            Layout::omni(&[0.0, 72.0, 144.0, 216.0, 288.0]).unwrap(),
        ] {
            for s in l.symmetries() {
                for v in l.vertices() {
                    let t = s.apply_twist(&Twist { ux: v[0], uy: v[1], omega: v[2] });
                    assert!((l.gauge(&t) - 1.0).abs() < 1e-9, "{:?} {s:?}", l.spec());
                    let back = s.invert_twist(&t);
                    assert!((back.ux - v[0]).abs() + (back.uy - v[1]).abs() < 1e-12);
                }
            }
        }
        assert_eq!(Layout::omni(&[0.0, 72.0, 144.0, 216.0, 288.0]).unwrap().symmetries().len(), 10);
    }

    #[test]
    fn bad_rows_are_typed_errors() {
        let e = |r: Result<Layout>| match r {
            Err(crate::Error::InvalidLayout(e)) => e,
            other => panic!("{other:?}"),
        };
        assert!(matches!(e(Layout::rows(&[[1.0, 0.0, 0.0]; 2])), LayoutError::TooFewWheels { .. }));
        assert!(matches!(
            e(Layout::rows(&[[1.0, 0.0, 0.0]; 17])),
            LayoutError::TooManyWheels { wheels: 17, .. }
        ));
        assert!(matches!(
            e(Layout::rows(&[[1.0, 0.0, 0.0], [0.0, f64::NAN, 0.0], [0.0, 0.0, 1.0]])),
            LayoutError::NonFinite { wheel: 2, .. }
        ));
        assert!(matches!(
            e(Layout::rows(&[[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])),
            LayoutError::ZeroRow { wheel: 2 }
        ));
        // Every wheel at the same angle: ω and the radial translation are free.
        match e(Layout::omni(&[30.0, 30.0, 30.0])) {
            LayoutError::Unbounded { rank, .. } => assert_eq!(rank, 1),
            other => panic!("{other:?}"),
        }
        // Two rows only in span: rank 2.
        match e(Layout::rows(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]])) {
            LayoutError::Unbounded { rank, direction } => {
                assert_eq!(rank, 2);
                assert!((direction[2].abs() - 1.0).abs() < 1e-12);
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(e(Layout::mecanum(-0.1, 0.4)), LayoutError::BadParameter { .. }));
        assert!(matches!(e(Layout::mecanum(0.0, 0.0)), LayoutError::BadParameter { .. }));
        assert!(matches!(
            e(Layout::omni(&[0.0, f64::INFINITY, 1.0])),
            LayoutError::NonFinite { .. }
        ));
        let msg = Layout::omni(&[30.0, 30.0, 30.0]).unwrap_err().to_string();
        assert!(msg.contains("unbounded"), "{msg}");
    }

    #[test]
    fn canonical_goals_are_images() {
        let l = Layout::xdrive();
        let g = Pose::new(-1.3, 0.4, 0.7);
        let (s, c) = l.canonicalize(&g);
        assert!(s.apply_goal(&g).distance(&c) < 1e-12);
        let a = c.y.atan2(c.x);
        assert!((0.0..=PI / 4.0 + 1e-12).contains(&a), "{a}");
        let spec = LayoutSpec::Mecanum { a: 0.5, b: 0.4 };
        assert_eq!(Layout::from_spec(&spec).unwrap().spec(), &spec);
    }
}
