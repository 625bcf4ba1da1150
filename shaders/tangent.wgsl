// The `tangent_node` kernel's stage: the tangent-walk search on the canonical
// goal, walks enumerated by walk-id code; `tangent_eval` is the entry point's
// per-node body. Twins: `kernels/tangent.rs` (`tangent_eval` there is
// `tangent_node`).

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
