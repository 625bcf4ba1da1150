// Per-node building blocks of every stage: the node's goal, the D3
// canonicalisation, body twists and the extremal integrator with its
// Jacobian, in `F`. Twins: `kernels/common.rs`, function for function.

struct P3 {
    x: F,
    y: F,
    th: F,
}

fn goal_size(g: P3) -> F {
    return max(sqrt(g.x * g.x + g.y * g.y), abs(fm_wrap(g.th)));
}

struct Canon {
    c: P3,
    rot: u32,
    refl: bool,
}

fn no_fams() -> Fams {
    return Fams(array<F, 3>(BIG, BIG, BIG), array<F, 3>(0.0, 0.0, 0.0), array<F, 3>(0.0, 0.0, 0.0), array<u32, 3>(0u, 0u, 0u));
}

fn rec_of(time: F, theta0: F, y0: F, label: u32) -> Rec {
    return Rec(time, theta0, y0, BIG, no_fams(), label);
}

// The best candidate of each family (1 roll, 2 shuffle, 3 tangent) with the
// candidate `cand` noted. (By value: WGSL passes only whole variables by
// pointer.)
fn note_family(fams: Fams, cand: Rec) -> Fams {
    var out = fams;
    let f = cand.label & 0xFFu;
    if (f >= 1u && f <= 3u && cand.time < out.t[f - 1u]) {
        out.t[f - 1u] = cand.time;
        out.th[f - 1u] = cand.theta0;
        out.y[f - 1u] = cand.y0;
        out.label[f - 1u] = cand.label;
    }
    return out;
}

fn wheel_cos(i: u32) -> F {
    return select(F(-0.5), F(1.0), i == 0u);
}

fn wheel_sin(i: u32) -> F {
    if (i == 1u) {
        return SIN_120;
    } else if (i == 2u) {
        return -SIN_120;
    }
    return 0.0;
}

fn node_ijk(l: u32) -> vec3<u32> {
    let r = grid.rem_base + l;
    let k = grid.k_base + r / grid.slice_len;
    let s = r % grid.slice_len;
    return vec3<u32>(s % grid.nx, s / grid.nx, k);
}

fn node_goal(l: u32) -> P3 {
    let n = node_ijk(l);
    return P3(F(n.x) * grid.h, (F(n.y) - 1.0) * grid.h, -PI + F(n.z) * grid.dtheta);
}

fn rot120(x: F, y: F, rot: u32) -> vec2<F> {
    if (rot == 1u) {
        return vec2<F>(-0.5 * x - SIN_120 * y, SIN_120 * x - 0.5 * y);
    } else if (rot == 2u) {
        return vec2<F>(-0.5 * x + SIN_120 * y, -SIN_120 * x - 0.5 * y);
    }
    return vec2<F>(x, y);
}

fn canonicalize(g: P3) -> Canon {
    let ang = fm_atan2(g.y, g.x);
    let q = floor((-ang + PI / 3.0) / (2.0 * PI / 3.0));
    let rot = u32(((i32(q) % 3) + 3) % 3);
    let p = rot120(g.x, g.y, rot);
    var c = P3(p.x, p.y, g.th);
    var refl = false;
    if (c.y < 0.0 || (c.y == 0.0 && c.th < 0.0)) {
        refl = true;
        c = P3(c.x, -c.y, -c.th);
    }
    return Canon(c, rot, refl);
}

fn inverse(g: P3) -> P3 {
    let sc = fm_sincos(g.th);
    return P3(-(sc.y * g.x + sc.x * g.y), -(-sc.x * g.x + sc.y * g.y), fm_wrap(-g.th));
}

fn unfold_line(rot: u32, refl: bool, theta0: F, y0: F) -> vec2<F> {
    var inv_rot = (3u - rot) % 3u;
    if (refl) {
        inv_rot = rot;
    }
    let t = theta0 - (2.0 * PI / 3.0) * F(inv_rot);
    if (refl) {
        return vec2<F>(-t, -y0);
    }
    return vec2<F>(t, y0);
}

