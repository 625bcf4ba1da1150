// The `words_node` kernel's stage: the exact solver's short words
// (`omnisynth::internal::solver::words`) on the device — bang-bang words
// solved in their durations, where the (θ0, y0, T) Newton of the refine
// stage stalls: the neighbouring word of every nearly feasible tangent walk
// (`refine_word`), every three-segment word in closed form for goals nearer
// than `SHORT_GOAL` (`solve_short`), and the best word less its first or
// last segment; then the node's final record. `words_eval` is the entry
// point's per-node body. Twins: `kernels/words.rs` (`words_eval` there is
// `words_node`).

struct Word {
    ctrl: array<u32, 12>,
    t: array<F, 12>,
    n: u32,
}

struct WPose {
    x: F,
    y: F,
    th: F,
    s: F,
    c: F,
}

struct WordSol {
    t: F,
    theta0: F,
    y0: F,
    ok: bool,
}

fn no_word() -> WordSol {
    return WordSol(BIG, 0.0, 0.0, false);
}

fn empty_word() -> Word {
    var w: Word;
    for (var k = 0u; k < MAX_WORD; k++) {
        w.ctrl[k] = 0u;
        w.t[k] = 0.0;
    }
    w.n = 0u;
    return w;
}

fn vertex_controls(m: u32) -> vec3<F> {
    return vec3<F>(
        select(F(-1.0), F(1.0), (m & 1u) != 0u),
        select(F(-1.0), F(1.0), (m & 2u) != 0u),
        select(F(-1.0), F(1.0), (m & 4u) != 0u),
    );
}

fn controls_mask(v: vec3<F>) -> u32 {
    return select(0u, 1u, v.x > 0.0) | select(0u, 2u, v.y > 0.0) | select(0u, 4u, v.z > 0.0);
}

fn wpose_step(p: WPose, tw: vec3<F>, t: F) -> WPose {
    let d = twist_exp(tw, t);
    let ca = 1.0 - d.omc;
    return WPose(
        p.x + p.c * d.x - p.s * d.y,
        p.y + p.s * d.x + p.c * d.y,
        p.th + d.th,
        p.s * ca + p.c * d.sa,
        p.c * ca - p.s * d.sa,
    );
}

fn switch_pt(p: WPose, i: u32) -> vec2<F> {
    let ca = p.c * wheel_cos(i) - p.s * wheel_sin(i);
    let sa = p.s * wheel_cos(i) + p.c * wheel_sin(i);
    return vec2<F>(p.x - 2.0 * ca, p.y - 2.0 * sa);
}

// Append a segment, merging it into the last one when the controls agree
// (a trajectory's `normalize`); a word longer than `MAX_WORD` gets
// `n = MAX_WORD + 1` (no word).
fn word_push(w: ptr<function, Word>, m: u32, d: F) {
    if (!(d > 0.0) || (*w).n > MAX_WORD) {
        return;
    }
    if ((*w).n > 0u && (*w).ctrl[(*w).n - 1u] == m) {
        (*w).t[(*w).n - 1u] += d;
        return;
    }
    if ((*w).n == MAX_WORD) {
        (*w).n = MAX_WORD + 1u;
        return;
    }
    (*w).ctrl[(*w).n] = m;
    (*w).t[(*w).n] = d;
    (*w).n += 1u;
}

// The pieces of arc `e` from progress `a` to progress `b` (`a ≤ b`).
fn arc_pieces(w: ptr<function, Word>, e: u32, a: F, b: F) {
    let ta = arc_time_at(e, a);
    let tb = arc_time_at(e, b);
    let np = arcs.arcs[e].link.z;
    for (var k = 0u; k < np; k++) {
        let lo = max(arcs.arcs[e].cum_t[k], ta);
        let hi = min(arcs.arcs[e].cum_t[k + 1u], tb);
        if (hi > lo) {
            word_push(w, arcs.arcs[e].ctrl[k], hi - lo);
        }
    }
}

