//! Helpers shared by the integration tests: the oracle file, an independent
//! integrator and a seeded random generator.
#![allow(dead_code)]

use std::f64::consts::{PI, TAU};

/// One row of tests/data/oracle_vectors.csv.
pub struct OracleRow {
    pub id: u32,
    pub gx: f64,
    pub gy: f64,
    pub gth: f64,
    pub t_best: f64,
    pub structure: String,
}

pub fn oracle_rows() -> Vec<OracleRow> {
    let text = include_str!("../data/oracle_vectors.csv");
    let mut out = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.splitn(7, ',').collect();
        if f.len() < 6 {
            continue;
        }
        out.push(OracleRow {
            id: f[0].parse().unwrap(),
            gx: f[1].parse().unwrap(),
            gy: f[2].parse().unwrap(),
            gth: f[3].parse().unwrap(),
            t_best: f[4].parse().unwrap(),
            structure: f[5].to_string(),
        });
    }
    out
}

pub fn angle_diff(a: f64, b: f64) -> f64 {
    let mut d = (a - b).rem_euclid(TAU);
    if d > PI {
        d -= TAU;
    }
    d
}

/// Integrate wheel-speed segments from the identity with the world-frame
/// kinematics of MATH.md §1, written independently of the library: each
/// constant-control segment is a rotation about its instantaneous centre
/// (or a translation), composed in the world frame.
pub fn integrate_independent(segs: &[omnisynth::Segment]) -> (f64, f64, f64) {
    let a = [0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0];
    let (mut x, mut y, mut th) = (0.0f64, 0.0f64, 0.0f64);
    for s in segs {
        let v = s.controls;
        let h = s.duration;
        let omega = (v[0] + v[1] + v[2]) / 3.0;
        // world velocity at the segment start
        let vx: f64 = -(2.0 / 3.0) * (0..3).map(|i| (th + a[i]).sin() * v[i]).sum::<f64>();
        let vy: f64 = (2.0 / 3.0) * (0..3).map(|i| (th + a[i]).cos() * v[i]).sum::<f64>();
        if omega.abs() < 1e-12 {
            x += vx * h;
            y += vy * h;
        } else {
            // centre of rotation: c = p + (−vy, vx)/ω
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

/// Integrate segments from the identity with the world-frame kinematics of
/// MATH.md §1, written independently of the library, in a form that keeps
/// its relative precision for tiny segments: the displacement of a constant
/// world velocity `v` turning at `ω` for `h` is `S·v + C·J v` with
/// `S = sin(ωh)/ω` and `C = 2 sin²(ωh/2)/ω` (no instantaneous centre, whose
/// distance of 4 would swamp a displacement of 1e-12).
pub fn integrate_relative(segs: &[omnisynth::Segment]) -> (f64, f64, f64) {
    let a = [0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0];
    let (mut x, mut y, mut th) = (0.0f64, 0.0f64, 0.0f64);
    for s in segs {
        let v = s.controls();
        let h = s.duration();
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

/// `a − b` wrapped to (−π, π], exact for small differences.
pub fn angle_gap(a: f64, b: f64) -> f64 {
    let d = a - b;
    if d > -PI && d <= PI {
        d
    } else {
        angle_diff(a, b)
    }
}

/// SplitMix64: a tiny seeded generator, so random tests are reproducible.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}
