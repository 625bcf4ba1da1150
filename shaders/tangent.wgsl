// The `tangent_node` kernel's stage: the tangent-walk search on the canonical
// goal, walks enumerated by walk-id code; `tangent_eval` is the entry point's
// per-node body. Twins: `kernels/tangent.rs` (`tangent_eval` there is
// `tangent_node`).

struct ArcPose {
    x: F,
    y: F,
    th: F,
    s: F,
    c: F,
}

fn arc_piece(e: u32, w: F) -> u32 {
    let np = arcs.arcs[e].link.z;
    var k = 0u;
    while (k + 1u < np && w > arcs.arcs[e].cum_w[k + 1u]) {
        k += 1u;
    }
    return k;
}

fn arc_time_at(e: u32, w: F) -> F {
    let k = arc_piece(e, w);
    return arcs.arcs[e].cum_t[k] + (w - arcs.arcs[e].cum_w[k]) / abs(arcs.arcs[e].piece[k].z);
}

fn arc_pose_at(e: u32, w: F) -> ArcPose {
    let k = arc_piece(e, w);
    let pc = arcs.arcs[e].piece[k];
    let tw = vec3<F>(pc.x, pc.y, pc.z);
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
    time: F,
    theta0: F,
    y0: F,
    walk: u32,
    neg: array<TanSeed, 4>,
    n_neg: u32,
    words: array<TanSeed, 6>,
    n_words: u32,
}