fn apply_line(rot: u32, refl: bool, theta0: F, y0: F) -> vec2<F> {
    let t = theta0 - (2.0 * PI / 3.0) * F(rot);
    if (refl) {
        return vec2<F>(-t, -y0);
    }
    return vec2<F>(t, y0);
}

fn twist(v: vec3<F>) -> vec3<F> {
    return vec3<F>(-(v.y - v.z) * INV_SQRT3, (2.0 / 3.0) * (v.x - 0.5 * v.y - 0.5 * v.z), (v.x + v.y + v.z) * (1.0 / 3.0));
}

// (x, y, θ, sin θ, 1 − cos θ) of the twist's exponential.
struct Exp5 {
    x: F,
    y: F,
    th: F,
    sa: F,
    omc: F,
}

fn twist_exp(tw: vec3<F>, t: F) -> Exp5 {
    let a = tw.z * t;
    let sc = fm_sincos(0.5 * a);
    let sa = 2.0 * sc.x * sc.y;
    let omc = 2.0 * sc.x * sc.x;
    if (abs(tw.z) < 1e-6) {
        return Exp5(tw.x * t, tw.y * t, a, sa, omc);
    }
    let so = sa / tw.z;
    let co = omc / tw.z;
    return Exp5(so * tw.x - co * tw.y, co * tw.x + so * tw.y, a, sa, omc);
}

fn switching(y: F, st: F, ct: F) -> vec3<F> {
    var out = vec3<F>(0.0, 0.0, 0.0);
    for (var i = 0u; i < 3u; i++) {
        out[i] = y - 2.0 * (st * wheel_cos(i) + ct * wheel_sin(i));
    }
    return out;
}

fn lambda0(theta0: F, y0: F) -> F {
    let sc = fm_sincos(theta0);
    let f = switching(y0, sc.x, sc.y);
    return abs(f.x) + abs(f.y) + abs(f.z);
}

fn extremal_controls(y: F, st: F, ct: F) -> vec3<F> {
    let phi = switching(y, st, ct);
    var v = vec3<F>(0.0, 0.0, 0.0);
    for (var i = 0u; i < 3u; i++) {
        v[i] = select(F(1.0), F(-1.0), phi[i] > 0.0);
    }
    for (var i = 0u; i < 3u; i++) {
        if (abs(phi[i]) < ZERO_PHI) {
            let ci = ct * wheel_cos(i) - st * wheel_sin(i);
            var r: F = 0.0;
            for (var j = 0u; j < 3u; j++) {
                if (j != i) {
                    r += (ct * wheel_cos(j) - st * wheel_sin(j) - ci) * v[j];
                }
            }
            v[i] = select(F(1.0), F(-1.0), r > 0.0);
        }
    }
    return v;
}

fn next_switch(y: F, st: F, ct: F, v: vec3<F>, tw: vec3<F>, i: u32) -> F {
    let bx = -2.0 * wheel_cos(i);
    let by = -2.0 * wheel_sin(i);
    let want = v[i];
    if (abs(tw.z) < 1e-6) {
        let rate = st * tw.x + ct * tw.y;
        if (rate * want <= 0.0) {
            return BIG;
        }
        let sy = y + st * bx + ct * by;
        return max(-sy / rate, 0.0);
    }
    let icx = -tw.y / tw.z;
    let icy = tw.x / tw.z;
    let ex = bx - icx;
    let ey = by - icy;
    let dx = ct * ex - st * ey;
    let dy = st * ex + ct * ey;
    let cy = y + st * icx + ct * icy;
    let rho = sqrt(ex * ex + ey * ey);
    if (rho < 1e-6 || abs(cy) >= rho) {
        return BIG;
    }
    let alpha = fm_atan2(dy, dx);
    let s = fm_asin(-cy / rho);
    var psi = PI - s;
    if (tw.z * want > 0.0) {
        psi = s;
    }
    let period = TWO_PI / abs(tw.z);
    var dt = fm_rem_euclid((psi - alpha) / tw.z, period);
    if (dt > period - SWITCH_EPS) {
        dt = 0.0;
    }
    return dt;
}

