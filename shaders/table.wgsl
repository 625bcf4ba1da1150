// GPU table builder: per-node candidate families in f32.
//
// Every function here has a CPU twin of the same name in `src/kernels/`
// (Rust), with the same structure and the same constants (checked by
// `tests/wgsl.rs`); the entry points `tangent_node` and `refine_node` are the
// twins `kernels::tangent::tangent_node` and `kernels::refine::refine_node`
// (their per-node bodies are `tangent_eval` and `refine_eval` here). The
// elementary functions of `kernels::fmath` carry an `fm_` prefix here, since
// WGSL has built-ins of those names.
//
// Entry points (one dispatch per tile, `count` nodes, local index
// `gid.x + gid.y * row_stride`):
//   goal_node    — the node's goal into `records` (plumbing probe);
//   tangent_node — spin or tangent-walk record into `tan_out`, negative-dwell
//                  roots into `tan_seeds`;
//   refine_node  — roll/shuffle search from atlas and tangent seeds, the
//                  node's final record into `records`;
//   sweep_node   — one neighbour sweep (twin `kernels::sweep::sweep_node`):
//                  invocation `a < n_active` retries the stored extremals of
//                  the six face neighbours of window node `sweep_active[a]`
//                  (records in `sweep_in`) and writes its record to
//                  `sweep_out[a]`.

// ---------------------------------------------------------------- constants

const BIG: f32 = 1.0e30;
const MAX_PIECES: u32 = 24u;
const SWITCH_EPS: f32 = 1.0e-4;
const SPIN_EPS: f32 = 1.0e-6;
const INTERVAL_EPS: f32 = 4.0e-6;
const SAMPLES: u32 = 16u;
const BISECT_ITERS: u32 = 40u;
const ROOT_TOL: f32 = 1.0e-4;
const DWELL_TOL: f32 = 4.0e-6;
const DWELL_SPEED: f32 = 1.1547005;
const TAN_SEEDS: u32 = 4u;
const MAX_SEEDS: u32 = 24u;
const SEED_SLACK: f32 = 1.0;
const NEWTON_ITERS: u32 = 20u;
const GIVE_UP_ITER: u32 = 5u;
const LM_TRIES: u32 = 8u;
const POLISH: f32 = 2.0e-6;
const ACCEPT: f32 = 2.0e-4;
const LAMBDA_TANGENT: f32 = 3.4641016;
const REVERSE_MARGIN: f32 = 1.0e-5;
const SWEEP_MARGIN: f32 = 1.0e-4;
const NO_NODE: u32 = 0xFFFFFFFFu;
const WORD_SLACK: f32 = 0.2;
const WORD_DWELL: f32 = 0.5;
const WORDS_HINT: u32 = 512u;
const BIN: f32 = 0.2;
const WORKGROUP_SIZE: u32 = 64u;

const PI: f32 = 3.1415927;
const TWO_PI: f32 = 6.2831855;
const HALF_PI: f32 = 1.5707964;
const THIRD_PI: f32 = 1.0471976;
const QUARTER_PI: f32 = 0.7853982;
const TWO_OVER_PI: f32 = 0.63661977;
const DP1: f32 = 1.5703125;
const DP2: f32 = 4.837513e-4;
const DP3: f32 = 7.54979e-8;
const INV_SQRT3: f32 = 0.57735026;
const SIN_120: f32 = 0.8660254;

// ------------------------------------------------------------------ structs

struct GridParams {
    h: f32,
    dtheta: f32,
    extent: f32,
    generic_radius: f32,
    nx: u32,
    ny: u32,
    nt: u32,
    slice_len: u32,
    k_base: u32,
    rem_base: u32,
    count: u32,
    row_stride: u32,
    first_lo: u32,
    first_hi: u32,
    n_active: u32,
    pad1: u32,
}

struct ArcEntry {
    piece: array<vec4<f32>, 3>,
    cum_w: vec4<f32>,
    cum_t: vec4<f32>,
    cum_x: vec4<f32>,
    cum_y: vec4<f32>,
    cum_th: vec4<f32>,
    cum_sin: vec4<f32>,
    cum_cos: vec4<f32>,
    info: vec4<f32>,
    link: vec4<u32>,
}

struct ArcTable {
    arcs: array<ArcEntry, 12>,
}

struct Seed {
    theta0: f32,
    y0: f32,
    t: f32,
}

struct TanSeed {
    theta0: f32,
    y0: f32,
    t: f32,
    end_theta: f32,
    end_y: f32,
    dwell: f32,
    p1: f32,
    p2: f32,
}

struct NodeRecord {
    time: f32,
    theta0: f32,
    y0: f32,
    label: u32,
}

