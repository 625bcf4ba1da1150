// The `sweep_node` kernel's stage: one Jacobi step of the neighbour sweep;
// `sweep_eval` is the entry point's per-node body. Twins: `kernels/sweep.rs`
// (`sweep_eval` there is `sweep_node`); the host's sweep loop is in
// `kernels/host.rs`.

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
    var best = F(own.time);
    let margin = SWEEP_MARGIN * (1.0 + SWEEP_REL * best);
    var rec = rec_of(best, F(own.theta0), F(own.y0), own.label);
    var changed = false;
    for (var face = 0u; face < 6u; face++) {
        let m = neighbour_local(l, face);
        if (m == NO_NODE) {
            continue;
        }
        let nr = sweep_in[m];
        let fam = nr.label & 0xFFu;
        if (fam == 0u || F(nr.time) >= BIG) {
            continue;
        }
        let nt = F(nr.time);
        let nth = F(nr.theta0);
        let ny = F(nr.y0);
        // The neighbour's walk, solved here.
        if (fam == 3u) {
            var tb = empty_best();
            tb.time = best - margin;
            solve_walk(c, nr.label >> 16u, SWEEP_SAMPLES, &tb);
            if (tb.walk != NO_NODE) {
                best = tb.time;
                let line = unfold_line(cn.rot, cn.refl, tb.theta0, tb.y0);
                rec = rec_of(tb.time, line.x, line.y, 3u | (tb.walk << 16u));
                changed = true;
            }
        }
        // The neighbour's extremal, its line in this node's canonical frame.
        let line = apply_line(cn.rot, cn.refl, nth, ny);
        let sol = try_seed(vec3<F>(line.x, line.y, nt), c, &best, margin);
        if (sol.win) {
            rec = generic_record(sol, cn);
            changed = true;
        }
        // Its time reversal: the line seen from the neighbour's goal,
        // direction flipped, towards this node's reversed goal.
        let gm = node_goal(m);
        let sc = fm_sincos(nth);
        let ey = ny + sc.x * gm.x + sc.y * gm.y;
        let et = fm_wrap(nth + gm.th + PI);
        let l1 = apply_line(cn.rot, cn.refl, et, -ey);
        let l2 = apply_line(cr.rot, cr.refl, l1.x, l1.y);
        let solr = try_seed(vec3<F>(l2.x, l2.y, nt), cr.c, &best, margin);
        if (solr.win) {
            rec = reversed_record(solr, cr, ci, cn);
            changed = true;
        }
    }
    if (!changed) {
        return own;
    }
    var out = finish_rec(rec);
    out.label |= own.label & INCOMPLETE;
    return out;
}
