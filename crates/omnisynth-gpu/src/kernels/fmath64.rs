//! f64 elementary functions of the f64 path, operation for operation as
//! `shaders/fmath64.wgsl` (`fm_X` there is `X` here; the f64 twins import
//! this module as `fmath`). Vulkan's f64 built-ins cover only `sqrt`,
//! `floor`, `abs`, `min`, `max` and the arithmetic, and drivers' f64
//! transcendentals are not to be trusted (lavapipe's return wrong values),
//! so these are the fdlibm algorithms written out: Cody–Waite reduction by
//! π/2 in three parts and the minimax kernels of `__sin`/`__cos`, the
//! four-interval `atan` with its hi/lo table, `asin`/`acos` through the
//! rational `R(z)` with the `sqrt` branch for `|x| ≥ 1/2` (its high part
//! split off by Veltkamp's method instead of clearing bits).
//!
//! Accuracy against libm (the tests below, and the same on the device in
//! `tests/gpu_parity.rs`): [`ULP_BOUND`] ulps of the result over the whole
//! domain of each function — `sincos` for `|x| ≤` [`SINCOS_DOMAIN`] (with
//! the error of `sin`/`cos` measured relative to `max(|result|, 2⁻²⁶)`:
//! next to a zero of `sin` far from 0 no reduction without extra precision
//! is better than the rounding of `x` itself), `atan` and `atan2` on all
//! finite arguments, `asin` and `acos` on `[−1, 1]`.

use super::{F, HALF_PI, PI, TWO_PI};

/// 2/π.
pub const TWO_OVER_PI: F = std::f64::consts::FRAC_2_PI;
/// First 33 bits of π/2 (`k·PIO2_1` is exact for `|k| < 2²⁰`).
pub const PIO2_1: F = 1.5707963267341256;
/// The next 33 bits of π/2.
pub const PIO2_2: F = 6.077100506303966e-11;
/// π/2 − `PIO2_1` − `PIO2_2`.
pub const PIO2_2T: F = 2.0222662487959506e-21;
/// π/2 rounded.
pub const PIO2_HI: F = std::f64::consts::FRAC_PI_2;
/// π/2 − `PIO2_HI`.
pub const PIO2_LO: F = 6.123233995736766e-17;
/// π − `PI`.
pub const PI_LO: F = 1.2246467991473532e-16;
/// Veltkamp's splitter `2²⁷ + 1`.
pub const SPLIT: F = 134217729.0;
/// `sincos` is accurate to [`ULP_BOUND`] for `|x|` up to this (`k·PIO2_1`
/// stays exact well beyond).
pub const SINCOS_DOMAIN: F = 100000.0;
/// The accuracy of every function here, in ulps of the result (see the
/// module docs), as measured by the tests.
pub const ULP_BOUND: F = 2.0;

/// This file's constants, for the WGSL check (`tests/wgsl.rs`).
pub const CONSTANTS: &[(&str, f64)] = &[
    ("TWO_OVER_PI", TWO_OVER_PI),
    ("PIO2_1", PIO2_1),
    ("PIO2_2", PIO2_2),
    ("PIO2_2T", PIO2_2T),
    ("PIO2_HI", PIO2_HI),
    ("PIO2_LO", PIO2_LO),
    ("PI_LO", PI_LO),
    ("SPLIT", SPLIT),
];