@group(0) @binding(0) var<uniform> grid: GridParams;
@group(0) @binding(1) var<uniform> arcs: ArcTable;
@group(0) @binding(2) var<storage, read> atlas_keys: array<vec2<u32>>;
@group(0) @binding(3) var<storage, read> atlas_starts: array<u32>;
@group(0) @binding(4) var<storage, read> atlas_seeds: array<Seed>;
@group(0) @binding(5) var<storage, read_write> tan_out: array<NodeRecord>;
@group(0) @binding(6) var<storage, read_write> tan_seeds: array<TanSeed>;
@group(0) @binding(7) var<storage, read_write> records: array<NodeRecord>;
// The sweep's own bindings (its pipeline binds only 0 and these).
@group(0) @binding(8) var<storage, read> sweep_active: array<u32>;
@group(0) @binding(9) var<storage, read> sweep_in: array<NodeRecord>;
@group(0) @binding(10) var<storage, read_write> sweep_out: array<NodeRecord>;

// -------------------------------------------------------------------- fmath

fn fm_sincos(x: f32) -> vec2<f32> {
    let k = floor(x * TWO_OVER_PI + 0.5);
    let r = ((x - k * DP1) - k * DP2) - k * DP3;
    let z = r * r;
    let s = ((-1.9515296e-4 * z + 8.332161e-3) * z - 1.6666655e-1) * z * r + r;
    let c = ((2.4433157e-5 * z - 1.3887316e-3) * z + 4.1666646e-2) * z * z - 0.5 * z + 1.0;
    let q = i32(k) & 3;
    if (q == 0) {
        return vec2<f32>(s, c);
    } else if (q == 1) {
        return vec2<f32>(c, -s);
    } else if (q == 2) {
        return vec2<f32>(-s, -c);
    }
    return vec2<f32>(-c, s);
}

