//! Temporary probe: twin + sweeps + gate against the exact CPU table.
use omnisynth::table::build::sweep_f64;
use omnisynth::table::{GridSpec, NodeRecord, Table};
use std::time::Instant;

fn cmp(spec: &GridSpec, a: &[NodeRecord], b: &[NodeRecord], what: &str) {
    let (mut maxd, mut worst, mut lab, mut below, mut over) = (0f64, 0usize, 0, 0, 0);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let d = x.time as f64 - y.time as f64;
        if d.abs() > maxd {
            maxd = d.abs();
            worst = i;
        }
        if x.family_label() != y.family_label() {
            lab += 1;
        }
        if d < -1e-6 * (1.0 + y.time as f64) {
            below += 1;
        }
        if d.abs() > 1e-4 || x.family_label() != y.family_label() {
            over += 1;
            if over < 12 {
                eprintln!("  {what}: node {i} {:?}: A {x:?} B {y:?}", spec.node_pose(i as u64));
            }
        }
    }
    eprintln!(
        "{what}: max|dT| {maxd:e} at {worst} {:?}, labels {lab}, A<B {below}, bad {over}",
        spec.node_pose(worst as u64)
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cpu = Table::load(&args[1]).unwrap();
    let spec = *cpu.spec();
    let n = spec.node_count();
    let mut exact = cpu.records().to_vec();
    let t0 = Instant::now();
    let mut twin = omnisynth_gpu::kernels::build_twin(&spec, 0..n);
    eprintln!("twin {:.1}s", t0.elapsed().as_secs_f64());
    cmp(&spec, &twin, &exact, "twin vs exact");
    {
        use omnisynth_gpu::kernels::{
            common::*, fmath::*, layout::GridParams, refine::refine_seed,
        };
        let p = GridParams::for_range(&spec, 0..n, 0);
        let nr = twin[6647];
        eprintln!("twin 6647 {nr:?}");
        let gm = node_goal(&p, 6647);
        let g = node_goal(&p, 6648);
        let cn = canonicalize(g);
        let c = cn.c;
        let ci = inverse(c);
        let cr = canonicalize(ci);
        let (s, co) = sincos(nr.theta0);
        let ey = nr.y0 + s * gm.x + co * gm.y;
        let et = wrap(nr.theta0 + gm.th + PI);
        let (t1, y1) = apply_line(cn.rot, cn.reflect, et, -ey);
        let (t2, y2) = apply_line(cr.rot, cr.reflect, t1, y1);
        eprintln!("g {g:?} cn {cn:?} cr {cr:?} seed {t2} {y2} {}", nr.time);
        eprintln!("f32 refine: {:?}", refine_seed([t2, y2, nr.time], cr.c, nr.time + 1.0));
        let gr = omnisynth::model::Pose::new(cr.c.x as f64, cr.c.y as f64, cr.c.th as f64);
        eprintln!(
            "f64 refine: {:?}",
            omnisynth::search::refine((t2 as f64, y2 as f64, nr.time as f64), &gr, 30, 10.0)
        );
    }
    let t0 = Instant::now();
    let s = omnisynth_gpu::kernels::sweep_twin(&spec, 0, &mut twin);
    eprintln!("twin sweep {:.1}s {s:?}", t0.elapsed().as_secs_f64());
    cmp(&spec, &twin, &exact, "twin swept vs exact");
    let t0 = Instant::now();
    let g = omnisynth_gpu::gate::gate_and_sweep(&spec, 0, &mut twin).unwrap();
    eprintln!("gate {:.1}s {g:?}", t0.elapsed().as_secs_f64());
    cmp(&spec, &twin, &exact, "gated vs exact");
    // show
    let g = spec.node_pose(6648);
    for m in [6649u64, 6673, 6073, 6647, 6623, 7223] {
        let gm = spec.node_pose(m);
        eprintln!(
            "seed {m}: {:?}",
            omnisynth::table::build::sweep_candidate(&g, &exact[m as usize], &gm)
        );
        let r = exact[m as usize];
        let t =
            omnisynth::search::refine((r.theta0 as f64, r.y0 as f64, r.time as f64), &g, 60, 10.0);
        eprintln!("   raw refine {:?}", t);
    }
    if args.len() > 2 {
        let t0 = Instant::now();
        let s = sweep_f64(&spec, 0, &mut exact, None);
        eprintln!("sweep cpu {:.1}s {s:?}", t0.elapsed().as_secs_f64());
        cmp(&spec, &twin, &exact, "gated vs swept exact");
    }
}

#[allow(dead_code)]
pub fn show(spec: &GridSpec, a: &[NodeRecord], b: &[NodeRecord], i: u64) {
    for m in [i, i - 1, i + 1, i - 25, i + 25, i - 575, i + 575] {
        eprintln!(
            "{m} {:?}\n   A {:?}\n   B {:?}",
            spec.node_pose(m),
            a[m as usize],
            b[m as usize]
        );
    }
}
