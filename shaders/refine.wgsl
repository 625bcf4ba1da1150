// The `refine_node` kernel's stage: atlas seed lookup, the damped Newton
// (Levenberg–Marquardt) search on (θ0, y0, T) for the goal and its time
// reversal; `refine_eval` is the entry point's per-node body (its record,
// with the best time of the goal's own direction as `bound`, goes to the
// words stage). Twins: `kernels/refine.rs` (`refine_eval` there is
// `refine_node`).

fn bin_level(r: F) -> u32 {
    if (r >= 1.0) {
        return 0u;
    }
    let bits = bitcast<u32>(f32(r));
    let e = i32((bits >> 23u) & 0xffu) - 127;
    let mant = bits & 0x7fffffu;
    var f = -e - 1;
    if (mant == 0u) {
        f = -e;
    }
    return u32(clamp(f + 1, 1, 30));
}

fn key_field(v: F, s: F) -> u32 {
    return u32(i32(clamp(floor(v / s), -30000.0, 30000.0)) + 32768);
}

// Keys are (lo, hi) words of the atlas's u64 keys.
fn bin_key(c: P3) -> vec2<u32> {
    let r = max(sqrt(c.x * c.x + c.y * c.y), abs(c.th));
    let level = bin_level(r);
    let s = BIN / F(1u << level);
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
    s: array<vec3<F>, 24>,
    n: u32,
}

fn seed_insert(list: ptr<function, SeedList>, s: vec3<F>) {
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
            seed_insert(&list, vec3<F>(F(sd.theta0), F(sd.y0), F(sd.t)));
        }
    }
    return list;
}

struct Resid {
    r: vec3<F>,
    jac: mat3x3<F>, // columns θ0, y0, T; jac[col][row]
    ok: bool,
}

fn residual(z: vec3<F>, g: P3) -> Resid {
    let e = extremal_end(z.x, z.y, z.z);
    let jac = mat3x3<F>(
        vec3<F>(e.d_theta0.x, e.d_theta0.y, e.d_theta0.th),
        vec3<F>(e.d_y0.x, e.d_y0.y, e.d_y0.th),
        vec3<F>(e.rate.x, e.rate.y, e.rate.th),
    );
    return Resid(vec3<F>(e.g.x - g.x, e.g.y - g.y, fm_wrap(e.g.th - g.th)), jac, e.ok);
}

fn norm3(r: vec3<F>) -> F {
    return sqrt(r.x * r.x + r.y * r.y + r.z * r.z);
}

// Matrices as rows: a[r][c] is row r.
struct M3 {
    r0: vec3<F>,
    r1: vec3<F>,
    r2: vec3<F>,
}

fn det3(a: M3) -> F {
    return a.r0.x * (a.r1.y * a.r2.z - a.r1.z * a.r2.y) - a.r0.y * (a.r1.x * a.r2.z - a.r1.z * a.r2.x)
        + a.r0.z * (a.r1.x * a.r2.y - a.r1.y * a.r2.x);
}

struct Solve3 {
    x: vec3<F>,
    ok: bool,
}

fn solve3(a: M3, b: vec3<F>) -> Solve3 {
    let det = det3(a);
    if (!(abs(det) >= DET_MIN && abs(det) <= DET_MAX)) {
        return Solve3(vec3<F>(0.0, 0.0, 0.0), false);
    }
    var x = vec3<F>(0.0, 0.0, 0.0);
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
    theta0: F,
    y0: F,
    t: F,
    ok: bool,
    win: bool,
}