struct Switch {
    dt: F,
    who: u32,
}

// The first switch of any wheel from line offset `y` and heading (as
// `sin θ`, `cos θ`) under controls `v` (twist `tw`): its time and wheel, or
// (`BIG`, 3).
fn earliest_switch(y: F, st: F, ct: F, v: vec3<F>, tw: vec3<F>) -> Switch {
    var best = Switch(BIG, 3u);
    for (var i = 0u; i < 3u; i++) {
        let d = next_switch(y, st, ct, v, tw, i);
        if (d < best.dt) {
            best = Switch(d, i);
        }
    }
    return best;
}

struct End {
    g: P3,
    rate: P3,
    d_theta0: P3,
    d_y0: P3,
    ok: bool,
}

fn line_velocity(v: vec3<F>, st: F, ct: F) -> vec3<F> {
    let tw = twist(v);
    return vec3<F>(ct * tw.x - st * tw.y, st * tw.x + ct * tw.y, tw.z);
}

fn extremal_end(theta0: F, y0: F, t_total: F) -> End {
    let zero = P3(0.0, 0.0, 0.0);
    if (!(t_total >= 0.0)) {
        return End(zero, zero, zero, zero, false);
    }
    var px: F = 0.0;
    var py = y0;
    var pth = fm_wrap(theta0);
    let sc0 = fm_sincos(pth);
    let s0 = sc0.x;
    let c0 = sc0.y;
    var v = extremal_controls(y0, s0, c0);
    var sx = vec2<F>(0.0, 0.0);
    var sy = vec2<F>(0.0, 1.0);
    var sth = vec2<F>(1.0, 0.0);
    var st = s0;
    var ct = c0;
    var t: F = 0.0;
    var n = 0u;
    var done = false;
    while (!done && n < MAX_PIECES) {
        let tw = twist(v);
        let sw = earliest_switch(py, st, ct, v, tw);
        let dt = sw.dt;
        let who = sw.who;
        let rest = t_total - t;
        var stp = dt;
        if (dt >= rest) {
            stp = rest;
            done = true;
        }
        let d = twist_exp(tw, stp);
        let dx = ct * d.x - st * d.y;
        let dy = st * d.x + ct * d.y;
        px += dx;
        py += dy;
        pth = fm_wrap(pth + d.th);
        for (var c = 0u; c < 2u; c++) {
            sx[c] -= dy * sth[c];
            sy[c] += dx * sth[c];
        }
        t += stp;
        n += 1u;
        let sc = fm_sincos(pth);
        st = sc.x;
        ct = sc.y;
        if (!done && who < 3u) {
            let fm = line_velocity(v, st, ct);
            v[who] = -v[who];
            let fp = line_velocity(v, st, ct);
            let gth = -2.0 * (ct * wheel_cos(who) - st * wheel_sin(who));
            let den = fm.y + gth * fm.z;
            if (abs(den) > SALTATION_MIN) {
                for (var c = 0u; c < 2u; c++) {
                    let k = (sy[c] + gth * sth[c]) / den;
                    sx[c] += (fp.x - fm.x) * k;
                    sy[c] += (fp.y - fm.y) * k;
                    sth[c] += (fp.z - fm.z) * k;
                }
            }
        }
    }
    let yy = py - y0;
    let g = P3(c0 * px + s0 * yy, -s0 * px + c0 * yy, fm_wrap(pth - fm_wrap(theta0)));
    let tw = twist(v);
    let sg = fm_sincos(g.th);
    let rate = P3(sg.y * tw.x - sg.x * tw.y, sg.x * tw.x + sg.y * tw.y, tw.z);
    let d_theta0 = P3(c0 * sx.x + s0 * sy.x + g.y, -s0 * sx.x + c0 * sy.x - g.x, sth.x - 1.0);
    let d_y0 = P3(c0 * sx.y + s0 * (sy.y - 1.0), -s0 * sx.y + c0 * (sy.y - 1.0), sth.y);
    return End(g, rate, d_theta0, d_y0, done);
}
