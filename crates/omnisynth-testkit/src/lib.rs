//! Test helpers shared by every crate of the omnisynth workspace, written
//! independently of the library they check (this crate does not depend on
//! it): a seeded generator ([`Rng`]), an integrator of wheel-speed segments
//! from the model's kinematics (docs/MATH.md §1), and the reference goals
//! ([`oracle_rows`]).
//!
//! A dev-dependency only; nothing here is part of omnisynth's API.

use std::f64::consts::{PI, TAU};

/// SplitMix64: a tiny seeded generator, so that random tests are reproducible.
#[derive(Clone, Debug)]
pub struct Rng(pub u64);

impl Rng {
    /// A generator seeded with `seed`.
    #[must_use]
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n ≥ 1`; the modulo bias is irrelevant to tests).
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Log-uniform in `[lo, hi)` (`0 < lo < hi`).
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }

    /// A heading uniform in `[−π, π)`.
    pub fn heading(&mut self) -> f64 {
        self.range(-PI, PI)
    }

    /// A goal `(x, y, θ)` uniform in the disc `|p| ≤ r` (by area), heading
    /// uniform in `[−π, π)`.
    pub fn disc_goal(&mut self, r: f64) -> (f64, f64, f64) {
        let rad = r * self.unit().sqrt();
        let a = TAU * self.unit();
        (rad * a.cos(), rad * a.sin(), self.heading())
    }
}

/// [`Rng::unit`] on a bare state, for tests that keep the state in a `u64`.
pub fn unit(state: &mut u64) -> f64 {
    let mut r = Rng(*state);
    let u = r.unit();
    *state = r.0;
    u
}

/// `a − b` wrapped to `(−π, π]`.
#[must_use]
pub fn angle_diff(a: f64, b: f64) -> f64 {
    let mut d = (a - b) % TAU;
    if d > PI {
        d -= TAU;
    } else if d <= -PI {
        d += TAU;
    }
    d
}

/// Integrate wheel-speed segments `(controls, duration)` from `start` with
/// the world-frame kinematics of docs/MATH.md §1, written independently of
/// the library: each constant-control segment is a rotation about its
/// instantaneous centre (or a translation), composed in the world frame.
pub fn integrate_from(
    start: (f64, f64, f64),
    segments: impl IntoIterator<Item = ([f64; 3], f64)>,
) -> (f64, f64, f64) {
    let a = [0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0];
    let (mut x, mut y, mut th) = start;
    for (v, h) in segments {
        let omega = (v[0] + v[1] + v[2]) / 3.0;
        // World velocity at the segment's start.
        let vx: f64 = -(2.0 / 3.0) * (0..3).map(|i| (th + a[i]).sin() * v[i]).sum::<f64>();
        let vy: f64 = (2.0 / 3.0) * (0..3).map(|i| (th + a[i]).cos() * v[i]).sum::<f64>();
        if omega.abs() < 1e-12 {
            x += vx * h;
            y += vy * h;
        } else {
            // The centre of rotation: c = p + (−vy, vx)/ω.
            let cx = x - vy / omega;
            let cy = y + vx / omega;
            let (s2, c2) = (omega * h).sin_cos();
            let (dx, dy) = (x - cx, y - cy);
            x = cx + c2 * dx - s2 * dy;
            y = cy + s2 * dx + c2 * dy;
            th += omega * h;
        }
    }
    (x, y, th)
}

/// [`integrate_from`] the identity.
pub fn integrate(segments: impl IntoIterator<Item = ([f64; 3], f64)>) -> (f64, f64, f64) {
    integrate_from((0.0, 0.0, 0.0), segments)
}

/// [`integrate`] in a form that keeps its relative precision for tiny
/// segments: the displacement of a constant world velocity `v` turning at
/// `ω` for `h` is `S·v + C·J v` with `S = sin(ωh)/ω` and
/// `C = 2 sin²(ωh/2)/ω` (no instantaneous centre, whose distance of 4 would
/// swamp a displacement of 1e-12).
pub fn integrate_relative(segments: impl IntoIterator<Item = ([f64; 3], f64)>) -> (f64, f64, f64) {
    let a = [0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0];
    let (mut x, mut y, mut th) = (0.0f64, 0.0f64, 0.0f64);
    for (v, h) in segments {
        let omega = (v[0] + v[1] + v[2]) / 3.0;
        let vx: f64 = -(2.0 / 3.0) * (0..3).map(|i| (th + a[i]).sin() * v[i]).sum::<f64>();
        let vy: f64 = (2.0 / 3.0) * (0..3).map(|i| (th + a[i]).cos() * v[i]).sum::<f64>();
        let (sf, cf) = if omega == 0.0 {
            (h, 0.0)
        } else {
            let half = (0.5 * omega * h).sin();
            ((omega * h).sin() / omega, 2.0 * half * half / omega)
        };
        x += sf * vx - cf * vy;
        y += sf * vy + cf * vx;
        th += omega * h;
    }
    (x, y, th)
}

/// `a − b` wrapped to `(−π, π]`, exact for small differences.
#[must_use]
pub fn angle_gap(a: f64, b: f64) -> f64 {
    let d = a - b;
    if d > -PI && d <= PI {
        d
    } else {
        angle_diff(a, b)
    }
}

/// Integrate body twists `((v_x, v_y, ω), duration)` — velocities in the
/// moving body frame, turn rate about +z — from `start = (x, y, yaw)`, each
/// held constant for its duration: a rotation about its instantaneous centre
/// (or a translation), composed in the world frame. The twists of velocity
/// commands (`base_link`, REP 103) integrate back to the robot's path this way.
pub fn integrate_twists(
    start: (f64, f64, f64),
    twists: impl IntoIterator<Item = ((f64, f64, f64), f64)>,
) -> (f64, f64, f64) {
    let (mut x, mut y, mut yaw) = start;
    for ((bx, by, omega), h) in twists {
        let (s, c) = yaw.sin_cos();
        // World velocity at the start of the hold.
        let (vx, vy) = (c * bx - s * by, s * bx + c * by);
        if omega.abs() < 1e-12 {
            x += vx * h;
            y += vy * h;
        } else {
            let (cx, cy) = (x - vy / omega, y + vx / omega);
            let (s2, c2) = (omega * h).sin_cos();
            let (dx, dy) = (x - cx, y - cy);
            x = cx + c2 * dx - s2 * dy;
            y = cy + s2 * dx + c2 * dy;
            yaw += omega * h;
        }
    }
    (x, y, yaw)
}

/// One reference goal of `tests/data/oracle_vectors.csv`: the best time an
/// independent optimiser found from the identity (an upper bound of the
/// optimum) and the structure it found.
#[derive(Clone, Debug)]
pub struct OracleRow {
    /// The row's id.
    pub id: u32,
    /// Goal x.
    pub gx: f64,
    /// Goal y.
    pub gy: f64,
    /// Goal heading.
    pub gth: f64,
    /// The reference time.
    pub t_best: f64,
    /// The segment structure the optimiser found (`P`, `C`, `S` letters).
    pub structure: String,
}

/// Every row of the reference goals.
#[must_use]
pub fn oracle_rows() -> Vec<OracleRow> {
    let text = include_str!("../../../tests/data/oracle_vectors.csv");
    let mut out = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.splitn(7, ',').collect();
        if f.len() < 6 {
            continue;
        }
        out.push(OracleRow {
            id: f[0].parse().expect("oracle id"),
            gx: f[1].parse().expect("oracle gx"),
            gy: f[2].parse().expect("oracle gy"),
            gth: f[3].parse().expect("oracle gth"),
            t_best: f[4].parse().expect("oracle T_best"),
            structure: f[5].to_string(),
        });
    }
    out
}

/// Integrate body-twist segments `((ux, uy, ω), duration)` of any wheel
/// layout from `start`, in the world frame, written independently of the
/// library: the world velocity `v` turns at `ω`, so the segment moves
/// `(sin(ωh)/ω)·v + ((1 − cos(ωh))/ω)·J v` (`J` the quarter turn), with
/// `1 − cos(ωh) = 2 sin²(ωh/2)` — relative accuracy at every scale (an
/// arc about its instantaneous centre loses `|v|/|ω|·ε` absolutely, which
/// swamps goals of size 1e-7).
pub fn integrate_twists_from(
    start: (f64, f64, f64),
    segments: impl IntoIterator<Item = ([f64; 3], f64)>,
) -> (f64, f64, f64) {
    let (mut x, mut y, mut th) = start;
    for (u, h) in segments {
        let (s, c) = th.sin_cos();
        let (vx, vy) = (c * u[0] - s * u[1], s * u[0] + c * u[1]);
        let a = u[2] * h;
        // sin(a)/a and (1 − cos a)/a, by their series below 1e-4.
        let (f, g) = if a.abs() < 1e-4 {
            (1.0 - a * a / 6.0, a / 2.0 - a * a * a / 24.0)
        } else {
            let half = (0.5 * a).sin();
            (a.sin() / a, 2.0 * half * half / a)
        };
        x += h * (f * vx - g * vy);
        y += h * (f * vy + g * vx);
        th += a;
    }
    (x, y, th)
}

/// The vertices of `P = {ξ : |m_i·ξ| ≤ 1}` for rows `m_i`, by brute force
/// over every triple of constraint planes (independent of the library's
/// enumeration).
#[must_use]
pub fn polytope_vertices(rows: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let mut planes = Vec::new();
    for r in rows {
        planes.push((*r, 1.0));
        planes.push((*r, -1.0));
    }
    let mut out: Vec<[f64; 3]> = Vec::new();
    for i in 0..planes.len() {
        for j in i + 1..planes.len() {
            for k in j + 1..planes.len() {
                let a = [planes[i].0, planes[j].0, planes[k].0];
                let b = [planes[i].1, planes[j].1, planes[k].1];
                let det = |m: &[[f64; 3]; 3]| {
                    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
                };
                let d = det(&a);
                if d.abs() < 1e-9 {
                    continue;
                }
                let mut x = [0.0; 3];
                for c in 0..3 {
                    let mut m = a;
                    for r in 0..3 {
                        m[r][c] = b[r];
                    }
                    x[c] = det(&m) / d;
                }
                let ok = rows
                    .iter()
                    .all(|r| (r[0] * x[0] + r[1] * x[1] + r[2] * x[2]).abs() <= 1.0 + 1e-9);
                if ok && !out.iter().any(|v| (0..3).all(|q| (v[q] - x[q]).abs() < 1e-8)) {
                    out.push(x);
                }
            }
        }
    }
    out
}

/// How far twist segments from the identity are from being an extremal of
/// the maximum principle with the switching line `(θ0, y0)` of
/// docs/MATH.md §11.2, checked independently of the library: in the line's
/// frame the body costate is `k·(−cos θ, sin θ, −y)`, `k` fixed by `H = 1`
/// at the start, and every segment's twist must attain the support function
/// of the polytope (its `vertices`) and `H = 1` all along. Returns the
/// largest violation over `samples` times per segment.
#[must_use]
pub fn extremal_gap(
    vertices: &[[f64; 3]],
    segments: &[([f64; 3], f64)],
    line: (f64, f64),
    samples: usize,
) -> f64 {
    let (th0, y0) = line;
    let eta = |y: f64, th: f64| [-th.cos(), th.sin(), -y];
    let support = |e: &[f64; 3]| {
        vertices.iter().map(|v| e[0] * v[0] + e[1] * v[1] + e[2] * v[2]).fold(f64::MIN, f64::max)
    };
    let k = 1.0 / support(&eta(y0, th0));
    let mut worst = 0.0f64;
    // Line-frame pose (X, y, θ).
    let mut pose = (0.0, y0, th0);
    for &(u, d) in segments {
        for q in 0..=samples {
            let t = d * q as f64 / samples as f64;
            let (_, y, th) = integrate_twists_from(pose, [(u, t)]);
            let e = eta(y, th).map(|c| c * k);
            let h = e[0] * u[0] + e[1] * u[1] + e[2] * u[2];
            worst = worst.max((support(&e) - h).abs()).max((h - 1.0).abs());
        }
        pose = integrate_twists_from(pose, [(u, d)]);
    }
    worst
}

/// One reference goal for another wheel layout (`tests/data/layouts/*.csv`:
/// reference goals from independent optimisers — a multi-start direct
/// transcription and a search over vertex-control sequences — so `t_ref` is
/// an upper bound on the optimum, with the trajectory they found).
#[derive(Clone, Debug)]
pub struct LayoutRef {
    /// The row's id.
    pub id: String,
    /// Goal x.
    pub gx: f64,
    /// Goal y.
    pub gy: f64,
    /// Goal heading.
    pub gth: f64,
    /// The reference time (an upper bound).
    pub t_ref: f64,
    /// The vertex word, when the reference is one (may be empty).
    pub word: String,
    /// The reference trajectory: body twists and durations.
    pub segments: Vec<([f64; 3], f64)>,
}

/// The reference goals of one layout file: `"xdrive"`, `"mecanum"` (wheels
/// at `(±0.5, ±0.4)`) or `"omni_60_135_225_300"`.
#[must_use]
pub fn layout_refs(name: &str) -> Vec<LayoutRef> {
    let text = match name {
        "xdrive" => include_str!("../../../tests/data/layouts/xdrive.csv"),
        "mecanum" => include_str!("../../../tests/data/layouts/mecanum.csv"),
        "omni_60_135_225_300" => {
            include_str!("../../../tests/data/layouts/omni_60_135_225_300.csv")
        }
        other => panic!("no reference file for layout {other}"),
    };
    let mut out = Vec::new();
    for line in text.lines().skip(1) {
        // id,gx,gy,gth,T_ref,word,"segments"
        let Some((head, segs)) = line.split_once(",\"") else { continue };
        let f: Vec<&str> = head.split(',').collect();
        if f.len() < 6 {
            continue;
        }
        let segments = segs
            .trim_end_matches('"')
            .split(';')
            .map(|s| {
                let v: Vec<f64> =
                    s.split(',').map(|x| x.parse().expect("segment number")).collect();
                ([v[0], v[1], v[2]], v[3])
            })
            .collect();
        out.push(LayoutRef {
            id: f[0].to_string(),
            gx: f[1].parse().expect("gx"),
            gy: f[2].parse().expect("gy"),
            gth: f[3].parse().expect("gth"),
            t_ref: f[4].parse().expect("T_ref"),
            word: f[5].to_string(),
            segments,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The generator is SplitMix64 (its published first output for seed 0)
    /// and its helpers stay in their ranges.
    #[test]
    fn generator_and_helpers() {
        assert_eq!(Rng::new(0).next_u64(), 0xE220_A839_7B1D_CDAF);
        let mut r = Rng::new(7);
        for _ in 0..1000 {
            let u = r.unit();
            assert!((0.0..1.0).contains(&u));
            let l = r.log_uniform(1e-12, 1e6);
            assert!((1e-12..1e6).contains(&l));
            let (x, y, t) = r.disc_goal(2.0);
            assert!(x.hypot(y) <= 2.0 && (-PI..PI).contains(&t));
        }
        let mut s = 7;
        assert_eq!(unit(&mut s), Rng::new(7).unit());
        assert!((angle_diff(3.0, -3.0) - (6.0 - TAU)).abs() < 1e-15);
    }

    /// A spin, an arc and a translation integrate to their closed forms.
    #[test]
    fn integrator_closed_forms() {
        let (x, y, t) = integrate([([1.0, 1.0, 1.0], 0.5)]);
        assert!(x.abs() < 1e-15 && y.abs() < 1e-15 && (t - 0.5).abs() < 1e-15);
        // A translation along the ray of the wheel at rest: speed 2/√3.
        let (x, y, _) = integrate([([0.0, 1.0, -1.0], 1.0)]);
        assert!((x.hypot(y) - 2.0 / 3f64.sqrt()).abs() < 1e-12);
        // An arc of radius 4 (ω = 1/3) for a half turn ends 8 from the start.
        let (x, y, t) = integrate([([-1.0, 1.0, 1.0], 3.0 * PI)]);
        assert!((x.hypot(y) - 8.0).abs() < 1e-9 && (t - PI).abs() < 1e-12);
        assert!(oracle_rows().len() >= 50);
    }

    /// The reference trajectories of the other layouts integrate to their
    /// goals, and the X drive's polytope is the octahedron of its closed form.
    #[test]
    fn layout_references_reach_their_goals() {
        for name in ["xdrive", "mecanum", "omni_60_135_225_300"] {
            let refs = layout_refs(name);
            assert!(refs.len() >= 10, "{name}");
            for r in &refs {
                let (x, y, t) = integrate_twists_from((0.0, 0.0, 0.0), r.segments.iter().copied());
                let err = (x - r.gx).hypot(y - r.gy).max(angle_diff(t, r.gth).abs());
                assert!(err < 1e-6, "{name} {}: {err:e}", r.id);
                let total: f64 = r.segments.iter().map(|s| s.1).sum();
                assert!((total - r.t_ref).abs() < 1e-6 * r.t_ref.max(1.0), "{name} {}", r.id);
            }
        }
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let rows = [[-s, s, 1.0], [-s, -s, 1.0], [s, -s, 1.0], [s, s, 1.0]];
        assert_eq!(polytope_vertices(&rows).len(), 6);
    }
}