// The bang-bang word of the walk `code` from start progress `u0` to end
// progress `w1` with no dwell (the walk's neighbouring shuffle or roll).
fn walk_word(code: u32, u0: F, w1: F) -> Word {
    var w = empty_word();
    let wi = walk_info(code);
    if (wi.len == 0u) {
        return w;
    }
    let keep = code >> 6u;
    var cur = wi.first;
    arc_pieces(&w, cur, u0, THIRD_PI);
    for (var k = 1u; k < wi.len; k++) {
        cur = next_arc(cur, ((keep >> (k - 1u)) & 1u) == 1u);
        if (k + 1u < wi.len) {
            arc_pieces(&w, cur, 0.0, THIRD_PI);
        } else {
            arc_pieces(&w, cur, 0.0, w1);
        }
    }
    return w;
}

// The time reversal of a word: reversed order, every control negated.
fn word_reversed(w: Word) -> Word {
    var out = empty_word();
    out.n = w.n;
    for (var k = 0u; k < w.n; k++) {
        out.ctrl[k] = 7u - w.ctrl[w.n - 1u - k];
        out.t[k] = w.t[w.n - 1u - k];
    }
    return out;
}

// The segments `a..b` of a word.
fn word_slice(w: Word, a: u32, b: u32) -> Word {
    var out = empty_word();
    for (var k = a; k < b; k++) {
        out.ctrl[k - a] = w.ctrl[k];
        out.t[k - a] = w.t[k];
    }
    out.n = b - a;
    return out;
}

// The wheel each switch of the word flips; false unless every switch
// flips exactly one.
fn word_flips(w: ptr<function, Word>, flips: ptr<function, array<u32, 12>>) -> bool {
    for (var k = 1u; k < (*w).n; k++) {
        let d = (*w).ctrl[k - 1u] ^ (*w).ctrl[k];
        if (d == 1u) {
            (*flips)[k - 1u] = 0u;
        } else if (d == 2u) {
            (*flips)[k - 1u] = 1u;
        } else if (d == 4u) {
            (*flips)[k - 1u] = 2u;
        } else {
            return false;
        }
    }
    return true;
}

// The residual of durations `t`: the end's offset from `g` (heading
// wrapped) and the distances of the switching points 3.. from the line
// through the first two.
fn word_resid(w: ptr<function, Word>, t: ptr<function, array<F, 12>>, flips: ptr<function, array<u32, 12>>, g: P3, out: ptr<function, array<F, 12>>) {
    let n = (*w).n;
    var p = WPose(0.0, 0.0, 0.0, 0.0, 1.0);
    var pts: array<vec2<F>, 12>;
    for (var k = 0u; k < n; k++) {
        p = wpose_step(p, twist(vertex_controls((*w).ctrl[k])), (*t)[k]);
        if (k + 1u < n) {
            pts[k] = switch_pt(p, (*flips)[k]);
        }
    }
    (*out)[0] = p.x - g.x;
    (*out)[1] = p.y - g.y;
    (*out)[2] = fm_wrap(p.th - g.th);
    let a = pts[0];
    let dx = pts[1].x - a.x;
    let dy = pts[1].y - a.y;
    let len = max(sqrt(dx * dx + dy * dy), TINY);
    for (var k = 2u; k + 1u < n; k++) {
        (*out)[k + 1u] = (dx * (pts[k].y - a.y) - dy * (pts[k].x - a.x)) / len;
    }
}

// Gaussian elimination with partial pivoting of the `n × n` row-major `a`;
// `b` becomes the solution. False when a pivot is below `PIVOT_MIN`.
fn solve_dense(a: ptr<function, array<F, 144>>, b: ptr<function, array<F, 12>>, n: u32) -> bool {
    for (var col = 0u; col < n; col++) {
        var piv = col;
        for (var i = col + 1u; i < n; i++) {
            if (abs((*a)[i * n + col]) > abs((*a)[piv * n + col])) {
                piv = i;
            }
        }
        if (!(abs((*a)[piv * n + col]) >= PIVOT_MIN)) {
            return false;
        }
        if (piv != col) {
            for (var k = 0u; k < n; k++) {
                let tmp = (*a)[piv * n + k];
                (*a)[piv * n + k] = (*a)[col * n + k];
                (*a)[col * n + k] = tmp;
            }
            let tb = (*b)[piv];
            (*b)[piv] = (*b)[col];
            (*b)[col] = tb;
        }
        for (var row = col + 1u; row < n; row++) {
            let f = (*a)[row * n + col] / (*a)[col * n + col];
            for (var k = col; k < n; k++) {
                (*a)[row * n + k] -= f * (*a)[col * n + k];
            }
            (*b)[row] -= f * (*b)[col];
        }
    }
    for (var rr = 0u; rr < n; rr++) {
        let row = n - 1u - rr;
        var s = (*b)[row];
        for (var k = row + 1u; k < n; k++) {
            s -= (*a)[row * n + k] * (*b)[k];
        }
        (*b)[row] = s / (*a)[row * n + row];
    }
    return true;
}