/// `(sin x, cos x)`.
#[inline]
pub fn sincos(x: F) -> (F, F) {
    let k = (x * TWO_OVER_PI + 0.5).floor();
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_2T;
    let z = r * r;
    let w = z * z;
    let rs = 0.00833333333332249
        + z * (-0.0001984126982985795 + z * 2.7557313707070068e-6)
        + z * w * (-2.5050760253406863e-8 + z * 1.58969099521155e-10);
    let s = r + z * r * (-0.16666666666666632 + z * rs);
    let rc = z * (0.0416666666666666 + z * (-0.001388888888887411 + z * 2.480158728947673e-5))
        + w * w
            * (-2.7557314351390663e-7 + z * (2.087572321298175e-9 + z * -1.1359647557788195e-11));
    let hz = 0.5 * z;
    let one_hz = 1.0 - hz;
    let c = one_hz + (((1.0 - one_hz) - hz) + z * rc);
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
    if a >= 7.378697629483821e19 {
        return sign * (PIO2_HI + PIO2_LO);
    }
    let mut hi = 0.0;
    let mut lo = 0.0;
    let mut id = -1;
    if a >= 0.4375 {
        if a < 1.1875 {
            if a < 0.6875 {
                id = 0;
                hi = 0.4636476090008061;
                lo = 2.2698777452961687e-17;
                a = (2.0 * a - 1.0) / (2.0 + a);
            } else {
                id = 1;
                hi = std::f64::consts::FRAC_PI_4;
                lo = 3.061616997868383e-17;
                a = (a - 1.0) / (a + 1.0);
            }
        } else if a < 2.4375 {
            id = 2;
            hi = 0.982793723247329;
            lo = 1.3903311031230998e-17;
            a = (a - 1.5) / (1.0 + 1.5 * a);
        } else {
            id = 3;
            hi = PIO2_HI;
            lo = PIO2_LO;
            a = -1.0 / a;
        }
    }
    let z = a * a;
    let w = z * z;
    let s1 = z
        * (0.3333333333333293
            + w * (0.14285714272503466
                + w * (0.09090887133436507
                    + w * (0.06661073137387531
                        + w * (0.049768779946159324 + w * 0.016285820115365782)))));
    let s2 = w
        * (-0.19999999999876483
            + w * (-0.11111110405462356
                + w * (-0.0769187620504483
                    + w * (-0.058335701337905735 + w * -0.036531572744216916))));
    if id < 0 {
        return sign * (a - a * (s1 + s2));
    }
    sign * (hi - ((a * (s1 + s2) - lo) - a))
}

/// `atan2(y, x)` in `[-π, π]` (`atan2(±0, x < 0) = π`).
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
    if y == 0.0 {
        if x > 0.0 {
            return 0.0;
        }
        return PI;
    }
    let (ax, ay) = (x.abs(), y.abs());
    let z = if ay > 1.152921504606847e18 * ax {
        PIO2_HI + 0.5 * PI_LO
    } else if x < 0.0 && ay * 1.152921504606847e18 < ax {
        0.0
    } else {
        atan(ay / ax)
    };
    if x > 0.0 {
        if y < 0.0 {
            return -z;
        }
        return z;
    }
    if y > 0.0 {
        return PI - (z - PI_LO);
    }
    (z - PI_LO) - PI
}

/// fdlibm's `R(z) = (asin √z − √z)/√z³ · z` for `z` in `[0, 1/2]`.
#[inline]
pub fn asin_r(z: F) -> F {
    let p = z
        * (0.16666666666666666
            + z * (-0.3255658186224009
                + z * (0.20121253213486293
                    + z * (-0.04005553450067941
                        + z * (0.0007915349942898145 + z * 3.479331075960212e-5)))));
    let q = 1.0
        + z * (-2.403394911734414
            + z * (2.0209457602335057 + z * (-0.6882839716054533 + z * 0.07703815055590194)));
    p / q
}

/// `asin x` for `x` in `[-1, 1]` (clamped).
#[inline]
pub fn asin(x: F) -> F {
    let sign = if x < 0.0 { -1.0 } else { 1.0 };
    let a = x.abs().min(1.0);
    if a < 0.5 {
        return sign * (a + a * asin_r(a * a));
    }
    let z = 0.5 * (1.0 - a);
    let s = z.sqrt();
    let r = asin_r(z);
    if a >= 0.975 {
        return sign * (PIO2_HI - (2.0 * (s + s * r) - PIO2_LO));
    }
    let t = SPLIT * s;
    let f = t - (t - s);
    let c = (z - f * f) / (s + f);
    let p = 2.0 * s * r - (PIO2_LO - 2.0 * c);
    let q = 0.5 * PIO2_HI - 2.0 * f;
    sign * (0.5 * PIO2_HI - (p - q))
}

