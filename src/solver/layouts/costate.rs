//! The costate that certifies a trajectory of any layout as an extremal of
//! the maximum principle (docs/MATH.md §11.2).
//!
//! Along a trajectory from the identity the world-frame costate of the
//! position `μ` is constant and that of the heading is
//! `λ_θ(t) = λ_θ(0) + μ × p(t)`, so the Hamiltonian of segment `k` at time `t`,
//! `H = ⟨μ, R(ψ(t)) u_k⟩ + λ_θ(t)·ω_k`, is *linear* in `c = (μ_x, μ_y, λ_θ(0))`.
//! Requiring `H = 1` at both ends of every segment gives a linear system; its
//! least-squares solution is the candidate costate, and the trajectory is
//! certified when every segment's twist is a support point of `P` for the
//! body costate `η(t) = (R(−ψ)μ, λ_θ(t))` all along it.

use crate::layout::Layout;
use crate::model::{wrap_angle, Pose, Segment};
use crate::trajectory::SwitchingLine;

/// Samples per segment (besides its ends) at which the support condition is checked.
pub const CHECK_SAMPLES: usize = 16;
/// Segments shorter than this fraction of the trajectory are left out of the
/// costate's equations.
pub const NEGLIGIBLE: f64 = 1e-9;
/// A costate whose position part is below this (relative to `|λ_θ|`) is the
/// spin's "line at infinity": no switching line.
pub const LINE_AT_INFINITY: f64 = 1e-12;

/// A trajectory's costate and how well it certifies it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Certificate {
    /// The world-frame costate of the position, `μ` (constant).
    pub mu: [f64; 2],
    /// The heading costate at the start, `λ_θ(0)`.
    pub lambda_theta: f64,
    /// The largest violation found, over the checked times, of
    /// `h_P(η) = ⟨η, ξ_k⟩ = 1` (0 for an exact extremal).
    pub gap: f64,
}

impl Certificate {
    /// The switching line `(θ0, y0)` of docs/MATH.md §4 and §11.2 (the line
    /// where `λ_θ` vanishes, its direction opposite `μ`); `None` for a spin's
    /// costate (`μ = 0`).
    #[must_use]
    pub fn line(&self) -> Option<SwitchingLine> {
        let k = self.mu[0].hypot(self.mu[1]);
        if !(k > LINE_AT_INFINITY * self.lambda_theta.abs()) {
            return None;
        }
        let nu = self.mu[1].atan2(self.mu[0]);
        Some(SwitchingLine {
            theta0: wrap_angle(std::f64::consts::PI - nu),
            y0: -self.lambda_theta / k,
        })
    }

    /// The costate of a switching line (inverse of [`Certificate::line`]),
    /// with normalisation `k = |μ|` (so that `H = 1`, `k = 1/h_P` at the start).
    #[must_use]
    pub fn from_line(layout: &Layout, line: &SwitchingLine) -> Certificate {
        let (s, c) = line.theta0.sin_cos();
        // η at the start, unnormalised: (−cos θ0, sin θ0, −y0).
        let (h, _) = layout.support(&[-c, s, -line.y0]);
        let k = 1.0 / h;
        // μ in the start frame = R(−θ0)·(−k, 0).
        Certificate { mu: [-k * c, k * s], lambda_theta: -k * line.y0, gap: 0.0 }
    }
}

/// The poses at the start of each segment of `segs` (from the identity) and the end.
fn frames(segs: &[Segment]) -> Vec<Pose> {
    let mut out = Vec::with_capacity(segs.len() + 1);
    let mut p = Pose::IDENTITY;
    out.push(p);
    for s in segs {
        p = p.compose(&s.twist().exp(s.duration()));
        out.push(p);
    }
    out
}

/// `H`'s coefficients in `c = (μ_x, μ_y, λ_θ(0))` for twist `seg` at pose `f`.
fn h_row(seg: &Segment, f: &Pose) -> [f64; 3] {
    let t = seg.twist();
    let (s, c) = f.theta.sin_cos();
    let (wx, wy) = (c * t.ux - s * t.uy, s * t.ux + c * t.uy);
    [wx + t.omega * f.y, wy - t.omega * f.x, t.omega]
}

/// The body costate `η` at pose `f` for costate `c`.
fn eta(c: &[f64; 3], f: &Pose) -> [f64; 3] {
    let (s, co) = f.theta.sin_cos();
    let lt = c[2] + c[0] * f.y - c[1] * f.x;
    [co * c[0] + s * c[1], -s * c[0] + co * c[1], lt]
}

/// The costate that certifies `segs` (a trajectory from the identity) on
/// `layout`, by least squares on `H = 1` at every segment's ends, and the
/// largest violation of the support condition found (docs/MATH.md §11.2).
#[must_use]
pub fn certificate(layout: &Layout, segs: &[Segment]) -> Certificate {
    let fr = frames(segs);
    let mut ata = [[0.0; 3]; 3];
    let mut atb = [0.0; 3];
    let total: f64 = segs.iter().map(|s| s.duration()).sum();
    for (k, s) in segs.iter().enumerate() {
        // A vanishing segment fixes nothing (its control may be any point
        // of the face it touches); it is still checked below.
        if s.duration() < NEGLIGIBLE * total {
            continue;
        }
        for f in [&fr[k], &fr[k + 1]] {
            let r = h_row(s, f);
            for i in 0..3 {
                for j in 0..3 {
                    ata[i][j] += r[i] * r[j];
                }
                atb[i] += r[i];
            }
        }
    }
    // A small Tikhonov term picks the least-norm costate when the equations
    // leave a direction free (a lone spin: μ = 0).
    let tr = ata[0][0] + ata[1][1] + ata[2][2];
    for (i, row) in ata.iter_mut().enumerate() {
        row[i] += 1e-13 * tr.max(f64::MIN_POSITIVE);
    }
    let mut c = crate::solver::newton::solve3(ata, atb).unwrap_or([0.0; 3]);
    if segs.iter().all(|s| s.twist().omega == 0.0) {
        // Translations only: H fixes μ but not λ_θ(0); centre
        // λ_θ(t) = λ_θ(0) + μ × p(t) between the spins' bounds.
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for f in &fr {
            let m = c[0] * f.y - c[1] * f.x;
            lo = lo.min(m);
            hi = hi.max(m);
        }
        c[2] = -0.5 * (lo + hi);
    }
    let gap = support_gap(layout, segs, &c);
    Certificate { mu: [c[0], c[1]], lambda_theta: c[2], gap }
}

/// The largest violation of `h_P(η) = ⟨η, ξ_k⟩ = 1` over each segment's ends
/// and [`CHECK_SAMPLES`] interior times, for costate `c`.
#[must_use]
pub fn support_gap(layout: &Layout, segs: &[Segment], c: &[f64; 3]) -> f64 {
    let fr = frames(segs);
    let mut worst = 0.0f64;
    for (k, s) in segs.iter().enumerate() {
        let tw = s.twist();
        for q in 0..=CHECK_SAMPLES + 1 {
            let f = fr[k].compose(&tw.exp(s.duration() * q as f64 / (CHECK_SAMPLES + 1) as f64));
            let e = eta(c, &f);
            let h = e[0] * tw.ux + e[1] * tw.uy + e[2] * tw.omega;
            let (sup, _) = layout.support(&e);
            worst = worst.max((sup - h).abs()).max((h - 1.0).abs());
        }
    }
    worst
}