// The switching law along the word from the line `(θ0, y0)`: every wheel
// runs at `−sign φ_i` a quarter, half and three quarters into every segment.
fn law_holds_all(w: ptr<function, Word>, theta0: F, y0: F) -> bool {
    var total: F = 0.0;
    for (var k = 0u; k < (*w).n; k++) {
        total += (*w).t[k];
    }
    let unit = min(total, 1.0);
    let tol = LAW_TOL * unit + PRECISION_FLOOR;
    let sc = fm_sincos(theta0);
    var p = WPose(0.0, y0, theta0, sc.x, sc.y);
    for (var k = 0u; k < (*w).n; k++) {
        let v = vertex_controls((*w).ctrl[k]);
        let tw = twist(v);
        let d = (*w).t[k];
        if (d > LAW_TOL * unit) {
            for (var q = 1u; q <= 3u; q++) {
                let m = wpose_step(p, tw, d * 0.25 * F(q));
                let phi = switching(m.y, m.s, m.c);
                if (phi.x * v.x > tol || phi.y * v.y > tol || phi.z * v.z > tol) {
                    return false;
                }
            }
        }
        p = wpose_step(p, tw, d);
    }
    return true;
}

// A solved word as an extremal: the line through its first two switching
// points, if the switching law holds on every segment from it.
fn certify(w: ptr<function, Word>, flips: ptr<function, array<u32, 12>>) -> WordSol {
    let p0 = WPose(0.0, 0.0, 0.0, 0.0, 1.0);
    let p1 = wpose_step(p0, twist(vertex_controls((*w).ctrl[0])), (*w).t[0]);
    let p2 = wpose_step(p1, twist(vertex_controls((*w).ctrl[1])), (*w).t[1]);
    let s1 = switch_pt(p1, (*flips)[0]);
    let s2 = switch_pt(p2, (*flips)[1]);
    let dx = s2.x - s1.x;
    let dy = s2.y - s1.y;
    var total: F = 0.0;
    for (var k = 0u; k < (*w).n; k++) {
        total += (*w).t[k];
    }
    if (!(sqrt(dx * dx + dy * dy) >= LINE_SPAN_MIN * min(total, 1.0))) {
        return no_word();
    }
    for (var si = 0u; si < 2u; si++) {
        let sign = select(F(-1.0), F(1.0), si == 0u);
        let psi = fm_atan2(sign * dy, sign * dx);
        let sc = fm_sincos(psi);
        let theta0 = fm_wrap(-psi);
        let y0 = s1.x * sc.x - s1.y * sc.y;
        if (law_holds_all(w, theta0, y0)) {
            return WordSol(total, theta0, y0, true);
        }
    }
    return no_word();
}

