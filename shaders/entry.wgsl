// Entry points (one dispatch per tile, `count` nodes, local index
// `gid.x + gid.y * row_stride`). Each is the twin of the Rust function of the
// same name: `kernels::goal_node` (`kernels/shared.rs`) and
// `kernels::S::S_node` for S = tangent, refine, words, sweep (whose per-node
// bodies are `S_eval` here).
//   goal_node    — the node's goal into `records` (plumbing probe);
//   tangent_node — spin or tangent-walk record into `tan_out`, the
//                  negative-dwell roots (seeds, then word candidates) into
//                  `tan_seeds`;
//   refine_node  — roll/shuffle search from atlas and tangent seeds, the
//                  improved record back into `tan_out`;
//   words_node   — the short words, the node's final record into `records`
//                  and, when a candidate of another family tied with it,
//                  that one into `alts`;
//   sweep_node   — one neighbour sweep: invocation `a < n_active` retries the
//                  stored records of the six face neighbours of window node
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
    records[l] = NodeRecord(f32(g.x), f32(g.y), f32(g.th), l);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn tangent_node(@builtin(global_invocation_id) gid: vec3<u32>) {
    let l = local_index(gid);
    if (l >= grid.count) {
        return;
    }
    let o = tangent_eval(l);
    tan_out[l] = o.rec;
    let base = l * (TAN_SEEDS + WORD_SEEDS);
    for (var k = 0u; k < TAN_SEEDS; k++) {
        tan_seeds[base + k] = o.seeds[k];
    }
    for (var k = 0u; k < WORD_SEEDS; k++) {
        tan_seeds[base + TAN_SEEDS + k] = o.words[k];
    }
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn refine_node(@builtin(global_invocation_id) gid: vec3<u32>) {
    let l = local_index(gid);
    if (l >= grid.count) {
        return;
    }
    tan_out[l] = refine_eval(l);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn words_node(@builtin(global_invocation_id) gid: vec3<u32>) {
    let l = local_index(gid);
    if (l >= grid.count) {
        return;
    }
    let o = words_eval(l);
    records[l] = o.rec;
    alts[l] = o.alt;
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn sweep_node(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = local_index(gid);
    if (a >= grid.n_active) {
        return;
    }
    sweep_out[a] = sweep_eval(sweep_active[a]);
}
