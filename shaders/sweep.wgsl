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