// `omnisynth::internal::solver::words::refine_word`: Newton on the
// durations of a word of 3..=MAX_WORD segments (finite-difference
// Jacobian) so that it reaches `g` with every switching point on one line.
fn refine_word(w_in: Word, g: P3) -> WordSol {
    var w = w_in;
    let n = w.n;
    if (n < 3u || n > MAX_WORD) {
        return no_word();
    }
    var flips: array<u32, 12>;
    if (!word_flips(&w, &flips)) {
        return no_word();
    }
    var t = w.t;
    let unit = min(goal_size(g), 1.0);
    let tol = max(WORD_TOL * unit, PRECISION_FLOOR);
    var total: F = 0.0;
    for (var k = 0u; k < n; k++) {
        total += t[k];
    }
    var r: array<F, 12>;
    var rp: array<F, 12>;
    var jac: array<F, 144>;
    var step: array<F, 12>;
    // One evaluation per pass (one call site, so that the word's Newton is
    // compiled once): column 0 is the residual at `t`, column c + 1 its
    // difference quotient in `t[c]`; a Newton step after the last column.
    var it = 0u;
    var col = 0u;
    loop {
        var old: F = 0.0;
        var h: F = 0.0;
        if (col > 0u) {
            old = t[col - 1u];
            h = FD_STEP * (old + min(total, 1.0));
            t[col - 1u] = old + h;
        }
        word_resid(&w, &t, &flips, g, &rp);
        if (col == 0u) {
            r = rp;
            var rn0: F = 0.0;
            for (var k = 0u; k < n; k++) {
                rn0 = max(rn0, abs(r[k]));
            }
            if (rn0 < tol || it == WORD_ITERS) {
                break;
            }
            col = 1u;
            continue;
        }
        t[col - 1u] = old;
        for (var row = 0u; row < n; row++) {
            jac[row * n + col - 1u] = (rp[row] - r[row]) / h;
        }
        col += 1u;
        if (col <= n) {
            continue;
        }
        for (var k = 0u; k < n; k++) {
            step[k] = -r[k];
        }
        if (!solve_dense(&jac, &step, n)) {
            return no_word();
        }
        for (var k = 0u; k < n; k++) {
            t[k] = max(t[k] + step[k], 0.0);
            if (!(t[k] <= WORD_T_MAX)) {
                return no_word();
            }
        }
        it += 1u;
        col = 0u;
    }
    var rn: F = 0.0;
    for (var k = 0u; k < n; k++) {
        rn = max(rn, abs(r[k]));
    }
    if (rn > max(WORD_ACCEPT * unit, 10.0 * tol)) {
        return no_word();
    }
    w.t = t;
    return certify(&w, &flips);
}

// The end of a three-segment word after durations `t` and its Jacobian in
// them (rows x, y, θ): lengthening segment k turns what follows about its
// instantaneous centre.
struct End3 {
    e: WPose,
    jac: M3,
}

fn word3_end(tw0: vec3<F>, tw1: vec3<F>, tw2: vec3<F>, t: vec3<F>) -> End3 {
    var p = WPose(0.0, 0.0, 0.0, 0.0, 1.0);
    var cx = vec3<F>(0.0, 0.0, 0.0);
    var cy = vec3<F>(0.0, 0.0, 0.0);
    let om = vec3<F>(tw0.z, tw1.z, tw2.z);
    for (var k = 0u; k < 3u; k++) {
        var tw = tw0;
        if (k == 1u) {
            tw = tw1;
        } else if (k == 2u) {
            tw = tw2;
        }
        let icx = -tw.y / tw.z;
        let icy = tw.x / tw.z;
        cx[k] = p.x + p.c * icx - p.s * icy;
        cy[k] = p.y + p.s * icx + p.c * icy;
        p = wpose_step(p, tw, t[k]);
    }
    var j = M3(vec3<F>(0.0, 0.0, 0.0), vec3<F>(0.0, 0.0, 0.0), vec3<F>(0.0, 0.0, 0.0));
    for (var k = 0u; k < 3u; k++) {
        j.r0[k] = -om[k] * (p.y - cy[k]);
        j.r1[k] = om[k] * (p.x - cx[k]);
        j.r2[k] = om[k];
    }
    return End3(p, j);
}

struct Dur3 {
    t: vec3<F>,
    ok: bool,
}

// Newton on a three-segment word's durations from `t0` towards `g`.
fn word3_newton(tw0: vec3<F>, tw1: vec3<F>, tw2: vec3<F>, g: P3, t0: vec3<F>) -> Dur3 {
    let size = goal_size(g);
    let fail = Dur3(t0, false);
    var t = t0;
    var first = BIG;
    for (var it = 0u; it <= WORD_ITERS; it++) {
        let ej = word3_end(tw0, tw1, tw2, t);
        let r = vec3<F>(ej.e.x - g.x, ej.e.y - g.y, fm_wrap(ej.e.th - g.th));
        if (it == WORD_ITERS) {
            let err = max(sqrt(r.x * r.x + r.y * r.y), abs(r.z));
            return Dur3(t, err < WORD_ACCEPT * size);
        }
        let rn = max(abs(r.x), max(abs(r.y), abs(r.z)));
        if (rn < WORD_TOL * size) {
            return Dur3(t, true);
        }
        if (it == 0u) {
            first = rn;
        } else if (it == WORD_GIVE_UP_ITER && rn > WORD_GIVE_UP_GAIN * first && rn > 1.0e-8 * size) {
            return fail;
        }
        let sv = solve3(ej.jac, -r);
        if (!sv.ok) {
            return fail;
        }
        t = max(t + sv.x, vec3<F>(0.0, 0.0, 0.0));
        if (!(t.x <= WORD_T_MAX && t.y <= WORD_T_MAX && t.z <= WORD_T_MAX)) {
            return fail;
        }
    }
    return fail;
}

