//! The cell candidate sets (docs/MATH.md §10, docs/format.md "Side
//! sections"): a build with them round-trips as format version 4 and its
//! `Table::solve` equals `solve`; tables without them load and solve as
//! before; malformed sections are errors naming the problem; the embedded
//! table has them and sends fewer goals to the full solver with them.

use crate::common::{table_solve_disagreements, Rng};
use omnisynth::internal::table::cells::{CellSets, CELLS_SECTION_KIND};
use omnisynth::internal::table::format::{to_bytes_with_cells, SECTION_HEADER_LEN};
use omnisynth::internal::table::grid::{fold, Locator};
use omnisynth::internal::table::header::{CELLS_FORMAT_VERSION, NESTED_FORMAT_VERSION};
use omnisynth::internal::table::seeded::{accept, solve_candidates, CellCorners};
use omnisynth::internal::table::synthesis::{with_cells, SynthesisOptions, SynthesisReport};
use omnisynth::table::{to_bytes, Built, Cpu, GridSpec, InnerGrid, Table, TableBuilder, TableData};
use omnisynth::{solve_relative, Pose};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// A table built without cell sets, and the same table with its sets
/// added by `synthesis::with_cells`, with the synthesis report.
struct WithCells {
    plain: Built,
    data: TableData,
    report: SynthesisReport,
}

impl WithCells {
    fn of(spec: GridSpec) -> WithCells {
        let plain = TableBuilder::new(spec)
            .inner(InnerGrid::None)
            .command("tests/table_cells.rs")
            .build(&Cpu)
            .unwrap();
        let bytes = to_bytes(&plain.header, &plain.records).unwrap();
        let opts = SynthesisOptions::for_grid(&spec);
        let (data, report) =
            with_cells(TableData::from_bytes(&bytes).unwrap(), &opts, &|_| {}).unwrap();
        WithCells { plain, data, report }
    }

    fn sets(&self) -> &CellSets {
        self.data.cells.as_ref().expect("with_cells adds the sets")
    }
}

/// Extent of the small table: the default table's spacing (`h = 0.125`,
/// 7.5° headings) out to 1.5.
const SMALL_EXTENT: f64 = 1.5;

/// A small table (extent 1.5, 12 cells, 48 headings: the default grid's
/// spacing; no inner grid) with its cell sets, once for the module.
fn small_built() -> &'static WithCells {
    static B: OnceLock<WithCells> = OnceLock::new();
    B.get_or_init(|| WithCells::of(GridSpec::new(SMALL_EXTENT, 12, 48).unwrap()))
}

/// `n` seeded goals uniform in the disc of radius `r` and in heading.
fn goals(seed: u64, n: usize, r: f64) -> Vec<Pose> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            let (rad, a) = (r * rng.unit().sqrt(), rng.range(-PI, PI));
            Pose::new(rad * a.cos(), rad * a.sin(), rng.range(-PI, PI))
        })
        .collect()
}

