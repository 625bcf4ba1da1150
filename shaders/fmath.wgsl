// f32 elementary functions of the f32 path: polynomial sin/cos, atan,
// atan2, asin, acos and angle wrapping, operation for operation as their
// twins in `kernels/fmath.rs` (`fm_X` here is `fmath::X` there: WGSL has
// built-ins of those names). The f64 path joins `fmath64.wgsl` instead,
// which defines the same functions in f64.

const TWO_OVER_PI: F = 0.63661977;
const DP1: F = 1.5703125;
const DP2: F = 4.837513e-4;
const DP3: F = 7.54979e-8;

fn fm_sincos(x: F) -> vec2<F> {
    let k = floor(x * TWO_OVER_PI + 0.5);
    let r = ((x - k * DP1) - k * DP2) - k * DP3;
    let z = r * r;
    let s = ((-1.9515296e-4 * z + 8.332161e-3) * z - 1.6666655e-1) * z * r + r;
    let c = ((2.4433157e-5 * z - 1.3887316e-3) * z + 4.1666646e-2) * z * z - 0.5 * z + 1.0;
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
    var y: F = 0.0;
    if (a > 2.4142135) {
        y = HALF_PI;
        a = -1.0 / a;
    } else if (a > 0.41421357) {
        y = QUARTER_PI;
        a = (a - 1.0) / (a + 1.0);
    }
    let z = a * a;
    y += (((8.0537445e-2 * z - 1.3877686e-1) * z + 1.9977711e-1) * z - 3.333295e-1) * z * a + a;
    return sgn * y;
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
    var a = fm_atan(y / x);
    if (x < 0.0) {
        if (y >= 0.0) {
            a += PI;
        } else {
            a -= PI;
        }
    }
    return a;
}

fn fm_asin_r(z: F) -> F {
    return ((((4.21632e-2 * z + 2.418131e-2) * z + 4.5470026e-2) * z + 7.4953003e-2) * z + 1.6666752e-1) * z;
}

fn fm_asin(x: F) -> F {
    var sgn: F = 1.0;
    if (x < 0.0) {
        sgn = -1.0;
    }
    let a = min(abs(x), 1.0);
    let big = a > 0.5;
    var z = a * a;
    var xx = a;
    if (big) {
        z = 0.5 * (1.0 - a);
        xx = sqrt(z);
    }
    var p = fm_asin_r(z) * xx + xx;
    if (big) {
        p = HALF_PI - (p + p);
    }
    return sgn * p;
}

fn fm_acos(x: F) -> F {
    let a = min(abs(x), 1.0);
    if (a <= 0.5) {
        return HALF_PI - fm_asin(x);
    }
    let z = 0.5 * (1.0 - a);
    let s = sqrt(z);
    let p = fm_asin_r(z) * s + s;
    if (x < 0.0) {
        return PI - (p + p);
    }
    return p + p;
}

fn fm_wrap(a: F) -> F {
    return a - TWO_PI * floor((a + PI) / TWO_PI);
}

fn fm_rem_euclid(x: F, m: F) -> F {
    return x - m * floor(x / m);
}
