// f64 elementary functions of the f64 path, operation for operation as
// their twins in `kernels/fmath64.rs` (`fm_X` here is `fmath64::X`, which
// the f64 twins import as `fmath`). Vulkan's f64 built-ins cover only
// `sqrt`, `floor`, `abs`, `min`, `max` and the arithmetic, and drivers'
// f64 transcendentals are not to be trusted (lavapipe's return wrong
// values), so these are the fdlibm algorithms: Cody–Waite reduction by π/2
// in three parts and the minimax kernels of `__sin`/`__cos`, the 4-interval
// `atan` with its hi/lo table, `asin`/`acos` by the rational `R(z)` with
// the `sqrt` branch for |x| ≥ 1/2 (its high part split off by Veltkamp's
// method instead of clearing bits). `tests/fmath64.rs` checks every
// function against libm over its whole domain, on the twin and on the device.

const TWO_OVER_PI: F = 0.6366197723675814;
const PIO2_1: F = 1.5707963267341256;
const PIO2_2: F = 6.077100506303966e-11;
const PIO2_2T: F = 2.0222662487959506e-21;
const PIO2_HI: F = 1.5707963267948966;
const PIO2_LO: F = 6.123233995736766e-17;
const PI_LO: F = 1.2246467991473532e-16;
const SPLIT: F = 134217729.0;

fn fm_sincos(x: F) -> vec2<F> {
    let k = floor(x * TWO_OVER_PI + 0.5);
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_2T;
    let z = r * r;
    let w = z * z;
    let rs = 0.00833333333332249 + z * (-0.0001984126982985795 + z * 2.7557313707070068e-06)
        + z * w * (-2.5050760253406863e-08 + z * 1.58969099521155e-10);
    let s = r + z * r * (-0.16666666666666632 + z * rs);
    let rc = z * (0.0416666666666666 + z * (-0.001388888888887411 + z * 2.480158728947673e-05))
        + w * w * (-2.7557314351390663e-07 + z * (2.087572321298175e-09 + z * -1.1359647557788195e-11));
    let hz = 0.5 * z;
    let one_hz = 1.0 - hz;
    let c = one_hz + (((1.0 - one_hz) - hz) + z * rc);
    let q = i32(k) & 3;
    if (q == 0) {
        return vec2<F>(s, c);
    } else if (q == 1) {
        return vec2<F>(c, -s);
    } else if (q == 2) {
        return vec2<F>(-s, -c);
    }
    return vec2<F>(-c, s);
}

fn fm_atan(x: F) -> F {
    var sgn: F = 1.0;
    if (x < 0.0) {
        sgn = -1.0;
    }
    var a = abs(x);
    if (a >= 7.378697629483821e+19) {
        return sgn * (PIO2_HI + PIO2_LO);
    }
    var hi: F = 0.0;
    var lo: F = 0.0;
    var id = -1;
    if (a >= 0.4375) {
        if (a < 1.1875) {
            if (a < 0.6875) {
                id = 0;
                hi = 0.4636476090008061;
                lo = 2.2698777452961687e-17;
                a = (2.0 * a - 1.0) / (2.0 + a);
            } else {
                id = 1;
                hi = 0.7853981633974483;
                lo = 3.061616997868383e-17;
                a = (a - 1.0) / (a + 1.0);
            }
        } else if (a < 2.4375) {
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
    let s1 = z * (0.3333333333333293 + w * (0.14285714272503466 + w * (0.09090887133436507
        + w * (0.06661073137387531 + w * (0.049768779946159324 + w * 0.016285820115365782)))));
    let s2 = w * (-0.19999999999876483 + w * (-0.11111110405462356 + w * (-0.0769187620504483
        + w * (-0.058335701337905735 + w * -0.036531572744216916))));
    if (id < 0) {
        return sgn * (a - a * (s1 + s2));
    }
    return sgn * (hi - ((a * (s1 + s2) - lo) - a));
}

fn fm_atan2(y: F, x: F) -> F {
    if (x == 0.0) {
        if (y > 0.0) {
            return HALF_PI;
        }
        if (y < 0.0) {
            return -HALF_PI;
        }
        return 0.0;
    }
    if (y == 0.0) {
        if (x > 0.0) {
            return 0.0;
        }
        return PI;
    }
    var z: F = 0.0;
    let ax = abs(x);
    let ay = abs(y);
    if (ay > 1.152921504606847e+18 * ax) {
        z = PIO2_HI + 0.5 * PI_LO;
    } else if (x < 0.0 && ay * 1.152921504606847e+18 < ax) {
        z = 0.0;
    } else {
        z = fm_atan(ay / ax);
    }
    if (x > 0.0) {
        if (y < 0.0) {
            return -z;
        }
        return z;
    }
    if (y > 0.0) {
        return PI - (z - PI_LO);
    }
    return (z - PI_LO) - PI;
}

fn fm_asin_r(z: F) -> F {
    let p = z * (0.16666666666666666 + z * (-0.3255658186224009 + z * (0.20121253213486293
        + z * (-0.04005553450067941 + z * (0.0007915349942898145 + z * 3.479331075960212e-05)))));
    let q = 1.0 + z * (-2.403394911734414 + z * (2.0209457602335057 + z * (-0.6882839716054533
        + z * 0.07703815055590194)));
    return p / q;
}

fn fm_asin(x: F) -> F {
    var sgn: F = 1.0;
    if (x < 0.0) {
        sgn = -1.0;
    }
    let a = min(abs(x), 1.0);
    if (a < 0.5) {
        return sgn * (a + a * fm_asin_r(a * a));
    }
    let z = 0.5 * (1.0 - a);
    let s = sqrt(z);
    let r = fm_asin_r(z);
    if (a >= 0.975) {
        return sgn * (PIO2_HI - (2.0 * (s + s * r) - PIO2_LO));
    }
    let t = SPLIT * s;
    let f = t - (t - s);
    let c = (z - f * f) / (s + f);
    let p = 2.0 * s * r - (PIO2_LO - 2.0 * c);
    let q = 0.5 * PIO2_HI - 2.0 * f;
    return sgn * (0.5 * PIO2_HI - (p - q));
}

fn fm_acos(x: F) -> F {
    let a = min(abs(x), 1.0);
    if (a >= 1.0) {
        if (x > 0.0) {
            return 0.0;
        }
        return PI;
    }
    if (a < 0.5) {
        return PIO2_HI - (x - (PIO2_LO - x * fm_asin_r(x * x)));
    }
    let z = 0.5 * (1.0 - a);
    let s = sqrt(z);
    let r = fm_asin_r(z);
    if (x < 0.0) {
        return PI - 2.0 * (s + (r * s - PIO2_LO));
    }
    let t = SPLIT * s;
    let f = t - (t - s);
    let c = (z - f * f) / (s + f);
    return 2.0 * (f + (r * s + c));
}

fn fm_wrap(a: F) -> F {
    return a - TWO_PI * floor((a + PI) / TWO_PI);
}

fn fm_rem_euclid(x: F, m: F) -> F {
    return x - m * floor(x / m);
}