/// A build with cell sets is format version 4, writes and reads back the
/// same sets (as bytes and through a file), and its `Table::solve` equals
/// `solve` on seeded goals in the extent (never answering fewer without the
/// full solver than the same records without the sets), and every complete
/// set, basins included, gives `solve`'s time where it gives an answer
/// (most goals).
#[test]
fn a_build_with_cells_roundtrips_and_solves_exactly() {
    let w = small_built();
    let sets = w.sets();
    let b = &w.data;
    assert_eq!(b.header.format_version, CELLS_FORMAT_VERSION);
    let r = w.report;
    assert_eq!(r.counts, sets.counts());
    assert!(r.counts.with_set > 0 && r.samples > 0);
    let bytes = to_bytes_with_cells(&b.header, b.records(), Some(sets)).unwrap();
    assert_eq!(&bytes[8..12], &CELLS_FORMAT_VERSION.to_le_bytes());
    let data = TableData::from_bytes(&bytes).unwrap();
    assert_eq!(data.cells.as_ref(), Some(sets));
    assert_eq!(data.to_bytes().unwrap(), bytes);
    let path = std::env::temp_dir().join(format!("omnisynth-cells-{}.omt", std::process::id()));
    std::fs::write(&path, &bytes).unwrap();
    let read = omnisynth::table::read(&path).unwrap();
    let mapped = omnisynth::internal::table::mapped::read_mapped(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(read, data);
    assert_eq!(mapped.cells.as_ref(), Some(sets));
    assert_eq!(mapped.records(), data.records());
    let t = Table::from_data(data).unwrap();
    assert!(t.cells().is_some());
    let gs = goals(0xCE11_0001, 2000, SMALL_EXTENT);
    let bad = table_solve_disagreements(&t, &gs);
    assert!(bad.is_empty(), "{} goals differ:\n{}", bad.len(), bad.join("\n"));
    // The sets are never worse than the agreement rule alone on the same
    // records.
    let plain = w.plain.clone().into_table().unwrap();
    let seeded = |t: &Table| gs.iter().filter(|g| t.solve_seeded(g).is_some()).count();
    let (with, without) = (seeded(&t), seeded(&plain));
    println!(
        "{with} of {} goals answered from the table with its sets, {without} without",
        gs.len()
    );
    assert!(
        with >= without,
        "{with} of {} goals answered with the sets, {without} without",
        gs.len()
    );
    // Every complete set, basins included, solved as the synthesis checks
    // it: the best candidate it accepts equals `solve` on these goals.
    let loc = Locator::new(t.spec());
    let mut solved = 0;
    for g in &gs {
        let (_, c) = fold(&g.wrapped());
        let cc = CellCorners::of(&loc, &c);
        let Some(set) = sets.set(cc.cell.i, cc.cell.j, cc.cell.k).filter(|s| !s.incomplete())
        else {
            continue;
        };
        let corner = cc.load(t.records());
        // `None`: no candidate reached the goal, or the best was slower
        // than the interpolation (then the full solver answers).
        let Some(got) =
            solve_candidates(t.spec(), &c, &cc, &corner, set.candidates(), set.lattice())
                .and_then(|b| accept(t.spec(), &cc, &corner, &c, b))
        else {
            continue;
        };
        let (got, exact) = (got.time(), solve_relative(&c).unwrap().time());
        assert!(
            (got - exact).abs() <= 1e-9 * exact.max(1.0),
            "{g:?}: the set gives {got}, solve {exact}"
        );
        solved += 1;
    }
    assert!(solved * 2 >= gs.len(), "only {solved} goals in complete sets");
}

/// The cell sets are the kiwi's: their synthesis refuses a table of another
/// layout with an error naming it (a version-4 file may record a layout, but
/// no builder gives one sets).
#[test]
fn synthesis_refuses_other_layouts() {
    let spec = GridSpec::new(1.5, 4, 8).unwrap();
    let built = TableBuilder::new(spec)
        .inner(InnerGrid::None)
        .layout(omnisynth::Layout::xdrive())
        .build(&Cpu)
        .unwrap();
    let data = TableData::from_bytes(&to_bytes(&built.header, &built.records).unwrap()).unwrap();
    let e = with_cells(data, &SynthesisOptions::for_grid(&spec), &|_| {}).unwrap_err();
    assert!(e.to_string().contains("xdrive") && e.to_string().contains("kiwi"), "{e}");
}

/// The records of a build with cells are those of a build without (the
/// sets are a side section), and the table without them is version 1 or 2
/// as before, has no sets and still solves exactly (cells whose corners
/// agree re-solved, the rest by the full solver).
#[test]
fn tables_without_cells_load_and_solve_as_before() {
    let w = small_built();
    let plain = w.plain.clone();
    assert_eq!(plain.records, w.data.records());
    assert_eq!(plain.header.format_version, 1);
    let t = plain.into_table().unwrap();
    assert!(t.cells().is_none());
    let bad = table_solve_disagreements(&t, &goals(0xCE11_0002, 500, SMALL_EXTENT));
    assert!(bad.is_empty(), "{} goals differ:\n{}", bad.len(), bad.join("\n"));
    // The embedded table's records written without the section: version 2.
    let e = Table::embedded().data();
    let bytes = to_bytes(
        &{
            let mut h = e.header.clone();
            h.format_version = NESTED_FORMAT_VERSION;
            h
        },
        e.records(),
    )
    .unwrap();
    let d = TableData::from_bytes(&bytes).unwrap();
    assert!(d.cells.is_none() && d.header.format_version == NESTED_FORMAT_VERSION);
}

/// The side section's framing and body are validated: a flipped body byte
/// (checksum), a truncated section, nonzero padding or reserved field, a
/// version-4 file without sections, a cells section written for another
/// grid or on a shard, and a second cells section are errors naming the
/// problem; a section of an unknown kind is skipped.
#[test]
fn malformed_cells_sections_are_errors() {
    let w = small_built();
    let sets = w.sets();
    let b = &w.data;
    let good = to_bytes_with_cells(&b.header, b.records(), Some(sets)).unwrap();
    let end = good.len() - (sets.body_len() + SECTION_HEADER_LEN).div_ceil(16) * 16;
    let err = |bytes: &[u8]| TableData::from_bytes(bytes).unwrap_err().to_string();
    let mut flip = good.clone();
    flip[end + SECTION_HEADER_LEN + 40] ^= 1;
    assert!(err(&flip).contains("checksum mismatch"), "{}", err(&flip));
    assert!(
        err(&good[..good.len() - 16]).contains("truncated"),
        "{}",
        err(&good[..good.len() - 16])
    );
    assert!(err(&good[..end + 8]).contains("truncated header"));
    assert!(err(&good[..end]).contains("without side sections"));
    let mut reserved = good.clone();
    reserved[end + 24] = 1;
    assert!(err(&reserved).contains("reserved"));
    // A second copy of the section.
    let mut twice = good.clone();
    twice.extend_from_slice(&good[end..]);
    assert!(err(&twice).contains("second cells section"));
    // An unknown kind is skipped: the table loads without sets.
    let mut unknown = good.clone();
    unknown[end..end + 4].copy_from_slice(b"XTRA");
    assert!(TableData::from_bytes(&unknown).unwrap().cells.is_none());
    assert_eq!(u32::from_le_bytes(good[end..end + 4].try_into().unwrap()), CELLS_SECTION_KIND);
    // Nonzero padding after the body (the body is a multiple of 4 bytes, the
    // section of 16: the last byte is padding when the body is not).
    if !(sets.body_len() + SECTION_HEADER_LEN).is_multiple_of(16) {
        let mut pad = good.clone();
        *pad.last_mut().unwrap() = 1;
        assert!(err(&pad).contains("padding"), "{}", err(&pad));
    }
    // The writer refuses sets of another grid and sets on a shard.
    let other = WithCells::of(GridSpec::new(3.0, 6, 8).unwrap());
    let e = to_bytes_with_cells(&b.header, b.records(), Some(other.sets())).unwrap_err();
    assert!(e.to_string().contains("does not match"), "{e}");
    let mut shard = b.header.clone();
    shard.node_count -= 1;
    let e = to_bytes_with_cells(&shard, &b.records()[1..], Some(sets)).unwrap_err();
    assert!(e.to_string().contains("shard"), "{e}");
    // A body for another grid, framed correctly, is refused by the reader.
    let body_other = CellSets::decode(1, &other.sets().encode(), &other.data.header.spec).unwrap();
    assert!(CellSets::decode(1, &body_other.encode(), &b.header.spec).is_err());
}

/// The embedded default table carries cell sets, few of them incomplete; on
/// 10^4 seeded random goals uniform in its extent (those of
/// `table_lookup.rs`'s seeded test, where `Table::solve` is checked against
/// `solve`) the full solver answers fewer than half as many goals as on the
/// same records without the sets, and at most 10% of them (8.1% measured on
/// 10^6 goals: goals where a basin that could win does not converge,
/// docs/MATH.md §10.1).
#[test]
fn the_embedded_table_answers_more_goals_from_its_sets() {
    let t = Table::embedded();
    let c = t.cells().expect("the default table has cell sets").counts();
    assert!(c.incomplete * 100 <= c.with_set, "{c:?}");
    let mut d = t.data().clone();
    d.cells = None;
    d.header.format_version = omnisynth::table::Header::version_for(&d.grids());
    let plain = Table::from_data(d).unwrap();
    let gs = goals(0x7AB1_0003, 10_000, t.spec().extent);
    let full = |t: &Table| gs.par_iter().filter(|g| t.solve_seeded(g).is_none()).count();
    let (with, without) = (full(t), full(&plain));
    println!("{c:?}; full solver on {with} of {} goals ({without} without the sets)", gs.len());
    assert!(with * 2 < without, "the full solver answers {with} goals, {without} without the sets");
    assert!(with * 100 <= gs.len() * 10, "the full solver answers {with} of {} goals", gs.len());
}
