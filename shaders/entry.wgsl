// Entry points (one dispatch per tile, `count` nodes, local index
// `gid.x + gid.y * row_stride`). Each is the twin of the Rust function of the
// same name: `kernels::goal_node` (`kernels/mod.rs`) and `kernels::S::S_node`
// for S = tangent, refine, sweep (whose per-node bodies are `S_eval` here).
//   goal_node    — the node's goal into `records` (plumbing probe);
//   tangent_node — spin or tangent-walk record into `tan_out`, negative-dwell
//                  roots into `tan_seeds`;
//   refine_node  — roll/shuffle search from atlas and tangent seeds, the
//                  node's final record into `records`;
//   sweep_node   — one neighbour sweep: invocation `a < n_active` retries the
//                  stored extremals of the six face neighbours of window node
//                  `sweep_active[a]` (records in `sweep_in`) and writes its
//                  record to `sweep_out[a]`.
//
// `local_index` has no twin: the twins are called with the local index itself.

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
