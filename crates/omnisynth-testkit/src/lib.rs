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
}