fn no_seed() -> TanSeed {
    return TanSeed(0.0, 0.0, BIG, 0.0, 0.0, 0.0, 0.0, 0.0, 0u);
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

fn word_insert(best: ptr<function, TanBest>, s: TanSeed) {
    let cap = WORD_SEEDS;
    let n = min((*best).n_words, cap);
    for (var k = 0u; k < n; k++) {
        let o = (*best).words[k];
        if ((o.walk == s.walk && abs(o.u0 - s.u0) <= 1.0e-6) || (abs(o.t - s.t) <= SAME_ROOT * (1.0 + s.t) && abs(o.dwell - s.dwell) <= SAME_ROOT)) {
            return;
        }
    }
    (*best).n_words += 1u;
    if (n == cap && s.t + s.dwell >= (*best).words[cap - 1u].t + (*best).words[cap - 1u].dwell) {
        return;
    }
    var k = min(n, cap - 1u);
    while (k > 0u && (*best).words[k - 1u].t + (*best).words[k - 1u].dwell > s.t + s.dwell) {
        (*best).words[k] = (*best).words[k - 1u];
        k -= 1u;
    }
    (*best).words[k] = s;
}

struct WalkEq {
    first: u32,
    last: u32,
    interior_t: F,
    x_last_node: F,
    a: F,
    b: F,
    walk: u32,
}

fn walk_resid(g: P3, q: WalkEq, u0: F) -> F {
    let w1 = clamp(q.a + q.b * u0, 0.0, THIRD_PI);
    let s = arc_pose_at(q.first, u0);
    let e = arc_pose_at(q.last, w1);
    return e.y - s.y - (g.x * s.s + g.y * s.c);
}

fn walk_emit(g: P3, q: WalkEq, u0: F, best: ptr<function, TanBest>) {
    let w1 = clamp(q.a + q.b * u0, 0.0, THIRD_PI);
    let s = arc_pose_at(q.first, u0);
    let e = arc_pose_at(q.last, w1);
    let size = goal_size(g);
    let f = e.y - s.y - (g.x * s.s + g.y * s.c);
    if (abs(f) > ROOT_TOL * (min(size, 1.0) + abs(g.x) + abs(g.y)) + ROOT_FLOOR) {
        return;
    }
    let dx_arcs = (q.x_last_node + e.x) - s.x;
    let along = g.x * s.c - g.y * s.s;
    let dwell = (dx_arcs - along) / DWELL_SPEED;
    let t_arcs = (arcs.arcs[q.first].info.y - arc_time_at(q.first, u0)) + q.interior_t + arc_time_at(q.last, w1);
    let time = t_arcs + max(dwell, 0.0);
    if (dwell >= -(DWELL_TOL * min(size, 1.0) + DWELL_FLOOR) && time < (*best).time) {
        (*best).time = time;
        (*best).theta0 = s.th;
        (*best).y0 = s.y;
        (*best).walk = q.walk;
    }
    if (dwell < 0.0) {
        let seed = TanSeed(s.th, s.y, time, e.th, e.y, dwell, u0, w1, q.walk);
        neg_insert(best, seed);
        if (dwell > -WORD_DWELL * slack_scale(g)) {
            word_insert(best, seed);
        }
    }
}

fn slack_scale(g: P3) -> F {
    return min(goal_size(g) / REFERENCE_SIZE, 1.0);
}

fn walk_root(g: P3, q: WalkEq, x0: F, x1: F, f0: F, f1: F) -> F {
    var a = x0;
    var b = x1;
    var fa = f0;
    var fb = f1;
    var c = a;
    var fc = fa;
    var d = b - a;
    var e = b - a;
    for (var it = 0u; it < BRENT_ITERS; it++) {
        if ((fb > 0.0) == (fc > 0.0)) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if (abs(fc) < abs(fb)) {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = ROOT_ULPS * EPS * abs(b) + 1.0e-30;
        let m = 0.5 * (c - b);
        if (abs(m) <= tol || fb == 0.0) {
            return b;
        }
        if (abs(e) >= tol && abs(fa) > abs(fb)) {
            let sr = fb / fa;
            var p: F = 0.0;
            var qq: F = 0.0;
            if (a == c) {
                p = 2.0 * m * sr;
                qq = 1.0 - sr;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = sr * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                qq = (qa - 1.0) * (r - 1.0) * (sr - 1.0);
            }
            if (p > 0.0) {
                qq = -qq;
            } else {
                p = -p;
            }
            if (2.0 * p < min(3.0 * m * qq - abs(tol * qq), abs(e * qq))) {
                e = d;
                d = p / qq;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        if (abs(d) > tol) {
            b += d;
        } else if (m > 0.0) {
            b += tol;
        } else {
            b -= tol;
        }
        fb = walk_resid(g, q, b);
    }
    return b;
}

fn next_arc(prev: u32, keep: bool) -> u32 {
    var dir = -arcs.arcs[prev].info.x;
    if (keep) {
        dir = arcs.arcs[prev].info.x;
    }
    return arcs.arcs[prev].link.y * 2u + select(0u, 1u, dir > 0.0);
}

// The walk of id `code` (its arcs' sums), or `len` 0 for codes that are no walk.
struct WalkInfo {
    first: u32,
    last: u32,
    len: u32,
    interior_t: F,
    interior_x: F,
    heading: F,
}

fn walk_info(code: u32) -> WalkInfo {
    var out = WalkInfo(0u, 0u, 0u, 0.0, 0.0, 0.0);
    let first = code & 15u;
    let len = ((code >> 4u) & 3u) + 2u;
    let keep = code >> 6u;
    if (first >= 12u || len > 4u || keep >= (1u << (len - 1u))) {
        return out;
    }
    var cur = first;
    for (var k = 1u; k < len; k++) {
        out.heading += arcs.arcs[cur].info.x * THIRD_PI;
        cur = next_arc(cur, ((keep >> (k - 1u)) & 1u) == 1u);
        if (k + 1u < len) {
            out.interior_t += arcs.arcs[cur].info.y;
            out.interior_x += arcs.arcs[cur].info.z;
        }
    }
    out.first = first;
    out.last = cur;
    out.len = len;
    return out;
}

// Every root of the walk `code` towards `g` with `samples` samples per
// admissible interval, into `best`.
fn solve_walk(g: P3, code: u32, samples: u32, best: ptr<function, TanBest>) {
    let wi = walk_info(code);
    if (wi.len == 0u || wi.interior_t >= (*best).time) {
        return;
    }
    let d0 = arcs.arcs[wi.first].info.x;
    let dn = arcs.arcs[wi.last].info.x;
    for (var m = -2; m <= 2; m++) {
        let tgt = g.th + TWO_PI * F(m) - wi.heading;
        let a = dn * tgt;
        let b = dn * d0;
        let c1 = (0.0 - a) * b;
        let c2 = (THIRD_PI - a) * b;
        let lo = max(min(c1, c2), 0.0);
        var hi = min(max(c1, c2), THIRD_PI);
        if (lo > hi + INTERVAL_EPS) {
            continue;
        }
        hi = max(hi, lo);
        let q = WalkEq(wi.first, wi.last, wi.interior_t, arcs.arcs[wi.first].info.z + wi.interior_x, a, b, code);
        walk_emit(g, q, lo, best);
        if (hi - lo < INTERVAL_EPS) {
            continue;
        }
        var prev_u = lo;
        var prev_f = walk_resid(g, q, lo);
        for (var k = 1u; k <= samples; k++) {
            let u = lo + (hi - lo) * (F(k) / F(samples));
            let f = walk_resid(g, q, u);
            if (f == 0.0 || k == samples) {
                walk_emit(g, q, u, best);
            }
            if (prev_f != 0.0 && f != 0.0 && (prev_f > 0.0) != (f > 0.0)) {
                let r = walk_root(g, q, prev_u, u, prev_f, f);
                walk_emit(g, q, r, best);
            }
            prev_u = u;
            prev_f = f;
        }
    }
}

fn empty_best() -> TanBest {
    var best: TanBest;
    best.time = BIG;
    best.theta0 = 0.0;
    best.y0 = 0.0;
    best.walk = NO_NODE;
    for (var k = 0u; k < TAN_SEEDS; k++) {
        best.neg[k] = no_seed();
    }
    best.n_neg = 0u;
    for (var k = 0u; k < WORD_SEEDS; k++) {
        best.words[k] = no_seed();
    }
    best.n_words = 0u;
    return best;
}

fn tangent_search(g: P3) -> TanBest {
    var best = empty_best();
    best.time = (sqrt(g.x * g.x + g.y * g.y) + abs(fm_wrap(g.th))) * (1.0 + 1.0e-9);
    for (var code = 0u; code < 512u; code++) {
        solve_walk(g, code, SAMPLES, &best);
    }
    return best;
}

struct TangentOut {
    rec: Rec,
    seeds: array<TanSeed, 4>,
    words: array<TanSeed, 6>,
    n_words: u32,
}

fn tangent_eval(l: u32) -> TangentOut {
    var out: TangentOut;
    let g = node_goal(l);
    for (var k = 0u; k < TAN_SEEDS; k++) {
        out.seeds[k] = no_seed();
    }
    for (var k = 0u; k < WORD_SEEDS; k++) {
        out.words[k] = no_seed();
    }
    out.n_words = 0u;
    if (sqrt(g.x * g.x + g.y * g.y) <= SPIN_EPS) {
        out.rec = rec_of(abs(fm_wrap(g.th)), 0.0, 0.0, 0u);
        return out;
    }
    let cn = canonicalize(g);
    let best = tangent_search(cn.c);
    var time = best.time;
    var walk = best.walk;
    if (walk == NO_NODE) {
        time = BIG;
        walk = 0u;
    }
    let line = unfold_line(cn.rot, cn.refl, best.theta0, best.y0);
    out.rec = rec_of(time, line.x, line.y, 3u | (walk << 16u));
    out.rec.fams = note_family(out.rec.fams, out.rec);
    if (best.n_words > WORD_SEEDS) {
        out.rec.label |= WORDS_OVERFLOW;
    }
    out.seeds = best.neg;
    out.words = best.words;
    out.n_words = best.n_words;
    return out;
}