// Every solution `t ≥ 0` of the three-segment word `ctrl` (its heading
// linear in the turns, its position a two-link chain solved by the law of
// cosines) with a total below `limit`, as Newton starts; how many.
fn closed_form(ctrl: vec3<u32>, g: P3, limit: F, out: ptr<function, array<vec3<F>, 16>>) -> u32 {
    let tw0 = twist(vertex_controls(ctrl.x));
    let tw1 = twist(vertex_controls(ctrl.y));
    let tw2 = twist(vertex_controls(ctrl.z));
    let c1 = vec2<F>(-tw0.y / tw0.z, tw0.x / tw0.z);
    let c2 = vec2<F>(-tw1.y / tw1.z, tw1.x / tw1.z);
    let c3 = vec2<F>(-tw2.y / tw2.z, tw2.x / tw2.z);
    let av = c2 - c1;
    let bv = c3 - c2;
    let a = sqrt(av.x * av.x + av.y * av.y);
    let b = sqrt(bv.x * bv.x + bv.y * bv.y);
    let arg_a = fm_atan2(av.y, av.x);
    let arg_b = fm_atan2(bv.y, bv.x);
    let om = vec3<F>(tw0.z, tw1.z, tw2.z);
    let sc = fm_sincos(g.th);
    let qx = g.x - c1.x + sc.y * c3.x - sc.x * c3.y;
    let qy = g.y - c1.y + sc.x * c3.x + sc.y * c3.y;
    let rho = sqrt(qx * qx + qy * qy);
    if (!(rho > 0.0 && a > 0.0 && b > 0.0)) {
        return 0u;
    }
    let kappa = (rho * rho + a * a - b * b) / (2.0 * a * rho);
    if (!(abs(kappa) <= 1.0 + KAPPA_SLACK)) {
        return 0u;
    }
    let gamma = fm_acos(clamp(kappa, -1.0, 1.0));
    let psi = fm_atan2(qy, qx);
    let period = vec3<F>(TWO_PI / abs(om.x), TWO_PI / abs(om.y), TWO_PI / abs(om.z));
    var n = 0u;
    var roots = 2u;
    if (gamma == 0.0) {
        roots = 1u;
    }
    for (var ri = 0u; ri < roots; ri++) {
        var phi1 = psi + gamma;
        if (ri == 1u) {
            phi1 = psi - gamma;
        }
        let s1 = fm_sincos(phi1);
        let phi2 = fm_atan2(qy - a * s1.x, qx - a * s1.y);
        let a1 = phi1 - arg_a;
        let a2 = phi2 - arg_b - a1;
        let a3 = g.th - a1 - a2;
        let alpha = vec3<F>(a1, a2, a3);
        var base0 = vec3<F>(0.0, 0.0, 0.0);
        var count = vec3<u32>(1u, 1u, 1u);
        for (var k = 0u; k < 3u; k++) {
            let t = fm_rem_euclid(alpha[k] / om[k], period[k]);
            base0[k] = t;
            if (t > period[k] * (1.0 - WRAP_EPS)) {
                count[k] = 2u;
            }
        }
        for (var i = 0u; i < count.x; i++) {
            for (var j = 0u; j < count.y; j++) {
                for (var l = 0u; l < count.z; l++) {
                    let t0 = vec3<F>(select(base0.x, F(0.0), i == 1u), select(base0.y, F(0.0), j == 1u), select(base0.z, F(0.0), l == 1u));
                    var m = vec3<F>(0.0, 0.0, 0.0);
                    loop {
                        let t = t0 + m * period;
                        if (t.x + t.y + t.z < limit) {
                            if (n == MAX_CLOSED_FORM) {
                                return n;
                            }
                            (*out)[n] = t;
                            n += 1u;
                        }
                        var k = 0u;
                        loop {
                            m[k] += 1.0;
                            let tt = t0 + m * period;
                            if (tt.x + tt.y + tt.z < limit) {
                                break;
                            }
                            m[k] = 0.0;
                            k += 1u;
                            if (k == 3u) {
                                break;
                            }
                        }
                        if (k == 3u) {
                            break;
                        }
                    }
                }
            }
        }
    }
    return n;
}