/// `acos x` for `x` in `[-1, 1]` (clamped).
#[inline]
pub fn acos(x: F) -> F {
    let a = x.abs().min(1.0);
    if a >= 1.0 {
        return if x > 0.0 { 0.0 } else { PI };
    }
    if a < 0.5 {
        return PIO2_HI - (x - (PIO2_LO - x * asin_r(x * x)));
    }
    let z = 0.5 * (1.0 - a);
    let s = z.sqrt();
    let r = asin_r(z);
    if x < 0.0 {
        return PI - 2.0 * (s + (r * s - PIO2_LO));
    }
    let t = SPLIT * s;
    let f = t - (t - s);
    let c = (z - f * f) / (s + f);
    2.0 * (f + (r * s + c))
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

    /// The error of `got` against libm's `want` in ulps of `max(|want|, floor)`.
    fn ulps(got: F, want: F, floor: F) -> F {
        let scale = want.abs().max(floor).max(F::MIN_POSITIVE);
        let ulp = F::EPSILON * F::from_bits(scale.to_bits() & 0x7FF0_0000_0000_0000);
        (got - want).abs() / ulp
    }

    /// A seeded stream of doubles: `n` values spread over `[lo, hi]`, with
    /// every exponent of `hi` and below represented.
    fn samples(lo: F, hi: F, n: usize, seed: u64) -> impl Iterator<Item = F> {
        let mut s = seed;
        (0..n).map(move |i| {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            let u = (s >> 11) as F / (1u64 << 53) as F;
            if i % 2 == 0 {
                lo + (hi - lo) * u
            } else {
                // log-uniform magnitudes down to 2^-60, with the sign of lo..hi
                let m = hi.abs().max(lo.abs()) * (2.0 as F).powf(-60.0 * u);
                if lo < 0.0 && (s >> 7) & 1 == 1 {
                    -m
                } else {
                    m.min(hi)
                }
            }
        })
    }

    /// Every function within [`ULP_BOUND`] ulps of libm over its domain.
    #[test]
    fn within_the_ulp_bound_of_libm() {
        let mut worst = [0.0 as F; 6];
        let n = 400_000;
        for x in samples(-SINCOS_DOMAIN, SINCOS_DOMAIN, n, 1) {
            let (s, c) = sincos(x);
            let floor = (2.0 as F).powi(-26);
            worst[0] = worst[0].max(ulps(s, x.sin(), floor)).max(ulps(c, x.cos(), floor));
        }
        for x in samples(-1e300, 1e300, n, 2).chain(samples(-8.0, 8.0, n, 3)) {
            worst[1] = worst[1].max(ulps(atan(x), x.atan(), 0.0));
        }
        for (y, x) in samples(-1e6, 1e6, n, 4).zip(samples(-1e6, 1e6, n, 5)) {
            if x != 0.0 || y != 0.0 {
                worst[2] = worst[2].max(ulps(atan2(y, x), y.atan2(x), 0.0));
            }
        }
        for x in samples(-1.0, 1.0, n, 6).chain([-1.0, -0.975, -0.5, 0.0, 0.5, 0.975, 1.0]) {
            worst[3] = worst[3].max(ulps(asin(x), x.asin(), 0.0));
            worst[4] = worst[4].max(ulps(acos(x), x.acos(), 0.0));
        }
        for x in samples(-20.0, 20.0, n, 7) {
            let w = wrap(x);
            let want = (x + PI).rem_euclid(TWO_PI) - PI;
            worst[5] = worst[5].max((w - want).abs() / (F::EPSILON * 32.0));
        }
        eprintln!(
            "fmath64 worst ulps: sincos {:.2}, atan {:.2}, atan2 {:.2}, asin {:.2}, acos {:.2}; wrap {:.2} (units of 32 eps)",
            worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]
        );
        for (k, name) in ["sincos", "atan", "atan2", "asin", "acos"].iter().enumerate() {
            assert!(worst[k] <= ULP_BOUND, "{name}: {} ulps", worst[k]);
        }
        assert!(worst[5] <= 1.0, "wrap");
        assert_eq!(atan2(0.0, -1.0), PI);
        assert_eq!(atan2(1.0, 0.0), HALF_PI);
        assert_eq!(asin(1.0), HALF_PI);
        assert_eq!(acos(-1.0), PI);
        assert_eq!(acos(1.0), 0.0);
    }
}