fn fm_atan(x: f32) -> f32 {
    var sgn = 1.0;
    if (x < 0.0) {
        sgn = -1.0;
    }
    var a = abs(x);
    var y = 0.0;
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

fn fm_atan2(y: f32, x: f32) -> f32 {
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

fn fm_asin(x: f32) -> f32 {
    var sgn = 1.0;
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
    var p = ((((4.21632e-2 * z + 2.418131e-2) * z + 4.5470026e-2) * z + 7.4953003e-2) * z + 1.6666752e-1)
        * z * xx + xx;
    if (big) {
        p = HALF_PI - (p + p);
    }
    return sgn * p;
}

fn fm_wrap(a: f32) -> f32 {
    return a - TWO_PI * floor((a + PI) / TWO_PI);
}

fn fm_rem_euclid(x: f32, m: f32) -> f32 {
    return x - m * floor(x / m);
}

// ------------------------------------------------------------------- common

struct P3 {
    x: f32,
    y: f32,
    th: f32,
}

struct Canon {
    c: P3,
    rot: u32,
    refl: bool,
}

fn wheel_cos(i: u32) -> f32 {
    return select(-0.5, 1.0, i == 0u);
}

fn wheel_sin(i: u32) -> f32 {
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
    return P3(f32(n.x) * grid.h, (f32(n.y) - 1.0) * grid.h, -PI + f32(n.z) * grid.dtheta);
}

fn rot120(x: f32, y: f32, rot: u32) -> vec2<f32> {
    if (rot == 1u) {
        return vec2<f32>(-0.5 * x - SIN_120 * y, SIN_120 * x - 0.5 * y);
    } else if (rot == 2u) {
        return vec2<f32>(-0.5 * x + SIN_120 * y, -SIN_120 * x - 0.5 * y);
    }
    return vec2<f32>(x, y);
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

fn unfold_line(rot: u32, refl: bool, theta0: f32, y0: f32) -> vec2<f32> {
    var inv_rot = (3u - rot) % 3u;
    if (refl) {
        inv_rot = rot;
    }
    let t = theta0 - (2.0 * PI / 3.0) * f32(inv_rot);
    if (refl) {
        return vec2<f32>(-t, -y0);
    }
    return vec2<f32>(t, y0);
}

fn apply_line(rot: u32, refl: bool, theta0: f32, y0: f32) -> vec2<f32> {
    let t = theta0 - (2.0 * PI / 3.0) * f32(rot);
    if (refl) {
        return vec2<f32>(-t, -y0);
    }
    return vec2<f32>(t, y0);
}

fn twist(v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(-(v.y - v.z) * INV_SQRT3, (2.0 / 3.0) * (v.x - 0.5 * v.y - 0.5 * v.z), (v.x + v.y + v.z) * (1.0 / 3.0));
}

// (x, y, θ, sin θ, 1 − cos θ) of the twist's exponential.
struct Exp5 {
    x: f32,
    y: f32,
    th: f32,
    sa: f32,
    omc: f32,
}

fn twist_exp(tw: vec3<f32>, t: f32) -> Exp5 {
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

fn switching(y: f32, st: f32, ct: f32) -> vec3<f32> {
    var out = vec3<f32>(0.0, 0.0, 0.0);
    for (var i = 0u; i < 3u; i++) {
        out[i] = y - 2.0 * (st * wheel_cos(i) + ct * wheel_sin(i));
    }
    return out;
}

fn lambda0(theta0: f32, y0: f32) -> f32 {
    let sc = fm_sincos(theta0);
    let f = switching(y0, sc.x, sc.y);
    return abs(f.x) + abs(f.y) + abs(f.z);
}

fn extremal_controls(y: f32, st: f32, ct: f32) -> vec3<f32> {
    let phi = switching(y, st, ct);
    var v = vec3<f32>(0.0, 0.0, 0.0);
    for (var i = 0u; i < 3u; i++) {
        v[i] = select(1.0, -1.0, phi[i] > 0.0);
    }
    for (var i = 0u; i < 3u; i++) {
        if (abs(phi[i]) < 1e-6) {
            let ci = ct * wheel_cos(i) - st * wheel_sin(i);
            var r = 0.0;
            for (var j = 0u; j < 3u; j++) {
                if (j != i) {
                    r += (ct * wheel_cos(j) - st * wheel_sin(j) - ci) * v[j];
                }
            }
            v[i] = select(1.0, -1.0, r > 0.0);
        }
    }
    return v;
}

fn next_switch(y: f32, st: f32, ct: f32, v: vec3<f32>, tw: vec3<f32>, i: u32) -> f32 {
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

struct End {
    g: P3,
    rate: P3,
    d_theta0: P3,
    d_y0: P3,
    ok: bool,
}

fn line_velocity(v: vec3<f32>, st: f32, ct: f32) -> vec3<f32> {
    let tw = twist(v);
    return vec3<f32>(ct * tw.x - st * tw.y, st * tw.x + ct * tw.y, tw.z);
}

fn extremal_end(theta0: f32, y0: f32, t_total: f32) -> End {
    let zero = P3(0.0, 0.0, 0.0);
    if (!(t_total >= 0.0)) {
        return End(zero, zero, zero, zero, false);
    }
    var px = 0.0;
    var py = y0;
    var pth = fm_wrap(theta0);
    let sc0 = fm_sincos(pth);
    let s0 = sc0.x;
    let c0 = sc0.y;
    var v = extremal_controls(y0, s0, c0);
    var sx = vec2<f32>(0.0, 0.0);
    var sy = vec2<f32>(0.0, 1.0);
    var sth = vec2<f32>(1.0, 0.0);
    var st = s0;
    var ct = c0;
    var t = 0.0;
    var n = 0u;
    var done = false;
    while (!done && n < MAX_PIECES) {
        let tw = twist(v);
        var dt = BIG;
        var who = 3u;
        for (var i = 0u; i < 3u; i++) {
            let d = next_switch(py, st, ct, v, tw, i);
            if (d < dt) {
                dt = d;
                who = i;
            }
        }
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
            if (abs(den) > 1e-7) {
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

// ------------------------------------------------------------------ tangent

struct ArcPose {
    x: f32,
    y: f32,
    th: f32,
    s: f32,
    c: f32,
}

fn arc_piece(e: u32, w: f32) -> u32 {
    let np = arcs.arcs[e].link.z;
    var k = 0u;
    while (k + 1u < np && w > arcs.arcs[e].cum_w[k + 1u]) {
        k += 1u;
    }
    return k;
}

fn arc_time_at(e: u32, w: f32) -> f32 {
    let k = arc_piece(e, w);
    return arcs.arcs[e].cum_t[k] + (w - arcs.arcs[e].cum_w[k]) / abs(arcs.arcs[e].piece[k].z);
}

fn arc_pose_at(e: u32, w: f32) -> ArcPose {
    let k = arc_piece(e, w);
    let pc = arcs.arcs[e].piece[k];
    let tw = vec3<f32>(pc.x, pc.y, pc.z);
    let dt = (w - arcs.arcs[e].cum_w[k]) / abs(pc.z);
    let d = twist_exp(tw, dt);
    let sk = arcs.arcs[e].cum_sin[k];
    let ck = arcs.arcs[e].cum_cos[k];
    let ca = 1.0 - d.omc;
    return ArcPose(
        arcs.arcs[e].cum_x[k] + ck * d.x - sk * d.y,
        arcs.arcs[e].cum_y[k] + sk * d.x + ck * d.y,
        arcs.arcs[e].cum_th[k] + d.th,
        sk * ca + ck * d.sa,
        ck * ca - sk * d.sa,
    );
}

struct TanBest {
    time: f32,
    theta0: f32,
    y0: f32,
    walk: u32,
    neg: array<TanSeed, 4>,
    n_neg: u32,
}

fn no_seed() -> TanSeed {
    return TanSeed(0.0, 0.0, BIG, 0.0, 0.0, 0.0, 0.0, 0.0);
}

fn neg_insert(best: ptr<function, TanBest>, s: TanSeed) {
    let cap = TAN_SEEDS;
    if ((*best).n_neg == cap && s.t >= (*best).neg[cap - 1u].t) {
        return;
    }
    var k = min((*best).n_neg, cap - 1u);
    if ((*best).n_neg < cap) {
        (*best).n_neg += 1u;
    }
    while (k > 0u && (*best).neg[k - 1u].t > s.t) {
        (*best).neg[k] = (*best).neg[k - 1u];
        k -= 1u;
    }
    (*best).neg[k] = s;
}

struct WalkEq {
    first: u32,
    last: u32,
    interior_t: f32,
    x_last_node: f32,
    a: f32,
    b: f32,
    walk: u32,
}

fn walk_resid(g: P3, q: WalkEq, u0: f32) -> f32 {
    let w1 = clamp(q.a + q.b * u0, 0.0, THIRD_PI);
    let s = arc_pose_at(q.first, u0);
    let e = arc_pose_at(q.last, w1);
    return e.y - s.y - (g.x * s.s + g.y * s.c);
}

fn walk_emit(g: P3, q: WalkEq, u0: f32, best: ptr<function, TanBest>) {
    let w1 = clamp(q.a + q.b * u0, 0.0, THIRD_PI);
    let s = arc_pose_at(q.first, u0);
    let e = arc_pose_at(q.last, w1);
    let scale = 1.0 + abs(g.x) + abs(g.y);
    let f = e.y - s.y - (g.x * s.s + g.y * s.c);
    if (abs(f) > ROOT_TOL * scale) {
        return;
    }
    let dx_arcs = (q.x_last_node + e.x) - s.x;
    let along = g.x * s.c - g.y * s.s;
    let dwell = (dx_arcs - along) / DWELL_SPEED;
    let t_arcs = (arcs.arcs[q.first].info.y - arc_time_at(q.first, u0)) + q.interior_t + arc_time_at(q.last, w1);
    let time = t_arcs + max(dwell, 0.0);
    if (dwell >= -DWELL_TOL * scale) {
        if (time < (*best).time) {
            (*best).time = time;
            (*best).theta0 = s.th;
            (*best).y0 = s.y;
            (*best).walk = q.walk;
        }
    } else {
        neg_insert(best, TanSeed(s.th, s.y, time, e.th, e.y, dwell, 0.0, 0.0));
    }
}

fn walk_bisect(g: P3, q: WalkEq, x0_in: f32, x1_in: f32, f0_in: f32, f1_in: f32) -> f32 {
    var x0 = x0_in;
    var x1 = x1_in;
    var f0 = f0_in;
    var f1 = f1_in;
    for (var it = 0u; it < BISECT_ITERS; it++) {
        let xm = 0.5 * (x0 + x1);
        if (xm <= x0 || xm >= x1) {
            break;
        }
        let fm = walk_resid(g, q, xm);
        if (fm == 0.0) {
            return xm;
        }
        if ((fm > 0.0) == (f0 > 0.0)) {
            x0 = xm;
            f0 = fm;
        } else {
            x1 = xm;
            f1 = fm;
        }
    }
    if (abs(f0) <= abs(f1)) {
        return x0;
    }
    return x1;
}

fn next_arc(prev: u32, keep: bool) -> u32 {
    var dir = -arcs.arcs[prev].info.x;
    if (keep) {
        dir = arcs.arcs[prev].info.x;
    }
    return arcs.arcs[prev].link.y * 2u + select(0u, 1u, dir > 0.0);
}

fn tangent_search(g: P3) -> TanBest {
    var best: TanBest;
    best.time = BIG;
    best.theta0 = 0.0;
    best.y0 = 0.0;
    best.walk = 0u;
    for (var k = 0u; k < TAN_SEEDS; k++) {
        best.neg[k] = no_seed();
    }
    best.n_neg = 0u;
    for (var code = 0u; code < 512u; code++) {
        let first = code & 15u;
        let len = ((code >> 4u) & 3u) + 2u;
        let keep = code >> 6u;
        if (first >= 12u || len > 4u || keep >= (1u << (len - 1u))) {
            continue;
        }
        var cur = first;
        var interior_t = 0.0;
        var interior_x = 0.0;
        var heading = 0.0;
        for (var k = 1u; k < len; k++) {
            heading += arcs.arcs[cur].info.x * THIRD_PI;
            cur = next_arc(cur, ((keep >> (k - 1u)) & 1u) == 1u);
            if (k + 1u < len) {
                interior_t += arcs.arcs[cur].info.y;
                interior_x += arcs.arcs[cur].info.z;
            }
        }
        if (interior_t >= best.time) {
            continue;
        }
        let d0 = arcs.arcs[first].info.x;
        let dn = arcs.arcs[cur].info.x;
        for (var m = -2; m <= 2; m++) {
            let tgt = g.th + TWO_PI * f32(m) - heading;
            let a = dn * tgt;
            let b = dn * d0;
            let c1 = (0.0 - a) / b;
            let c2 = (THIRD_PI - a) / b;
            let lo = max(min(c1, c2), 0.0);
            var hi = min(max(c1, c2), THIRD_PI);
            if (lo > hi + INTERVAL_EPS) {
                continue;
            }
            hi = max(hi, lo);
            let q = WalkEq(first, cur, interior_t, arcs.arcs[first].info.z + interior_x, a, b, code);
            if (hi - lo < INTERVAL_EPS) {
                walk_emit(g, q, lo, &best);
                continue;
            }
            var prev_u = lo;
            var prev_f = walk_resid(g, q, lo);
            if (prev_f == 0.0) {
                walk_emit(g, q, lo, &best);
            }
            for (var k = 1u; k <= SAMPLES; k++) {
                let u = lo + (hi - lo) * (f32(k) / f32(SAMPLES));
                let f = walk_resid(g, q, u);
                if (f == 0.0) {
                    walk_emit(g, q, u, &best);
                }
                if (prev_f != 0.0 && f != 0.0 && (prev_f > 0.0) != (f > 0.0)) {
                    let r = walk_bisect(g, q, prev_u, u, prev_f, f);
                    walk_emit(g, q, r, &best);
                }
                prev_u = u;
                prev_f = f;
            }
        }
    }
    return best;
}

struct TangentOut {
    rec: NodeRecord,
    seeds: array<TanSeed, 4>,
}

fn tangent_eval(l: u32) -> TangentOut {
    var out: TangentOut;
    let g = node_goal(l);
    if (sqrt(g.x * g.x + g.y * g.y) <= SPIN_EPS) {
        out.rec = NodeRecord(abs(fm_wrap(g.th)), 0.0, 0.0, 0u);
        for (var k = 0u; k < TAN_SEEDS; k++) {
            out.seeds[k] = no_seed();
        }
        return out;
    }
    let cn = canonicalize(g);
    let best = tangent_search(cn.c);
    let line = unfold_line(cn.rot, cn.refl, best.theta0, best.y0);
    out.rec = NodeRecord(best.time, line.x, line.y, 3u | (best.walk << 16u));
    out.seeds = best.neg;
    return out;
}

// ------------------------------------------------------------------- refine

fn bin_level(r: f32) -> u32 {
    if (r >= 1.0) {
        return 0u;
    }
    let bits = bitcast<u32>(r);
    let e = i32((bits >> 23u) & 0xffu) - 127;
    let mant = bits & 0x7fffffu;
    var f = -e - 1;
    if (mant == 0u) {
        f = -e;
    }
    return u32(clamp(f + 1, 1, 30));
}

fn key_field(v: f32, s: f32) -> u32 {
    return u32(i32(clamp(floor(v / s), -30000.0, 30000.0)) + 32768);
}

// Keys are (lo, hi) words of the atlas's u64 keys.
fn bin_key(c: P3) -> vec2<u32> {
    let r = max(sqrt(c.x * c.x + c.y * c.y), abs(c.th));
    let level = bin_level(r);
    let s = BIN / f32(1u << level);
    let hi = (level << 16u) | key_field(c.x, s);
    let lo = (key_field(c.y, s) << 16u) | key_field(c.th, s);
    return vec2<u32>(lo, hi);
}

fn neighbour_key(key: vec2<u32>, n: u32) -> vec2<u32> {
    let d = select(0xFFFFu, 1u, (n & 1u) == 0u);
    let lo = key.x;
    let hi = key.y;
    if (n < 2u) {
        let f = (hi + d) & 0xFFFFu;
        return vec2<u32>(lo, (hi & 0xFFFF0000u) | f);
    } else if (n < 4u) {
        let f = ((lo >> 16u) + d) & 0xFFFFu;
        return vec2<u32>((lo & 0xFFFFu) | (f << 16u), hi);
    }
    let f = (lo + d) & 0xFFFFu;
    return vec2<u32>((lo & 0xFFFF0000u) | f, hi);
}

fn key_less(a: vec2<u32>, b: vec2<u32>) -> bool {
    return a.y < b.y || (a.y == b.y && a.x < b.x);
}

fn find_bin(key: vec2<u32>) -> vec2<u32> {
    let nb = arrayLength(&atlas_keys);
    var lo = 0u;
    var hi = nb;
    while (lo < hi) {
        let mid = (lo + hi) / 2u;
        if (key_less(atlas_keys[mid], key)) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    if (lo < nb && all(atlas_keys[lo] == key)) {
        return vec2<u32>(atlas_starts[lo], atlas_starts[lo + 1u]);
    }
    return vec2<u32>(0u, 0u);
}

struct SeedList {
    s: array<vec3<f32>, 24>,
    n: u32,
}

fn seed_insert(list: ptr<function, SeedList>, s: vec3<f32>) {
    let cap = MAX_SEEDS;
    if ((*list).n == cap && s.z >= (*list).s[cap - 1u].z) {
        return;
    }
    var k = min((*list).n, cap - 1u);
    if ((*list).n < cap) {
        (*list).n += 1u;
    }
    while (k > 0u && (*list).s[k - 1u].z > s.z) {
        (*list).s[k] = (*list).s[k - 1u];
        k -= 1u;
    }
    (*list).s[k] = s;
}

fn collect_seeds(c: P3) -> SeedList {
    var list: SeedList;
    list.n = 0u;
    let key = bin_key(c);
    for (var n = 0u; n < 7u; n++) {
        var k = key;
        if (n > 0u) {
            k = neighbour_key(key, n - 1u);
        }
        let ab = find_bin(k);
        for (var i = ab.x; i < ab.y; i++) {
            let sd = atlas_seeds[i];
            seed_insert(&list, vec3<f32>(sd.theta0, sd.y0, sd.t));
        }
    }
    return list;
}

struct Resid {
    r: vec3<f32>,
    jac: mat3x3<f32>, // columns θ0, y0, T; jac[col][row]
    ok: bool,
}

fn residual(z: vec3<f32>, g: P3) -> Resid {
    let e = extremal_end(z.x, z.y, z.z);
    let jac = mat3x3<f32>(
        vec3<f32>(e.d_theta0.x, e.d_theta0.y, e.d_theta0.th),
        vec3<f32>(e.d_y0.x, e.d_y0.y, e.d_y0.th),
        vec3<f32>(e.rate.x, e.rate.y, e.rate.th),
    );
    return Resid(vec3<f32>(e.g.x - g.x, e.g.y - g.y, fm_wrap(e.g.th - g.th)), jac, e.ok);
}

fn norm3(r: vec3<f32>) -> f32 {
    return sqrt(r.x * r.x + r.y * r.y + r.z * r.z);
}

// Matrices as rows: a[r][c] is row r.
struct M3 {
    r0: vec3<f32>,
    r1: vec3<f32>,
    r2: vec3<f32>,
}

fn det3(a: M3) -> f32 {
    return a.r0.x * (a.r1.y * a.r2.z - a.r1.z * a.r2.y) - a.r0.y * (a.r1.x * a.r2.z - a.r1.z * a.r2.x)
        + a.r0.z * (a.r1.x * a.r2.y - a.r1.y * a.r2.x);
}

struct Solve3 {
    x: vec3<f32>,
    ok: bool,
}

fn solve3(a: M3, b: vec3<f32>) -> Solve3 {
    let det = det3(a);
    if (!(abs(det) >= 1e-30 && abs(det) <= 1e30)) {
        return Solve3(vec3<f32>(0.0, 0.0, 0.0), false);
    }
    var x = vec3<f32>(0.0, 0.0, 0.0);
    for (var c = 0u; c < 3u; c++) {
        var m = a;
        m.r0[c] = b.x;
        m.r1[c] = b.y;
        m.r2[c] = b.z;
        x[c] = det3(m) / det;
    }
    return Solve3(x, true);
}

struct Sol {
    theta0: f32,
    y0: f32,
    t: f32,
    ok: bool,
}

fn refine_seed(seed: vec3<f32>, g: P3, t_cap: f32) -> Sol {
    let fail = Sol(0.0, 0.0, 0.0, false);
    var z = seed;
    let first = residual(z, g);
    if (!first.ok) {
        return fail;
    }
    var r = first.r;
    var jac = first.jac;
    var rn = norm3(r);
    let r0 = rn;
    var mu = 1e-3;
    for (var it = 0u; it < NEWTON_ITERS; it++) {
        if (rn < POLISH) {
            break;
        }
        if (it == GIVE_UP_ITER && rn > 0.25 * r0 && rn > ACCEPT) {
            return fail;
        }
        // JᵀJ (symmetric) and Jᵀr: column i of J is jac[i].
        let jtj = M3(
            vec3<f32>(dot(jac[0], jac[0]), dot(jac[0], jac[1]), dot(jac[0], jac[2])),
            vec3<f32>(dot(jac[1], jac[0]), dot(jac[1], jac[1]), dot(jac[1], jac[2])),
            vec3<f32>(dot(jac[2], jac[0]), dot(jac[2], jac[1]), dot(jac[2], jac[2])),
        );
        let jtr = vec3<f32>(dot(jac[0], r), dot(jac[1], r), dot(jac[2], r));
        var improved = false;
        for (var tr = 0u; tr < LM_TRIES; tr++) {
            var a = jtj;
            a.r0.x += mu * (jtj.r0.x + 1e-9);
            a.r1.y += mu * (jtj.r1.y + 1e-9);
            a.r2.z += mu * (jtj.r2.z + 1e-9);
            let sv = solve3(a, -jtr);
            if (!sv.ok) {
                mu *= 10.0;
                continue;
            }
            let d = sv.x;
            let nd = norm3(d);
            var scale = 1.0;
            if (nd > 0.5) {
                scale = 0.5 / nd;
            }
            let zn = vec3<f32>(z.x + d.x * scale, clamp(z.y + d.y * scale, -2.2, 2.2), max(z.z + d.z * scale, 0.0));
            if (zn.z > t_cap) {
                return fail;
            }
            let rv = residual(zn, g);
            if (rv.ok) {
                let nn = norm3(rv.r);
                if (nn < rn) {
                    z = zn;
                    r = rv.r;
                    jac = rv.jac;
                    rn = nn;
                    mu = max(mu * 0.3, 1e-12);
                    improved = true;
                    break;
                }
            }
            mu *= 8.0;
        }
        if (!improved) {
            break;
        }
    }
    return Sol(z.x, z.y, z.z, rn < ACCEPT);
}

fn generic_family(theta0: f32, y0: f32) -> u32 {
    if (lambda0(theta0, y0) > LAMBDA_TANGENT) {
        return 1u;
    }
    return 2u;
}

fn try_seed(sd: vec3<f32>, goal: P3, best: ptr<function, f32>, margin: f32) -> Sol {
    let bound = *best;
    let none = Sol(0.0, 0.0, 0.0, false);
    if (sd.z > bound + SEED_SLACK) {
        return none;
    }
    let sol = refine_seed(sd, goal, bound + SEED_SLACK);
    if (sol.ok && sol.t < bound - margin) {
        *best = sol.t;
        return sol;
    }
    return none;
}

fn generic_record(sol: Sol, cn: Canon) -> NodeRecord {
    let line = unfold_line(cn.rot, cn.refl, sol.theta0, sol.y0);
    return NodeRecord(sol.t, line.x, line.y, generic_family(sol.theta0, sol.y0));
}

fn reversed_record(sol: Sol, cr: Canon, ci: P3, cn: Canon) -> NodeRecord {
    let la = unfold_line(cr.rot, cr.refl, sol.theta0, sol.y0);
    let sc = fm_sincos(la.x);
    let ey = la.y + sc.x * ci.x + sc.y * ci.y;
    let tr = fm_wrap(la.x + ci.th + PI);
    let line = unfold_line(cn.rot, cn.refl, tr, -ey);
    return NodeRecord(sol.t, line.x, line.y, generic_family(sol.theta0, sol.y0) | (1u << 8u));
}

fn refine_eval(l: u32) -> NodeRecord {
    let tan = tan_out[l];
    if ((tan.label & 0xFFu) == 0u) {
        return tan;
    }
    let g = node_goal(l);
    let cn = canonicalize(g);
    let c = cn.c;
    if (sqrt(c.x * c.x + c.y * c.y) > grid.generic_radius) {
        return tan;
    }
    var best = tan.time;
    var rec = tan;
    var list = collect_seeds(c);
    for (var k = 0u; k < list.n; k++) {
        let sol = try_seed(list.s[k], c, &best, 0.0);
        if (sol.ok) {
            rec = generic_record(sol, cn);
        }
    }
    for (var k = 0u; k < TAN_SEEDS; k++) {
        let ts = tan_seeds[l * TAN_SEEDS + k];
        if (ts.t < BIG) {
            let sol = try_seed(vec3<f32>(ts.theta0, ts.y0, ts.t), c, &best, 0.0);
            if (sol.ok) {
                rec = generic_record(sol, cn);
            }
        }
    }
    let ci = inverse(c);
    let cr = canonicalize(ci);
    list = collect_seeds(cr.c);
    for (var k = 0u; k < list.n; k++) {
        let sol = try_seed(list.s[k], cr.c, &best, REVERSE_MARGIN);
        if (sol.ok) {
            rec = reversed_record(sol, cr, ci, cn);
        }
    }
    for (var k = 0u; k < TAN_SEEDS; k++) {
        let ts = tan_seeds[l * TAN_SEEDS + k];
        if (ts.t < BIG) {
            let line = apply_line(cr.rot, cr.refl, fm_wrap(ts.end_theta + PI), -ts.end_y);
            let sol = try_seed(vec3<f32>(line.x, line.y, ts.t), cr.c, &best, REVERSE_MARGIN);
            if (sol.ok) {
                rec = reversed_record(sol, cr, ci, cn);
            }
        }
    }
    return words_hint(rec, l);
}

fn words_hint(rec: NodeRecord, l: u32) -> NodeRecord {
    var out = rec;
    for (var k = 0u; k < TAN_SEEDS; k++) {
        let ts = tan_seeds[l * TAN_SEEDS + k];
        if (ts.t < BIG && ts.dwell < 0.0 && ts.dwell > -WORD_DWELL
            && ts.t + ts.dwell - WORD_SLACK < rec.time) {
            out.label = out.label | WORDS_HINT;
        }
    }
    return out;
}

// ------------------------------------------------------------------- sweep

fn neighbour_local(l: u32, face: u32) -> u32 {
    let n = node_ijk(l);
    let i = n.x;
    let j = n.y;
    let k = n.z;
    let wrap_span = (grid.nt - 1u) * grid.slice_len;
    var m = NO_NODE;
    if (face == 0u) {
        if (i + 1u < grid.nx) {
            m = l + 1u;
        }
    } else if (face == 1u) {
        if (i > 0u) {
            m = l - 1u;
        }
    } else if (face == 2u) {
        if (j + 1u < grid.ny) {
            m = l + grid.nx;
        }
    } else if (face == 3u) {
        if (j > 0u && l >= grid.nx) {
            m = l - grid.nx;
        }
    } else if (face == 4u) {
        if (k + 1u < grid.nt) {
            m = l + grid.slice_len;
        } else if (l >= wrap_span) {
            m = l - wrap_span;
        }
    } else if (k > 0u) {
        if (l >= grid.slice_len) {
            m = l - grid.slice_len;
        }
    } else {
        m = l + wrap_span;
    }
    if (m >= grid.count || m == l) {
        return NO_NODE;
    }
    return m;
}

fn sweep_eval(l: u32) -> NodeRecord {
    let own = sweep_in[l];
    let g = node_goal(l);
    if (sqrt(g.x * g.x + g.y * g.y) <= SPIN_EPS) {
        return own;
    }
    let cn = canonicalize(g);
    let c = cn.c;
    if (sqrt(c.x * c.x + c.y * c.y) > grid.generic_radius) {
        return own;
    }
    let ci = inverse(c);
    let cr = canonicalize(ci);
    var best = own.time;
    var rec = own;
    for (var face = 0u; face < 6u; face++) {
        let m = neighbour_local(l, face);
        if (m == NO_NODE) {
            continue;
        }
        let nr = sweep_in[m];
        let fam = nr.label & 0xFFu;
        if (fam == 0u || nr.time >= BIG) {
            continue;
        }
        let line = apply_line(cn.rot, cn.refl, nr.theta0, nr.y0);
        let sol = try_seed(vec3<f32>(line.x, line.y, nr.time), c, &best, SWEEP_MARGIN);
        if (sol.ok) {
            rec = generic_record(sol, cn);
        }
        let gm = node_goal(m);
        let sc = fm_sincos(nr.theta0);
        let ey = nr.y0 + sc.x * gm.x + sc.y * gm.y;
        let et = fm_wrap(nr.theta0 + gm.th + PI);
        let l1 = apply_line(cn.rot, cn.refl, et, -ey);
        let l2 = apply_line(cr.rot, cr.refl, l1.x, l1.y);
        let solr = try_seed(vec3<f32>(l2.x, l2.y, nr.time), cr.c, &best, SWEEP_MARGIN);
        if (solr.ok) {
            rec = reversed_record(solr, cr, ci, cn);
        }
    }
    return rec;
}

// ------------------------------------------------------------- entry points

fn local_index(gid: vec3<u32>) -> u32 {
    return gid.x + gid.y * grid.row_stride;
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn goal_node(@builtin(global_invocation_id) gid: vec3<u32>) {
    let l = local_index(gid);
    if (l >= grid.count) {
        return;
    }
    let g = node_goal(l);
    records[l] = NodeRecord(g.x, g.y, g.th, l);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn tangent_node(@builtin(global_invocation_id) gid: vec3<u32>) {
    let l = local_index(gid);
    if (l >= grid.count) {
        return;
    }
    let o = tangent_eval(l);
    tan_out[l] = o.rec;
    for (var k = 0u; k < TAN_SEEDS; k++) {
        tan_seeds[l * TAN_SEEDS + k] = o.seeds[k];
    }
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn refine_node(@builtin(global_invocation_id) gid: vec3<u32>) {
    let l = local_index(gid);
    if (l >= grid.count) {
        return;
    }
    records[l] = refine_eval(l);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn sweep_node(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = local_index(gid);
    if (a >= grid.n_active) {
        return;
    }
    sweep_out[a] = sweep_eval(sweep_active[a]);
}
