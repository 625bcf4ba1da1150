//! The `.omt` table file: roundtrip, reproducibility, corruption handling,
//! atomic writes, and the grid's index arithmetic.

use crate::common::build_cpu_grids;
use omnisynth::internal::table::format::Aligned;
use omnisynth::internal::table::format::{
    self, file_len, payload_offset, ENDIAN_MARKER, PRELUDE_LEN,
};
use omnisynth::internal::table::header;
use omnisynth::table::{
    read, to_bytes, write_atomic, GridSpec, Header, NodeRecord, Provenance, TableData,
};
use omnisynth::{Error, Family, Pose};
use omnisynth_testkit::Rng as SplitMix64;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn small_spec() -> GridSpec {
    GridSpec { extent: 2.0, xy_cells: 4, theta_cells: 6 }
}

fn small_header() -> Header {
    Header::new(
        small_spec(),
        Provenance {
            backend: "synthetic".into(),
            crate_version: "0.1.0".into(),
            command: "tests/table_format.rs".into(),
            created_unix: 1_700_000_000,
        },
    )
}

fn synthetic_records(spec: &GridSpec) -> Vec<NodeRecord> {
    (0..spec.node_count())
        .map(|n| {
            let family = Family::ALL[(n % 4) as usize];
            NodeRecord::new(
                0.5 + n as f32 * 0.01,
                family,
                n % 3 == 0,
                (n * 7 % 65_536) as u16,
                (n as f32).sin(),
                (n as f32).cos(),
            )
        })
        .collect()
}

