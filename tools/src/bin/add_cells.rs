//! `add_cells IN OUT [LAYERS_DIR] [--partial]`: add the cell candidate sets
//! (docs/MATH.md §10.1) to a table built without them, keeping its records
//! byte for byte (the provenance is the input's). Prints the synthesis
//! counts and cost.
//!
//! With `LAYERS_DIR` the synthesis is resumable: each heading layer `k` of
//! cells is synthesised on all cores and written as `LAYERS_DIR/k.cells`
//! (a cells-section body holding that layer's sets) before the next starts;
//! a layer whose file exists is read instead. With `--partial` the layers
//! not yet done are skipped: their cells get no set (`Table::solve` treats
//! them as a table without sets would: the corners' agreement rule).
use omnisynth::internal::table::cells::{cell_dims, CellSets, CellSetsBuilder};
use omnisynth::internal::table::format::write_atomic_with_cells;
use omnisynth::internal::table::grid::Locator;
use omnisynth::internal::table::header::CELLS_FORMAT_VERSION;
use omnisynth::internal::table::synthesis::{synthesize_cell, SynthesisOptions};
use omnisynth::table::read;
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let partial = args.iter().any(|a| a == "--partial");
    args.retain(|a| a != "--partial");
    let (input, output, dir) = match &args[..] {
        [i, o] => (i, o, None),
        [i, o, d] => (i, o, Some(PathBuf::from(d))),
        _ => {
            eprintln!("usage: add_cells IN.omt OUT.omt [LAYERS_DIR] [--partial]");
            std::process::exit(2);
        }
    };
    let mut data = read(input)?;
    if !data.header.is_whole() {
        return Err("a shard cannot carry cell sets".into());
    }
    let spec = *data.spec();
    let loc = Locator::new(&spec);
    let records = &data.records()[..spec.node_count() as usize];
    let opts = SynthesisOptions::for_grid(&spec);
    let (nx, ny, nt) = cell_dims(&spec);
    if let Some(d) = &dir {
        std::fs::create_dir_all(d)?;
    }
    let t0 = Instant::now();
    let mut all = CellSetsBuilder::new(&spec);
    let (mut done_layers, mut cpu) = (0u32, 0.0f64);
    for k in 0..nt {
        let file = dir.as_ref().map(|d| d.join(format!("{k}.cells")));
        let layer = match &file {
            Some(f) if f.exists() => CellSets::decode(1, &std::fs::read(f)?, &spec)?,
            _ if partial => continue,
            _ => {
                let tl = Instant::now();
                let cells: Vec<(u32, u32, u32)> =
                    (0..ny).flat_map(|j| (0..nx).map(move |i| (i, j, k))).collect();
                let outcomes: Vec<_> = cells
                    .par_iter()
                    .map(|&c| (c, synthesize_cell(&spec, &loc, records, c, &opts)))
                    .collect();
                let mut b = CellSetsBuilder::new(&spec);
                for (c, o) in outcomes {
                    if let Some(o) = o {
                        b.put(c, &o.candidates, o.incomplete.is_some(), o.lattice);
                    }
                }
                let layer = b.finish();
                if let Some(f) = &file {
                    let tmp = f.with_extension("tmp");
                    std::fs::write(&tmp, layer.encode())?;
                    std::fs::rename(&tmp, f)?;
                }
                let s = tl.elapsed().as_secs_f64();
                cpu += s;
                eprintln!(
                    "layer {k}/{nt}: {s:.1} s wall, {:.0} s in all",
                    t0.elapsed().as_secs_f64()
                );
                layer
            }
        };
        done_layers += 1;
        for j in 0..ny {
            for i in 0..nx {
                if let Some(s) = layer.set(i, j, k) {
                    let c: Vec<_> = s.candidates().collect();
                    all.put((i, j, k), &c, s.incomplete(), s.lattice());
                }
            }
        }
    }
    let sets = all.finish();
    println!(
        "{done_layers}/{nt} heading layers; {:?}; section body {} bytes; synthesised here in {cpu:.0} s wall",
        sets.counts(),
        sets.body_len()
    );
    data.header.format_version = CELLS_FORMAT_VERSION;
    write_atomic_with_cells(output, &data.header, data.records(), Some(&sets))?;
    Ok(())
}
