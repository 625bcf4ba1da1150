//! Helpers shared by the integration tests, on top of the workspace's
//! testkit (seeded generator, independent integrator, reference goals).

pub use omnisynth_testkit::{angle_diff, angle_gap, oracle_rows, Rng};

/// The end of `segs` from the identity by the testkit's independent
/// integrator (not the library's).
pub fn integrate_independent(segs: &[omnisynth::Segment]) -> (f64, f64, f64) {
    omnisynth_testkit::integrate(segs.iter().map(|s| (s.controls(), s.duration())))
}

/// The end of `segs` from the identity by the testkit's independent
/// integrator in its relative-precision form (tiny segments).
pub fn integrate_relative(segs: &[omnisynth::Segment]) -> (f64, f64, f64) {
    omnisynth_testkit::integrate_relative(segs.iter().map(|s| (s.controls(), s.duration())))
}

/// The exact CPU build of `grids` (or one shard `(k, n)` of them): header and records.
pub fn build_cpu_grids(
    grids: &omnisynth::table::TableGrids,
    shard: Option<(u64, u64)>,
    command: &str,
) -> (omnisynth::table::Header, Vec<omnisynth::table::NodeRecord>) {
    use omnisynth::table::{Cpu, InnerGrid, Shard, TableBuilder};
    let inner = grids.inner.map_or(InnerGrid::None, InnerGrid::Grid);
    let shard = shard.map(|(index, count)| Shard { index, count });
    let b = TableBuilder::new(grids.outer).inner(inner).shard(shard).command(command);
    let built = b.build(&Cpu).unwrap();
    (built.header, built.records)
}

/// The goals of `gs` where `Table::solve` on `t` differs from `solve` (1e-9
/// relative) or its trajectory misses the goal under the independent
/// integrator (1e-7), described; every goal solved on all cores.
pub fn table_solve_disagreements(
    t: &omnisynth::table::Table,
    gs: &[omnisynth::Pose],
) -> Vec<String> {
    use rayon::prelude::*;
    gs.par_iter()
        .filter_map(|g| {
            let a = t.solve(&omnisynth::Pose::IDENTITY, g).unwrap();
            let exact = omnisynth::solve_relative(g).unwrap().time();
            let (x, y, th) = integrate_independent(a.segments());
            let off = (x - g.x).hypot(y - g.y) + angle_diff(th, g.theta).abs();
            ((a.time() - exact).abs() > 1e-9 * exact.max(1.0) || off > 1e-7).then(|| {
                format!("{g:?}: Table::solve {} vs solve {exact}, off by {off:e}", a.time())
            })
        })
        .collect()
}