fn small_bytes() -> Vec<u8> {
    let spec = small_spec();
    to_bytes(&small_header(), &synthetic_records(&spec)).unwrap()
}

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d =
        std::env::temp_dir().join(format!("omnisynth-table-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn tmp_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

fn err_text(r: omnisynth::Result<TableData>) -> String {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

/// Assemble a file by hand from the documented layout (independent of the writer).
fn assemble(header_bytes: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(b"OMNISYN\0");
    out.extend_from_slice(&1u32.to_le_bytes());
    out.extend_from_slice(&0x0102_0304u32.to_le_bytes());
    out.extend_from_slice(&(header_bytes.len() as u64).to_le_bytes());
    out.extend_from_slice(&format::checksum(header_bytes).to_le_bytes());
    out.extend_from_slice(header_bytes);
    while out.len() % 64 != 0 {
        out.push(0);
    }
    out.extend_from_slice(payload);
    out
}

fn payload_of(records: &[NodeRecord]) -> Vec<u8> {
    records.iter().flat_map(|r| r.to_le_bytes()).collect()
}

/// A complete header for `records` (node count and checksum filled in).
fn filled_header(records: &[NodeRecord]) -> Header {
    let mut h = small_header();
    h.node_count = records.len() as u64;
    h.payload_checksum = format::checksum(&payload_of(records));
    h
}

#[test]
fn roundtrip_write_read() {
    let dir = scratch("roundtrip");
    let path = dir.join("small.omt");
    let spec = small_spec();
    let recs = synthetic_records(&spec);
    assert_eq!(recs.len(), 180);
    write_atomic(&path, &small_header(), &recs).unwrap();
    let t = read(&path).unwrap();
    assert_eq!(t.records(), &recs[..]);
    assert_eq!(t.header, filled_header(&recs));
    assert_eq!(*t.spec(), spec);
    let on_disk = std::fs::read(&path).unwrap();
    assert_eq!(on_disk, small_bytes());
    let hlen = header::encode(&t.header).unwrap().len() as u64;
    assert_eq!(on_disk.len() as u64, file_len(hlen, t.header.node_count).unwrap());
    let from_mem = TableData::from_bytes(&on_disk).unwrap();
    assert_eq!(from_mem, t);
    assert_eq!(from_mem.to_bytes().unwrap(), on_disk);
    assert!(tmp_files(&dir).is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn layout_matches_documentation() {
    let recs = synthetic_records(&small_spec());
    let hb = header::encode(&filled_header(&recs)).unwrap();
    let by_hand = assemble(&hb, &payload_of(&recs));
    assert_eq!(by_hand, small_bytes());
    let poff = payload_offset(hb.len() as u64) as usize;
    assert_eq!(poff % 64, 0);
    assert_eq!(by_hand.len(), poff + 16 * recs.len());
    assert_eq!(by_hand.len() as u64, file_len(hb.len() as u64, recs.len() as u64).unwrap());
    assert_eq!(&by_hand[16..24], &(hb.len() as u64).to_le_bytes());
}

#[test]
fn reproducible_bytes() {
    let a = small_bytes();
    let b = small_bytes();
    assert_eq!(a, b);
    let dir = scratch("repro");
    let (p1, p2) = (dir.join("a.omt"), dir.join("b.omt"));
    let recs = synthetic_records(&small_spec());
    write_atomic(&p1, &small_header(), &recs).unwrap();
    write_atomic(&p2, &small_header(), &recs).unwrap();
    assert_eq!(std::fs::read(&p1).unwrap(), std::fs::read(&p2).unwrap());
    assert_eq!(std::fs::read(&p1).unwrap(), a);
    // the header's own node_count / payload_checksum are ignored and refilled
    let mut h = small_header();
    h.node_count = 12345;
    h.payload_checksum = 999;
    assert_eq!(to_bytes(&h, &recs).unwrap(), a);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_truncation_is_an_error() {
    let full = small_bytes();
    for len in 0..full.len() {
        let e = err_text(TableData::from_bytes(&full[..len]));
        assert!(e.contains("truncated"), "len {len}: {e}");
    }
    // the file path as well (a sample of lengths)
    let dir = scratch("trunc");
    let path = dir.join("t.omt");
    for len in (0..full.len()).step_by(37).chain([31, 32, 33, 63, 64, full.len() - 1]) {
        std::fs::write(&path, &full[..len]).unwrap();
        let e = err_text(read(&path));
        assert!(e.contains("truncated") && e.contains("t.omt"), "len {len}: {e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn trailing_bytes_are_an_error() {
    let mut full = small_bytes();
    full.push(0);
    let e = err_text(TableData::from_bytes(&full));
    assert!(e.contains("1 trailing bytes"), "{e}");
    full.extend_from_slice(&[0; 16]);
    assert!(err_text(TableData::from_bytes(&full)).contains("17 trailing bytes"));
}

#[test]
fn random_byte_flips() {
    let full = small_bytes();
    let good = TableData::from_bytes(&full).unwrap();
    let mut rng = SplitMix64(0x005E_ED0F_0A11_5EED);
    let (mut errs, mut oks) = (0u32, 0u32);
    let mut kinds = std::collections::BTreeMap::<String, u32>::new();
    for _ in 0..3000 {
        let mut b = full.clone();
        let flips = 1 + rng.below(4) as usize;
        let mut at = Vec::new();
        while at.len() < flips {
            let p = rng.below(b.len() as u64) as usize;
            if !at.contains(&p) {
                at.push(p);
            }
        }
        for &p in &at {
            b[p] ^= 1 + rng.below(255) as u8; // never zero: the byte changes
        }
        match TableData::from_bytes(&b) {
            Ok(t) => {
                oks += 1;
                assert_eq!(
                    t.records(),
                    good.records(),
                    "flip at {at:?} accepted with different records"
                );
            }
            Err(e) => {
                errs += 1;
                let msg = e.to_string();
                let key = [
                    "bad magic",
                    "big-endian",
                    "endianness",
                    "format version",
                    "header length",
                    "truncated",
                    "trailing",
                    "header checksum",
                    "payload checksum",
                    "padding",
                ]
                .iter()
                .find(|k| msg.contains(*k))
                .map(|k| k.to_string())
                .unwrap_or(msg);
                *kinds.entry(key).or_default() += 1;
            }
        }
    }
    println!("3000 flips: {errs} errors, {oks} accepted; by kind: {kinds:?}");
    assert_eq!(errs + oks, 3000);
    // padding is checked too, so every change is detected
    assert_eq!(oks, 0);

    // a few through the file reader
    let dir = scratch("flips");
    let path = dir.join("f.omt");
    for _ in 0..100 {
        let mut b = full.clone();
        let p = rng.below(b.len() as u64) as usize;
        b[p] ^= 1 + rng.below(255) as u8;
        std::fs::write(&path, &b).unwrap();
        assert!(read(&path).is_err(), "flip at {p}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn named_errors() {
    let full = small_bytes();
    let with = |f: &dyn Fn(&mut Vec<u8>)| {
        let mut b = full.clone();
        f(&mut b);
        err_text(TableData::from_bytes(&b))
    };
    let e = with(&|b| b[0] = b'X');
    assert!(e.contains("not an omnisynth table (bad magic)"), "{e}");
    let e = with(&|b| b[8..12].copy_from_slice(&7u32.to_le_bytes()));
    assert!(e.contains("format version 7 not supported (this build reads versions 1 to 4)"), "{e}");
    let e = with(&|b| b[12..16].copy_from_slice(&ENDIAN_MARKER.to_be_bytes()));
    assert!(e.contains("big-endian file"), "{e}");
    let e = with(&|b| b[12..16].copy_from_slice(&0xDEADu32.to_le_bytes()));
    assert!(e.contains("endianness marker"), "{e}");
    let e = with(&|b| b[16..24].copy_from_slice(&(1u64 << 40).to_le_bytes()));
    assert!(e.contains("header length"), "{e}");
    let e = with(&|b| b[PRELUDE_LEN + 3] ^= 0x10);
    assert!(e.contains("header checksum mismatch"), "{e}");
    let last = full.len() - 1;
    let e = with(&|b| b[last] ^= 0x01);
    assert!(e.contains("payload checksum mismatch"), "{e}");
    let e = err_text(TableData::from_bytes(b"OMNI"));
    assert!(e.contains("truncated"), "{e}");
    let e = err_text(TableData::from_bytes(b"PNG"));
    assert!(e.contains("bad magic"), "{e}");
    let e = err_text(TableData::from_bytes(&[]));
    assert!(e.contains("truncated"), "{e}");
}

#[test]
fn content_errors_with_valid_checksums() {
    let recs = synthetic_records(&small_spec());
    // invalid grid spec
    let mut h = filled_header(&recs);
    h.spec.xy_cells = 0;
    let e = err_text(TableData::from_bytes(&assemble(
        &header::encode(&h).unwrap(),
        &payload_of(&recs),
    )));
    assert!(e.contains("grid spec invalid") && e.contains("xy_cells"), "{e}");
    // node count disagrees with the payload
    let mut h = filled_header(&recs);
    h.node_count = 179;
    let e = err_text(TableData::from_bytes(&assemble(
        &header::encode(&h).unwrap(),
        &payload_of(&recs),
    )));
    assert!(e.contains("trailing bytes"), "{e}");
    // header and payload consistent with each other but past the spec's end
    let short = &recs[..179];
    let mut h = filled_header(short);
    h.node_count = 179;
    h.first_node = 2;
    let e = err_text(TableData::from_bytes(&assemble(
        &header::encode(&h).unwrap(),
        &payload_of(short),
    )));
    assert!(
        e.contains("node count in header (179 from node 2) does not match grid spec (180)"),
        "{e}"
    );
    // a consistent shard reads back as one
    let mut h = filled_header(short);
    h.node_count = 179;
    h.first_node = 1;
    let d =
        TableData::from_bytes(&assemble(&header::encode(&h).unwrap(), &payload_of(short))).unwrap();
    assert!(!d.header.is_whole() && d.header.node_range() == (1..180));
    // header format version disagrees with the prelude
    let mut h = filled_header(&recs);
    h.format_version = 2;
    let e = err_text(TableData::from_bytes(&assemble(
        &header::encode(&h).unwrap(),
        &payload_of(&recs),
    )));
    assert!(e.contains("header format version 2"), "{e}");
    // a NaN time, checksummed correctly
    let mut bad = recs.clone();
    bad[77].time = f32::NAN;
    let h = filled_header(&bad);
    let e =
        err_text(TableData::from_bytes(&assemble(&header::encode(&h).unwrap(), &payload_of(&bad))));
    assert!(e.contains("record 77") && e.contains("NaN"), "{e}");
    // a negative time
    let mut bad = recs.clone();
    bad[5].time = -0.5;
    let h = filled_header(&bad);
    let e =
        err_text(TableData::from_bytes(&assemble(&header::encode(&h).unwrap(), &payload_of(&bad))));
    assert!(e.contains("record 5") && e.contains("negative"), "{e}");
    // an unknown family label
    let mut bad = recs.clone();
    bad[9].label = 7;
    let h = filled_header(&bad);
    let e =
        err_text(TableData::from_bytes(&assemble(&header::encode(&h).unwrap(), &payload_of(&bad))));
    assert!(e.contains("record 9") && e.contains("family"), "{e}");
    // nonzero padding
    let h = filled_header(&recs);
    let hb = header::encode(&h).unwrap();
    let mut b = assemble(&hb, &payload_of(&recs));
    let pad_at = PRELUDE_LEN + hb.len();
    assert!(pad_at < payload_offset(hb.len() as u64) as usize, "the small header leaves padding");
    b[pad_at] = 1;
    let e = err_text(TableData::from_bytes(&b));
    assert!(e.contains("padding"), "{e}");
    // trailing garbage inside the header length
    let mut hb2 = header::encode(&h).unwrap();
    hb2.push(0);
    let e = err_text(TableData::from_bytes(&assemble(&hb2, &payload_of(&recs))));
    assert!(e.contains("trailing"), "{e}");
}

#[test]
fn writer_refuses_unreadable_contents() {
    let spec = small_spec();
    let recs = synthetic_records(&spec);
    let mut bad = recs.clone();
    bad[3].time = f32::NAN;
    assert!(to_bytes(&small_header(), &bad).unwrap_err().to_string().contains("record 3"));
    let mut past_end = small_header();
    past_end.first_node = 175;
    assert!(to_bytes(&past_end, &recs[..10]).unwrap_err().to_string().contains("10 records"));
    let mut h = small_header();
    h.format_version = 9;
    assert!(to_bytes(&h, &recs).is_err());
    let mut h = small_header();
    h.spec.theta_cells = 0;
    assert!(to_bytes(&h, &recs).unwrap_err().to_string().contains("grid spec invalid"));
}

#[test]
fn write_atomic_failures_leave_nothing() {
    let dir = scratch("atomic");
    let spec = small_spec();
    let recs = synthetic_records(&spec);

    // non-existent directory
    let missing = dir.join("no-such-dir");
    let r = write_atomic(missing.join("t.omt"), &small_header(), &recs);
    assert!(matches!(r, Err(Error::Io { .. })), "{r:?}");
    assert!(!missing.exists());
    assert!(tmp_files(&dir).is_empty());

    // an existing table is replaced only by a successful write
    let target = dir.join("t.omt");
    write_atomic(&target, &small_header(), &recs).unwrap();
    let v1 = std::fs::read(&target).unwrap();
    let mut bad = recs.clone();
    bad[100].time = f32::NAN;
    assert!(write_atomic(&target, &small_header(), &bad).is_err());
    assert!(write_atomic(&target, &small_header(), &[]).is_err());
    assert_eq!(std::fs::read(&target).unwrap(), v1);
    assert!(tmp_files(&dir).is_empty());

    let mut recs2 = recs.clone();
    recs2[0].time = 42.0;
    write_atomic(&target, &small_header(), &recs2).unwrap();
    assert_eq!(read(&target).unwrap().records()[0].time, 42.0);
    assert_ne!(std::fs::read(&target).unwrap(), v1);
    assert!(tmp_files(&dir).is_empty());

    // a directory at the target is refused (before any temporary file is
    // written, and again before the rename) and left as it is
    let blocker = dir.join("blocked.omt");
    std::fs::create_dir(&blocker).unwrap();
    std::fs::write(blocker.join("keep"), b"x").unwrap();
    let r = write_atomic(&blocker, &small_header(), &recs);
    assert!(matches!(r, Err(Error::OutputRefused { .. })), "{r:?}");
    assert!(blocker.join("keep").exists());
    assert!(tmp_files(&dir).is_empty(), "{:?}", tmp_files(&dir));

    // an unwritable directory (skipped when running as root, which can write anyway)
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let ro = dir.join("readonly");
        std::fs::create_dir(&ro).unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        let probe = ro.join("probe");
        if std::fs::write(&probe, b"").is_ok() {
            let _ = std::fs::remove_file(&probe);
            eprintln!("running with write access to read-only dirs (root?): skipping that case");
        } else {
            let r = write_atomic(ro.join("t.omt"), &small_header(), &recs);
            assert!(matches!(r, Err(Error::Io { .. })), "{r:?}");
            assert!(tmp_files(&ro).is_empty());
            assert!(!ro.join("t.omt").exists());
        }
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    }

    // a path without a file name is refused
    let r = write_atomic(dir.join(".."), &small_header(), &recs);
    assert!(r.is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn io_errors_name_the_path() {
    let dir = scratch("io");
    let p = dir.join("absent.omt");
    match read(&p) {
        Err(Error::Io { path, .. }) => assert!(path.contains("absent.omt")),
        other => panic!("{other:?}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn from_static_borrows_when_aligned() {
    let bytes = small_bytes();
    // a 64-byte-aligned 'static buffer, as include_bytes! into an Aligned would give
    let buf: &'static mut Aligned<[u8; 8192]> = Box::leak(Box::new(Aligned([0u8; 8192])));
    assert!(bytes.len() <= buf.0.len());
    buf.0[..bytes.len()].copy_from_slice(&bytes);
    let stat: &'static [u8] = &buf.0[..bytes.len()];
    assert_eq!(stat.as_ptr() as usize % 64, 0);
    let t = TableData::from_static(stat).unwrap();
    if cfg!(target_endian = "little") {
        assert!(t.records.is_borrowed());
    }
    let owned = TableData::from_bytes(&bytes).unwrap();
    assert_eq!(t.records(), owned.records());
    assert_eq!(t.header, owned.header);

    // misaligned: copied, same contents
    let mis: &'static mut [u8] = Box::leak(vec![0u8; bytes.len() + 8].into_boxed_slice());
    let off = (1..8).find(|o| !(mis.as_ptr() as usize + o).is_multiple_of(4)).unwrap();
    mis[off..off + bytes.len()].copy_from_slice(&bytes);
    let mis: &'static [u8] = &mis[off..off + bytes.len()];
    let t2 = TableData::from_static(mis).unwrap();
    assert!(!t2.records.is_borrowed());
    assert_eq!(t2.records(), owned.records());
    assert!(TableData::from_static(&mis[..mis.len() - 1]).is_err());

    // the documented embedding pattern compiles and aligns
    static EMBED: &Aligned<[u8]> = &Aligned(*b"OMNISYN\0 not a full table");
    assert_eq!(EMBED.0.as_ptr() as usize % 64, 0);
    assert!(err_text(TableData::from_static(&EMBED.0)).contains("truncated"));
}

#[test]
fn grid_index_and_poses() {
    for spec in [
        small_spec(),
        GridSpec { extent: 1.5, xy_cells: 7, theta_cells: 1 },
        GridSpec { extent: 3.0, xy_cells: 1, theta_cells: 5 },
    ] {
        spec.validate().unwrap();
        let (nx, ny, nt) = (spec.nx(), spec.ny(), spec.nt());
        assert_eq!(nx, spec.xy_cells + 1);
        assert_eq!(ny, (spec.xy_cells as f64 * 3f64.sqrt() / 2.0).ceil() as u32 + 2);
        assert_eq!(spec.node_count(), nx as u64 * ny as u64 * nt as u64);
        let h = spec.h();
        let mut want = 0u64;
        for k in 0..nt {
            for j in 0..ny {
                for i in 0..nx {
                    let idx = spec.index(i, j, k);
                    assert_eq!(idx, want, "heading-major order");
                    want += 1;
                    assert_eq!(spec.ijk(idx), (i, j, k));
                    let p = spec.node_pose(idx);
                    assert_eq!(p, spec.node_pose_ijk(i, j, k));
                    assert!((p.x - i as f64 * h).abs() < 1e-12);
                    assert!((p.y - (j as f64 - 1.0) * h).abs() < 1e-12);
                    assert!((p.theta - (-PI + k as f64 * 2.0 * PI / nt as f64)).abs() < 1e-12);
                    // the node's cell reproduces its grid coordinates
                    let (i0, j0, k0, fx, fy, ft) = spec.cell_of(&p).unwrap();
                    assert!(i0 < spec.xy_cells && j0 < ny - 1 && k0 < nt);
                    assert!(((i0 as f64 + fx) - i as f64).abs() < 1e-9);
                    assert!(((j0 as f64 + fy) - j as f64).abs() < 1e-9);
                    let t = (k0 as f64 + ft).rem_euclid(nt as f64);
                    let dk = (t - k as f64).rem_euclid(nt as f64);
                    assert!(dk < 1e-9 || dk > nt as f64 - 1e-9, "k {k}: {k0} + {ft}");
                }
            }
        }
        // the slice of heading k is contiguous
        assert_eq!(spec.index(0, 0, 1.min(nt - 1)), spec.slice_len() * 1.min(nt - 1) as u64);
        // the top row covers the wedge
        assert!(spec.node_pose_ijk(0, ny - 1, 0).y >= spec.extent * 3f64.sqrt() / 2.0 - 1e-12);
        assert!(spec.node_pose_ijk(0, 0, 0).y < 0.0);
    }
}

#[test]
fn grid_cells_interpolate_wedge_goals() {
    let spec = GridSpec { extent: 2.5, xy_cells: 9, theta_cells: 12 };
    let mut rng = SplitMix64(7);
    for _ in 0..20_000 {
        let r = spec.extent * rng.unit().sqrt();
        let a = PI / 3.0 * rng.unit();
        let th = -PI + 2.0 * PI * rng.unit() + 1e-12;
        let g = Pose::new(r * a.cos(), r * a.sin(), th);
        assert!(spec.contains(&g));
        let (i0, j0, k0, fx, fy, ft) = spec.cell_of(&g).expect("wedge goal has a cell");
        for f in [fx, fy, ft] {
            assert!((0.0..=1.0).contains(&f));
        }
        // trilinear interpolation of the node coordinates gives back the goal
        let mut x = 0.0;
        let mut y = 0.0;
        let (mut c, mut s) = (0.0, 0.0);
        for (di, wi) in [(0, 1.0 - fx), (1, fx)] {
            for (dj, wj) in [(0, 1.0 - fy), (1, fy)] {
                for (kk, wk) in [(k0, 1.0 - ft), (spec.next_k(k0), ft)] {
                    let p = spec.node_pose(spec.index(i0 + di, j0 + dj, kk));
                    let w = wi * wj * wk;
                    x += w * p.x;
                    y += w * p.y;
                    // heading: interpolate along the short way from node k0
                    let base = spec.node_pose_ijk(0, 0, k0).theta;
                    let d = omnisynth::internal::model::wrap_angle(p.theta - base);
                    c += w * (base + d);
                    s += w;
                }
            }
        }
        assert!((x - g.x).abs() < 1e-9 && (y - g.y).abs() < 1e-9, "{g:?}");
        assert!(omnisynth::internal::model::wrap_angle(c / s - g.theta).abs() < 1e-9, "{g:?}");
    }
    assert!(!spec.contains(&Pose::new(2.0, 2.0, 0.0)));
    assert!(!spec.contains(&Pose::new(f64::NAN, 0.0, 0.0)));
    assert!(spec.cell_of(&Pose::new(3.0, 0.0, 0.0)).is_none());
    assert!(spec.cell_of(&Pose::new(1.0, -1.0, 0.0)).is_none());
    assert!(spec.cell_of(&Pose::new(1.0, 2.5, 0.0)).is_none());
    assert!(spec.cell_of(&Pose::new(1.0, 0.5, f64::INFINITY)).is_none());
}

#[test]
fn shards_cover_disjointly() {
    for spec in [small_spec(), GridSpec { extent: 1.0, xy_cells: 3, theta_cells: 1 }] {
        let total = spec.node_count();
        for n in [1u64, 2, 3, 7, 64, 179, 180, 181, 1000] {
            let mut next = 0;
            let (mut lo, mut hi) = (u64::MAX, 0);
            for k in 0..n {
                let r = spec.shard(k, n);
                assert_eq!(r.start, next, "shard {k}/{n} contiguous");
                assert!(r.end >= r.start);
                lo = lo.min(r.end - r.start);
                hi = hi.max(r.end - r.start);
                next = r.end;
            }
            assert_eq!(next, total, "{n} shards cover all");
            assert!(hi - lo <= 1, "{n} shards nearly equal");
        }
    }
}

#[test]
fn grid_validation_errors() {
    let bad = GridSpec { extent: f64::NAN, xy_cells: 4, theta_cells: 6 };
    assert!(
        matches!(bad.validate(), Err(Error::InvalidArgument { name: "extent", message: m }) if m.contains("extent"))
    );
    assert!(GridSpec::new(1.0, 0, 6).is_err());
    assert!(GridSpec::new(1.0, 4, 70_000).is_err());
    assert!(GridSpec::new(1.0, 65_535, 65_535).unwrap_err().to_string().contains("2^34"));
    assert_eq!(GridSpec::new(2.0, 4, 6).unwrap(), small_spec());
}

/// A table with an inner grid (format version 2): the file round-trips, its
/// shards tile the combined node range and concatenate to the whole build,
/// the lookups near the start are the inner grid's own (equal to a table of
/// the inner grid alone) and beyond it the main grid's, and a version-1
/// prelude on a version-2 header is refused with a message.
#[test]
fn nested_tables_roundtrip_shard_and_look_up_in_the_inner_grid() {
    use omnisynth::internal::table::header::NESTED_FORMAT_VERSION as FORMAT_VERSION;
    use omnisynth::table::{Table, TableGrids};
    let outer = GridSpec::new(2.0, 4, 8).unwrap();
    let inner = GridSpec::new(0.5, 4, 8).unwrap();
    let grids = TableGrids::new(outer, Some(inner)).unwrap();
    let (h, whole) = build_cpu_grids(&grids, None, "nested test");
    assert_eq!((h.format_version, h.grids()), (FORMAT_VERSION, grids));
    assert_eq!(whole.len() as u64, grids.node_count());
    let bytes = to_bytes(&h, &whole).unwrap();
    assert_eq!(&bytes[8..12], &FORMAT_VERSION.to_le_bytes());
    let data = TableData::from_bytes(&bytes).unwrap();
    assert_eq!(data.grids(), grids);
    assert_eq!(data.records(), &whole[..]);
    // Shards of the combined index, one of them straddling the two grids.
    let mut joined = Vec::new();
    for k in 0..3 {
        let (hk, mut part) = build_cpu_grids(&grids, Some((k, 3)), "shard");
        assert_eq!(hk.first_node, joined.len() as u64);
        joined.append(&mut part);
    }
    assert_eq!(joined.len(), whole.len());
    assert!(joined.iter().zip(&whole).all(|(a, b)| a.to_le_bytes() == b.to_le_bytes()));
    // The inner grid's records are its own grid's build.
    let (hi, alone) = build_cpu_grids(&TableGrids::from(inner), None, "inner");
    assert_eq!(&whole[outer.node_count() as usize..], &alone[..]);
    let nested = Table::from_data(data).unwrap();
    let inner_only =
        Table::from_data(TableData::from_bytes(&to_bytes(&hi, &alone).unwrap()).unwrap()).unwrap();
    let (hc, outer_recs) = build_cpu_grids(&TableGrids::from(outer), None, "outer");
    let outer_only =
        Table::from_data(TableData::from_bytes(&to_bytes(&hc, &outer_recs).unwrap()).unwrap())
            .unwrap();
    let mut rng = SplitMix64(0x0E57_ED01);
    for _ in 0..300 {
        let (r, a, th) = (1.9 * rng.unit(), 2.0 * PI * rng.unit(), PI * (2.0 * rng.unit() - 1.0));
        let g = Pose::new(r * a.cos(), r * a.sin(), th);
        let c = nested.cost_relative(&g);
        if r <= 0.4 {
            assert_eq!(c, inner_only.cost_relative(&g), "{g:?}");
            assert!(nested.lower_bound_relative(&g) >= inner_only.lower_bound_relative(&g) - 1e-12);
        } else if r > 0.5 {
            assert_eq!(c, outer_only.cost_relative(&g), "{g:?}");
        }
    }
    // A version-1 prelude in front of a version-2 header.
    let mut b = bytes.clone();
    b[8..12].copy_from_slice(&1u32.to_le_bytes());
    assert!(TableData::from_bytes(&b).is_err());
}

/// A whole table of a few megabytes moves its records into huge-page-advised
/// memory when it becomes a `Table` (on Linux), with the same contents, and
/// a clone of that data keeps them equal.
#[test]
fn large_tables_page_their_records() {
    use omnisynth::internal::table::format::Records;
    use omnisynth::internal::table::pages::PagedRecords;
    use omnisynth::table::Table;
    let data =
        omnisynth::table::read(concat!(env!("CARGO_MANIFEST_DIR"), "/tables/default.omt")).unwrap();
    let before = data.records().to_vec();
    let t = Table::from_data(data).unwrap();
    assert_eq!(t.records(), &before[..]);
    let paged = matches!(t.data().records, Records::Paged(_));
    assert_eq!(paged, cfg!(target_os = "linux"), "paged: {paged}");
    assert_eq!(t.data().records.clone().as_slice(), &before[..]);
    assert!(PagedRecords::copy_of(&before[..1000]).is_none(), "small tables stay as they are");
}
