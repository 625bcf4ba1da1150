//! f32 elementary functions of the f32 path, shared operation for
//! operation by the WGSL kernels and their CPU twins. WGSL twin:
//! `shaders/fmath.wgsl`, where each function carries an `fm_` prefix
//! (`fm_sincos` is [`sincos`]): WGSL has built-ins of these names. The f64
//! path's are in [`crate::kernels64::fmath`] (`fmath64.rs`).
//!
//! WGSL's built-in `sin`, `cos`, `atan2` and `asin` have loose accuracy
//! requirements (absolute error 2⁻¹¹ for `sin`, 4096 ULP for `atan2`) and
//! differ between drivers, so the kernels use these polynomial versions
//! instead (Cody–Waite range reduction and the classic single-precision
//! minimax polynomials). Only `sqrt`, `floor`, `abs`, `min`, `max` and the four
//! arithmetic operations are taken from the platform; with those the GPU and
//! the twin agree up to the rounding of individual operations (a driver may
//! fuse `a * b + c`).

use super::{F, HALF_PI, PI, QUARTER_PI, TWO_PI};

/// 2/π in f32.
pub const TWO_OVER_PI: F = std::f32::consts::FRAC_2_PI;
/// Cody–Waite split of π/2: `DP1 + DP2 + DP3 = π/2`, `DP1` and `DP2` with few bits.
pub const DP1: F = 1.570_312_5;
/// Second part of π/2.
pub const DP2: F = 4.837_513e-4;
/// Third part of π/2.
pub const DP3: F = 7.549_79e-8;

/// This file's constants, for the WGSL check (`tests/wgsl.rs`).
pub const CONSTANTS: &[(&str, f64)] = &[
    ("TWO_OVER_PI", TWO_OVER_PI as f64),
    ("DP1", DP1 as f64),
    ("DP2", DP2 as f64),
    ("DP3", DP3 as f64),
];

/// `(sin x, cos x)` for |x| up to a few thousand.
#[inline]
pub fn sincos(x: F) -> (F, F) {
    let k = (x * TWO_OVER_PI + 0.5).floor();
    let r = ((x - k * DP1) - k * DP2) - k * DP3;
    let z = r * r;
    let s = ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1) * z * r + r;
    let c = ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2) * z * z - 0.5 * z + 1.0;
    let q = (k as i32) & 3;
    if q == 0 {
        (s, c)
    } else if q == 1 {
        (c, -s)
    } else if q == 2 {
        (-s, -c)
    } else {
        (-c, s)
    }
}

/// `atan x`.
#[inline]
pub fn atan(x: F) -> F {
    let sign = if x < 0.0 { -1.0 } else { 1.0 };
    let mut a = x.abs();
    let mut y = 0.0;
    if a > 2.414_213_5 {
        y = HALF_PI;
        a = -1.0 / a;
    } else if a > 0.414_213_57 {
        y = QUARTER_PI;
        a = (a - 1.0) / (a + 1.0);
    }
    let z = a * a;
    y += (((8.053_744_5e-2 * z - 1.387_768_6e-1) * z + 1.997_771_1e-1) * z - 3.333_295e-1) * z * a
        + a;
    sign * y
}

/// `atan2(y, x)` in `[-π, π]`.
#[inline]
pub fn atan2(y: F, x: F) -> F {
    if x == 0.0 {
        if y > 0.0 {
            return HALF_PI;
        }
        if y < 0.0 {
            return -HALF_PI;
        }
        return 0.0;
    }
    let mut a = atan(y / x);
    if x < 0.0 {
        if y >= 0.0 {
            a += PI;
        } else {
            a -= PI;
        }
    }
    a
}

/// `(asin √z)/√z − 1` for `z` in `[0, 1/4]`: the polynomial of [`asin`].
#[inline]
pub fn asin_r(z: F) -> F {
    ((((4.216_32e-2 * z + 2.418_131e-2) * z + 4.547_002_6e-2) * z + 7.495_300_3e-2) * z
        + 1.666_675_2e-1)
        * z
}

/// `asin x` for `x` in `[-1, 1]` (clamped).
#[inline]
pub fn asin(x: F) -> F {
    let sign = if x < 0.0 { -1.0 } else { 1.0 };
    let a = x.abs().min(1.0);
    let big = a > 0.5;
    let (z, xx) = if big {
        let z = 0.5 * (1.0 - a);
        (z, z.sqrt())
    } else {
        (a * a, a)
    };
    let mut p = asin_r(z) * xx + xx;
    if big {
        p = HALF_PI - (p + p);
    }
    sign * p
}

/// `acos x` for `x` in `[-1, 1]` (clamped): accurate near ±1 too (through
/// `asin √((1 − |x|)/2)`).
#[inline]
pub fn acos(x: F) -> F {
    let a = x.abs().min(1.0);
    if a <= 0.5 {
        return HALF_PI - asin(x);
    }
    let z = 0.5 * (1.0 - a);
    let s = z.sqrt();
    let p = asin_r(z) * s + s;
    if x < 0.0 {
        PI - (p + p)
    } else {
        p + p
    }
}

/// An angle wrapped to `[-π, π)`.
#[inline]
pub fn wrap(a: F) -> F {
    a - TWO_PI * ((a + PI) / TWO_PI).floor()
}

/// `x mod m` in `[0, m)` for `m > 0` (up to rounding).
#[inline]
pub fn rem_euclid(x: F, m: F) -> F {
    x - m * (x / m).floor()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accuracy() {
        let mut worst = [0f64; 5];
        for i in -40000..=40000 {
            let x = i as F * 1e-3;
            let (s, c) = sincos(x);
            let xd = x as f64;
            worst[0] = worst[0].max((s as f64 - xd.sin()).abs());
            worst[0] = worst[0].max((c as f64 - xd.cos()).abs());
            let t = i as F * 1e-3;
            worst[1] = worst[1].max((atan(t) as f64 - (t as f64).atan()).abs());
            let u = i as F / 40000.0;
            worst[2] = worst[2].max((asin(u) as f64 - (u as f64).asin()).abs());
            worst[4] = worst[4].max((acos(u) as f64 - (u as f64).acos()).abs());
            let (yy, xx) = (s * 3.0, c * 0.7);
            worst[3] = worst[3].max((atan2(yy, xx) as f64 - (yy as f64).atan2(xx as f64)).abs());
        }
        assert!(worst[0] < 6e-7, "sincos {}", worst[0]);
        assert!(worst[1] < 4e-7, "atan {}", worst[1]);
        assert!(worst[2] < 4e-7, "asin {}", worst[2]);
        assert!(worst[3] < 8e-7, "atan2 {}", worst[3]);
        assert!(worst[4] < 4e-7, "acos {}", worst[4]);
        assert_eq!(atan2(0.0, -1.0), PI);
        assert_eq!(atan2(1.0, 0.0), HALF_PI);
        assert!((wrap(3.0 * PI) + PI).abs() < 1e-6);
        assert!((wrap(0.5) - 0.5).abs() < 1e-7);
    }
}