fn refine_seed(seed: vec3<F>, g: P3, t_cap: F) -> Sol {
    let fail = Sol(0.0, 0.0, 0.0, false, false);
    let size = goal_size(g);
    let tol = max(POLISH_REL * size, POLISH);
    let accept = max(ACCEPT_REL * size, ACCEPT);
    let step_max = min(STEP_MAX, STEP_PER_SIZE * max(size, abs(seed.z)));
    var z = seed;
    let first = residual(z, g);
    if (!first.ok) {
        return fail;
    }
    var r = first.r;
    var jac = first.jac;
    var rn = norm3(r);
    let r0 = rn;
    var mu: F = 1.0e-3;
    for (var it = 0u; it < NEWTON_ITERS; it++) {
        if (rn < tol) {
            break;
        }
        if (it == GIVE_UP_ITER && rn > 0.25 * r0 && rn > GIVE_UP_FACTOR * max(accept, tol)) {
            return fail;
        }
        // JᵀJ (symmetric) and Jᵀr: column i of J is jac[i].
        let jtj = M3(
            vec3<F>(dot(jac[0], jac[0]), dot(jac[0], jac[1]), dot(jac[0], jac[2])),
            vec3<F>(dot(jac[1], jac[0]), dot(jac[1], jac[1]), dot(jac[1], jac[2])),
            vec3<F>(dot(jac[2], jac[0]), dot(jac[2], jac[1]), dot(jac[2], jac[2])),
        );
        let jtr = vec3<F>(dot(jac[0], r), dot(jac[1], r), dot(jac[2], r));
        var improved = false;
        for (var tr = 0u; tr < LM_TRIES; tr++) {
            var a = jtj;
            a.r0.x += mu * (jtj.r0.x + 1.0e-9);
            a.r1.y += mu * (jtj.r1.y + 1.0e-9);
            a.r2.z += mu * (jtj.r2.z + 1.0e-9);
            let sv = solve3(a, -jtr);
            if (!sv.ok) {
                mu *= 10.0;
                continue;
            }
            let d = sv.x;
            let scale = min(step_max / norm3(d), 1.0);
            let zn = vec3<F>(z.x + d.x * scale, clamp(z.y + d.y * scale, -Y0_CLAMP, Y0_CLAMP), max(z.z + d.z * scale, 0.0));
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
                    mu = max(mu * 0.3, 1.0e-12);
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
    return Sol(z.x, z.y, z.z, rn < accept, false);
}

fn generic_family(theta0: F, y0: F) -> u32 {
    if (lambda0(theta0, y0) > LAMBDA_TANGENT) {
        return 1u;
    }
    return 2u;
}

fn try_seed(sd: vec3<F>, goal: P3, best: ptr<function, F>, margin: F) -> Sol {
    let bound = *best;
    if (sd.z > bound + SEED_SLACK) {
        return Sol(0.0, 0.0, 0.0, false, false);
    }
    var sol = refine_seed(sd, goal, bound + SEED_SLACK);
    if (sol.ok && sol.t < bound - margin) {
        *best = sol.t;
        sol.win = true;
    }
    return sol;
}

fn generic_record(sol: Sol, cn: Canon) -> Rec {
    let line = unfold_line(cn.rot, cn.refl, sol.theta0, sol.y0);
    return rec_of(sol.t, line.x, line.y, generic_family(sol.theta0, sol.y0));
}

fn reversed_record(sol: Sol, cr: Canon, ci: P3, cn: Canon) -> Rec {
    let la = unfold_line(cr.rot, cr.refl, sol.theta0, sol.y0);
    let sc = fm_sincos(la.x);
    let ey = la.y + sc.x * ci.x + sc.y * ci.y;
    let tr = fm_wrap(la.x + ci.th + PI);
    let line = unfold_line(cn.rot, cn.refl, tr, -ey);
    return rec_of(sol.t, line.x, line.y, generic_family(sol.theta0, sol.y0) | (1u << 8u));
}

fn refine_eval(l: u32) -> Rec {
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
    var fams = tan.fams;
    let tie = TIE_REL * goal_size(c);
    var list = collect_seeds(c);
    for (var k = 0u; k < list.n; k++) {
        let sol = try_seed(list.s[k], c, &best, tie);
        if (sol.ok) {
            let cand = generic_record(sol, cn);
            fams = note_family(fams, cand);
            if (sol.win) {
                rec = cand;
            }
        }
    }
    let base = l * (TAN_SEEDS + WORD_SEEDS);
    for (var k = 0u; k < TAN_SEEDS; k++) {
        let ts = tan_seeds[base + k];
        if (ts.t < BIG) {
            let sol = try_seed(vec3<F>(ts.theta0, ts.y0, ts.t), c, &best, tie);
            if (sol.ok) {
                let cand = generic_record(sol, cn);
                fams = note_family(fams, cand);
                if (sol.win) {
                    rec = cand;
                }
            }
        }
    }
    let direct = best;
    let ci = inverse(c);
    let cr = canonicalize(ci);
    list = collect_seeds(cr.c);
    for (var k = 0u; k < list.n; k++) {
        let sol = try_seed(list.s[k], cr.c, &best, REVERSE_MARGIN + tie);
        if (sol.ok) {
            let cand = reversed_record(sol, cr, ci, cn);
            fams = note_family(fams, cand);
            if (sol.win) {
                rec = cand;
            }
        }
    }
    for (var k = 0u; k < TAN_SEEDS; k++) {
        let ts = tan_seeds[base + k];
        if (ts.t < BIG) {
            let line = apply_line(cr.rot, cr.refl, fm_wrap(ts.end_theta + PI), -ts.end_y);
            let sol = try_seed(vec3<F>(line.x, line.y, ts.t), cr.c, &best, REVERSE_MARGIN + tie);
            if (sol.ok) {
                let cand = reversed_record(sol, cr, ci, cn);
                fams = note_family(fams, cand);
                if (sol.win) {
                    rec = cand;
                }
            }
        }
    }
    rec.bound = direct;
    rec.fams = fams;
    rec.label |= tan.label & WORDS_OVERFLOW;
    return rec;
}