// A converged three-segment word, certified as an extremal.
fn word3_certify(ctrl: vec3<u32>, t: vec3<F>) -> WordSol {
    var w = empty_word();
    w.n = 3u;
    w.ctrl[0] = ctrl.x;
    w.ctrl[1] = ctrl.y;
    w.ctrl[2] = ctrl.z;
    w.t[0] = t.x;
    w.t[1] = t.y;
    w.t[2] = t.z;
    var flips: array<u32, 12>;
    if (!word_flips(&w, &flips)) {
        return no_word();
    }
    return certify(&w, &flips);
}

// `omnisynth::internal::solver::words::solve_short` with a finite bound:
// the fastest certified three-segment word reaching `g` faster than
// `bound` (the 72 words whose consecutive controls differ in one wheel,
// from their closed-form durations, and, below `FIRST_ORDER_SIZE`, from
// their first-order durations and six fixed starts too).
fn solve_short(g: P3, bound: F) -> WordSol {
    var best = no_word();
    var lim = bound;
    let size = goal_size(g);
    var starts: array<vec3<F>, 16>;
    for (var wd = 0u; wd < 72u; wd++) {
        let a = wd / 9u;
        let i = (wd / 3u) % 3u;
        let j = wd % 3u;
        let bm = a ^ (1u << i);
        let ctrl = vec3<u32>(a, bm, bm ^ (1u << j));
        let tw0 = twist(vertex_controls(ctrl.x));
        let tw1 = twist(vertex_controls(ctrl.y));
        let tw2 = twist(vertex_controls(ctrl.z));
        let limit = lim * (1.0 + CLOSED_FORM_MARGIN) + CLOSED_FORM_MARGIN;
        var n = closed_form(ctrl, g, limit, &starts);
        if (size < FIRST_ORDER_SIZE) {
            n = fixed_starts(tw0, tw1, tw2, g, n, &starts);
        }
        for (var s = 0u; s < n; s++) {
            let d = word3_newton(tw0, tw1, tw2, g, starts[s]);
            if (!d.ok) {
                continue;
            }
            let total = d.t.x + d.t.y + d.t.z;
            if (total >= lim) {
                continue;
            }
            let sol = word3_certify(ctrl, d.t);
            if (sol.ok && sol.t < best.t) {
                best = sol;
                lim = min(lim, sol.t);
            }
        }
    }
    return best;
}

// After the closed-form starts `0..n`, the starts of goals smaller than
// `FIRST_ORDER_SIZE`: the word's first-order durations when they are
// (nearly) non-negative, then six fixed starts scaled with the goal; the
// new count.
fn fixed_starts(tw0: vec3<F>, tw1: vec3<F>, tw2: vec3<F>, g: P3, n_in: u32, out: ptr<function, array<vec3<F>, 16>>) -> u32 {
    var n = n_in;
    let size = goal_size(g);
    let a = M3(vec3<F>(tw0.x, tw1.x, tw2.x), vec3<F>(tw0.y, tw1.y, tw2.y), vec3<F>(tw0.z, tw1.z, tw2.z));
    let lin = solve3(a, vec3<F>(g.x, g.y, g.th));
    let lo = -FIRST_ORDER_SLACK * size;
    if (lin.ok && lin.x.x >= lo && lin.x.y >= lo && lin.x.z >= lo && n < MAX_CLOSED_FORM) {
        (*out)[n] = max(lin.x, vec3<F>(0.0, 0.0, 0.0));
        n += 1u;
    }
    for (var k = 0u; k < 6u; k++) {
        if (n == MAX_CLOSED_FORM) {
            break;
        }
        var f = vec3<F>(0.3, 0.3, 0.3);
        if (k == 1u) {
            f = vec3<F>(0.1, 0.8, 0.1);
        } else if (k == 2u) {
            f = vec3<F>(0.6, 0.1, 0.3);
        } else if (k == 3u) {
            f = vec3<F>(0.3, 0.1, 0.6);
        } else if (k == 4u) {
            f = vec3<F>(0.5, 0.02, 0.5);
        } else if (k == 5u) {
            f = vec3<F>(0.02, 0.5, 0.5);
        }
        (*out)[n] = f * size;
        n += 1u;
    }
    return n;
}

// The extremal `(θ0, y0)` for `t_total` as a word (its pieces, merged);
// `n = MAX_WORD + 1` when it has more than `MAX_WORD` segments or does not
// reach `t_total` within `MAX_PIECES` pieces.
fn extremal_word(theta0: F, y0: F, t_total: F) -> Word {
    var w = empty_word();
    var py = y0;
    var pth = fm_wrap(theta0);
    let sc0 = fm_sincos(pth);
    var st = sc0.x;
    var ct = sc0.y;
    var v = extremal_controls(y0, st, ct);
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
        word_push(&w, controls_mask(v), stp);
        let d = twist_exp(tw, stp);
        py += st * d.x + ct * d.y;
        pth = fm_wrap(pth + d.th);
        t += stp;
        n += 1u;
        let sc = fm_sincos(pth);
        st = sc.x;
        ct = sc.y;
        if (!done && who < 3u) {
            v[who] = -v[who];
        }
    }
    if (!done) {
        w.n = MAX_WORD + 1u;
    }
    return w;
}

// The state of the words stage at one node.
struct WordsState {
    rec: Rec,
    best: F,
    bound: F,
    fams: Fams,
    margin: F,
}

// A word solution towards the canonical goal (`reversed` false, line in
// the frame of `cn.c`) or towards `ci` = c⁻¹ (line in the frame of `ci`
// itself): kept when faster than the best by more than the margin.
fn word_keep(st: ptr<function, WordsState>, sol: WordSol, reversed: bool, cn: Canon, ci: P3) -> bool {
    if (!sol.ok) {
        return false;
    }
    (*st).bound = min((*st).bound, sol.t);
    let s = Sol(sol.theta0, sol.y0, sol.t, true, true);
    var cand = generic_record(s, cn);
    if (reversed) {
        cand = reversed_record(s, Canon(ci, 0u, false), ci, cn);
    }
    (*st).fams = note_family((*st).fams, cand);
    if (sol.t < (*st).best - (*st).margin) {
        (*st).best = sol.t;
        (*st).rec = cand;
    }
    return true;
}

fn finish_rec(r: Rec) -> NodeRecord {
    return NodeRecord(f32(r.time), f32(r.theta0), f32(r.y0), r.label);
}

// No tying candidate (time `BIG`). `BIG` goes through a variable: a
// constant f64 is not cast to f32 by the WGSL front end.
fn no_alt() -> NodeRecord {
    var big = BIG;
    return NodeRecord(f32(big), 0.0, 0.0, 0u);
}

// The words stage's output: the node's record and, when a candidate of
// another family tied with it (`TIE`), that candidate.
struct WordsOut {
    rec: NodeRecord,
    alt: NodeRecord,
}

fn words_eval(l: u32) -> WordsOut {
    var rec = tan_out[l];
    let overflow = (rec.label & WORDS_OVERFLOW) != 0u;
    rec.label = rec.label & ~WORDS_OVERFLOW;
    let none = no_alt();
    if ((rec.label & 0xFFu) == 0u) {
        return WordsOut(finish_rec(rec), none);
    }
    let g = node_goal(l);
    let cn = canonicalize(g);
    let c = cn.c;
    if (sqrt(c.x * c.x + c.y * c.y) > grid.generic_radius) {
        var out = WordsOut(finish_rec(rec), none);
        if (!(rec.time < BIG)) {
            out.rec.label |= INCOMPLETE;
        }
        return out;
    }
    let ci = inverse(c);
    let cr = canonicalize(ci);
    let ub = (sqrt(c.x * c.x + c.y * c.y) + abs(fm_wrap(c.th))) * (1.0 + 1.0e-9);
    var st = WordsState(rec, rec.time, min(rec.bound, ub), rec.fams, REVERSE_MARGIN + TIE_REL * goal_size(c));
    let shrink = slack_scale(c);
    var incomplete = false;
    let base = l * (TAN_SEEDS + WORD_SEEDS) + TAN_SEEDS;
    // One loop over the stage's jobs, so that each solver has one call site
    // (compiled once): phase 0, every word candidate's word towards the
    // goal, its reversal towards the inverse, and when neither converges the
    // same for the word less its last, then its first segment (`stage`
    // 0..6); phase 1, the three-segment words of the goal and of its
    // reversal (`stage` 0, 1); phase 2, the best word less its first, then
    // its last segment (`stage` 0, 1).
    var phase = 0u;
    var k = 0u;
    var stage = 0u;
    var found = false;
    var w = empty_word();
    loop {
        var job = empty_word();
        var rev = false;
        if (phase == 0u) {
            if (stage == 0u) {
                if (k >= WORD_SEEDS) {
                    phase = 1u;
                    continue;
                }
                let ts = tan_seeds[base + k];
                if (!(ts.t < BIG)) {
                    phase = 1u;
                    continue;
                }
                if (ts.t + ts.dwell - WORD_SLACK * shrink >= st.bound) {
                    k += 1u;
                    continue;
                }
                if (k + 1u == WORD_SEEDS && overflow) {
                    incomplete = true;
                }
                w = walk_word(ts.walk, ts.u0, ts.w1);
                found = false;
            }
            if (stage < 2u) {
                job = w;
            } else if (stage < 4u) {
                job = word_slice(w, 0u, w.n - 1u);
            } else {
                job = word_slice(w, 1u, w.n);
            }
            rev = (stage & 1u) == 1u;
            stage += 1u;
            if (stage == 2u && (found || !(w.n > 3u && w.n <= MAX_WORD))) {
                stage = 6u;
            }
            if (stage == 6u) {
                stage = 0u;
                k += 1u;
            }
        } else if (phase == 1u) {
            if (stage >= 2u || !(sqrt(c.x * c.x + c.y * c.y) < SHORT_GOAL)) {
                phase = 2u;
                stage = 0u;
                w = empty_word();
                let fam = st.rec.label & 0xFFu;
                if ((fam == 1u || fam == 2u) && st.rec.time < BIG) {
                    let line = apply_line(cn.rot, cn.refl, st.rec.theta0, st.rec.y0);
                    w = extremal_word(line.x, line.y, st.rec.time);
                }
                continue;
            }
            var goal = c;
            if (stage == 1u) {
                goal = cr.c;
            }
            let s = solve_short(goal, min(st.best, ub));
            if (s.ok) {
                let sol = Sol(s.theta0, s.y0, s.t, true, true);
                var cand = generic_record(sol, cn);
                if (stage == 1u) {
                    cand = reversed_record(sol, cr, ci, cn);
                }
                st.fams = note_family(st.fams, cand);
                if (s.t < st.best - st.margin) {
                    st.best = s.t;
                    st.rec = cand;
                }
            }
            stage += 1u;
            continue;
        } else {
            if (stage >= 2u || !(w.n >= 4u && w.n <= MAX_DROP_WORD)) {
                break;
            }
            if (stage == 0u) {
                job = word_slice(w, 1u, w.n);
            } else {
                job = word_slice(w, 0u, w.n - 1u);
            }
            stage += 1u;
        }
        var goal = c;
        if (rev) {
            job = word_reversed(job);
            goal = ci;
        }
        if (word_keep(&st, refine_word(job, goal), rev, cn, ci)) {
            found = true;
        }
    }
    let tie = family_tie(st.fams, st.rec.label & 0xFFu, st.rec.time);
    var out = WordsOut(finish_rec(st.rec), no_alt());
    if (tie > 0u) {
        out.rec.label |= TIE;
        out.alt = NodeRecord(f32(st.fams.t[tie - 1u]), f32(st.fams.th[tie - 1u]), f32(st.fams.y[tie - 1u]), st.fams.label[tie - 1u]);
    }
    if (incomplete || !(st.rec.time < BIG)) {
        out.rec.label |= INCOMPLETE;
    }
    return out;
}

// The family (1 roll, 2 shuffle, 3 tangent) of the best candidate of
// another family than the winner's `fam` that came within
// `TIE_BAND·(1 + t)` of its time `t`, or 0: the exact solver's choice
// between near-equal candidates (the faster by its tie window, else the
// first found or the one with fewer segments) is the host's to make.
fn family_tie(fams: Fams, fam: u32, t: F) -> u32 {
    var best = 0u;
    for (var f = 1u; f <= 3u; f++) {
        if (f != fam && fams.t[f - 1u] <= t + TIE_BAND * (1.0 + t)) {
            if (best == 0u || fams.t[f - 1u] < fams.t[best - 1u]) {
                best = f;
            }
        }
    }
    return best;
}
