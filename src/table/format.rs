//! The `.omt` table file: validated reading, and atomic writing.
//!
//! A file is a 32-byte prelude ([`MAGIC`], the format version, the
//! [`ENDIAN_MARKER`], the header's length and [`checksum`]), the bincode
//! [`Header`] ([`header`]), zero padding to a multiple of [`PAYLOAD_ALIGN`]
//! bytes, and one 16-byte [`NodeRecord`] per node, all little-endian. The
//! format (versions, header fields, checksums, record layout, node order,
//! inner grid, shards) is specified once, in `docs/format.md` in the
//! repository.
//!
//! Readers validate everything (magic, marker, version, lengths, both
//! checksums, zero padding, the header's contents, every record) and report the
//! first problem as [`Error::InvalidTable`] naming it; no input makes them panic.
//!
//! Writers replace only new paths and writable regular files, through a
//! temporary file renamed over the target; [`output`] holds that policy, the
//! temporary files' names and the removal of those that dead writers left.
//!
//! Format version 4 appends side sections after the records (framed here:
//! [`SECTION_HEADER_LEN`]); the only one so far is the cell candidate sets,
//! whose body the `cells` module encodes, decodes and validates.

pub mod output;

use super::cells::{CellSets, CELLS_SECTION_KIND, CELLS_SECTION_VERSION};
use super::header::{
    self, Header, CELLS_FORMAT_VERSION, FLAT_FORMAT_VERSION, FORMAT_VERSION, MAX_HEADER_LEN,
};
use super::pages::PagedRecords;
use super::record::{validate_records, NodeRecord};
use super::sys::MappedRecords;
use crate::error::{Error, Result};
use bytemuck::Zeroable;
use std::borrow::Cow;
use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::Path;

/// The first eight bytes of every table file.
pub const MAGIC: [u8; 8] = *b"OMNISYN\0";
/// The first eight bytes of a table file that a streaming build is still
/// writing (or that an interrupted one left): readers refuse it as
/// [`Error::IncompleteTable`]; the build writes [`MAGIC`] over it last
/// (docs/format.md, "Partial files"; the rest of the layout is in the
/// `internal::table::stream::partial` module).
pub const PARTIAL_MAGIC: [u8; 8] = *b"OMNIPRT\0";
/// Endianness marker, stored little-endian (a file showing `0x04030201` is big-endian).
pub const ENDIAN_MARKER: u32 = 0x0102_0304;
/// Length of the fixed prelude before the header (magic, version, marker, header length, header checksum).
pub const PRELUDE_LEN: usize = 32;
/// The payload starts at a multiple of this many bytes.
pub const PAYLOAD_ALIGN: usize = 64;

/// A value aligned to 64 bytes, for embedding a table in the binary so that its
/// records can be used in place:
///
/// ```ignore
/// static BYTES: &Aligned<[u8]> = &Aligned(*include_bytes!("table.omt"));
/// let table = TableData::from_static(&BYTES.0)?; // borrows, no copy
/// ```
#[repr(C, align(64))]
#[derive(Debug)]
pub struct Aligned<B: ?Sized>(pub B);

/// A table's records: owned, borrowed from a `'static` byte buffer (see
/// [`TableData::from_static`]), or copied into huge-page-advised memory (what
/// [`Table::from_data`](super::Table::from_data) does with large tables, see
/// `pages`).
#[derive(Debug)]
pub enum Records {
    /// Records read or copied into memory.
    Owned(Vec<NodeRecord>),
    /// Records used in place from static (embedded) bytes.
    Static(&'static [NodeRecord]),
    /// Records copied into memory that the OS may back with huge pages.
    Paged(PagedRecords),
    /// Records used in place from a read-only mapping of the table file
    /// ([`read_mapped`](super::mapped::read_mapped)).
    Mapped(MappedRecords),
}

impl Clone for Records {
    fn clone(&self) -> Records {
        match self {
            Records::Owned(v) => Records::Owned(v.clone()),
            Records::Static(s) => Records::Static(s),
            Records::Paged(p) => PagedRecords::copy_of(p.as_slice())
                .map_or_else(|| Records::Owned(p.as_slice().to_vec()), Records::Paged),
            Records::Mapped(m) => Records::Mapped(m.clone()),
        }
    }
}

impl Records {
    /// The records as a slice.
    pub fn as_slice(&self) -> &[NodeRecord] {
        match self {
            Records::Owned(v) => v,
            Records::Static(s) => s,
            Records::Paged(p) => p.as_slice(),
            Records::Mapped(m) => m.as_slice(),
        }
    }

    /// True when the records are borrowed in place (no copy was made):
    /// embedded or mapped.
    pub fn is_borrowed(&self) -> bool {
        matches!(self, Records::Static(_) | Records::Mapped(_))
    }

    /// True when the records are read in place from a mapped file.
    pub fn is_mapped(&self) -> bool {
        matches!(self, Records::Mapped(_))
    }

    /// The records as an owned vector (copying if borrowed).
    pub fn into_vec(self) -> Vec<NodeRecord> {
        match self {
            Records::Owned(v) => v,
            Records::Static(s) => s.to_vec(),
            Records::Paged(p) => p.as_slice().to_vec(),
            Records::Mapped(m) => m.as_slice().to_vec(),
        }
    }
}

impl std::ops::Deref for Records {
    type Target = [NodeRecord];
    fn deref(&self) -> &[NodeRecord] {
        self.as_slice()
    }
}

impl PartialEq for Records {
    fn eq(&self, other: &Records) -> bool {
        self.as_slice() == other.as_slice()
    }
}

/// A validated table: its header, one record per grid node, and its side
/// sections (format version 4).
#[derive(Clone, Debug, PartialEq)]
pub struct TableData {
    /// The header (its `node_count` and `payload_checksum` match the records).
    pub header: Header,
    /// The records, in grid index order.
    pub records: Records,
    /// The cell candidate sets of the main grid, when the file has them
    /// (docs/MATH.md §10; `None` for files of versions 1 and 2).
    pub cells: Option<CellSets>,
}

impl TableData {
    /// Parse and validate a table file's bytes; the records are copied.
    pub fn from_bytes(bytes: &[u8]) -> Result<TableData> {
        let (header, payload, sections) = parse(bytes)?;
        let records = records_from_le(payload);
        validate_records(&records)?;
        let cells = parse_sections(&header, sections)?;
        Ok(TableData { header, records: Records::Owned(records), cells })
    }

    /// Parse and validate static bytes (an embedded table, see [`Aligned`]).
    /// On little-endian targets the records are borrowed in place when the
    /// payload is 4-byte aligned; otherwise they are copied.
    pub fn from_static(bytes: &'static [u8]) -> Result<TableData> {
        let (header, payload, sections) = parse(bytes)?;
        let records = match bytemuck::try_cast_slice::<u8, NodeRecord>(payload) {
            Ok(s) if cfg!(target_endian = "little") => Records::Static(s),
            _ => Records::Owned(records_from_le(payload)),
        };
        validate_records(&records)?;
        let cells = parse_sections(&header, sections)?;
        Ok(TableData { header, records, cells })
    }

    /// The records, in grid index order (the main grid's, then the inner grid's).
    pub fn records(&self) -> &[NodeRecord] {
        self.records.as_slice()
    }

    /// The grid the records sample.
    pub fn spec(&self) -> &super::grid::GridSpec {
        &self.header.spec
    }

    /// The table's grids (the main grid and the inner one, if any).
    pub fn grids(&self) -> super::nested::TableGrids {
        self.header.grids()
    }

    /// The file bytes of this table, with its side sections (see
    /// [`to_bytes_with_cells`]).
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        to_bytes_with_cells(&self.header, self.records(), self.cells.as_ref())
    }
}

// ---------------------------------------------------------------------------
// Checksum: XXH64, seed 0.

const P1: u64 = 0x9E37_79B1_85EB_CA87;
const P2: u64 = 0xC2B2_AE3D_27D4_EB4F;
const P3: u64 = 0x1656_67B1_9E37_79F9;
const P4: u64 = 0x85EB_CA77_C2B2_AE63;
const P5: u64 = 0x27D4_EB2F_1656_67C5;

#[inline(always)]
fn xxh_round(acc: u64, input: u64) -> u64 {
    acc.wrapping_add(input.wrapping_mul(P2)).rotate_left(31).wrapping_mul(P1)
}

#[inline(always)]
fn xxh_merge(h: u64, v: u64) -> u64 {
    (h ^ xxh_round(0, v)).wrapping_mul(P1).wrapping_add(P4)
}

#[inline(always)]
fn read_u64(b: &[u8]) -> u64 {
    u64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]])
}

/// Streaming XXH64 (seed 0), the checksum of `.omt` headers and payloads.
/// Feeding the same bytes in any split gives the same [`Checksum::finish`].
#[derive(Clone, Debug)]
pub struct Checksum {
    acc: [u64; 4],
    buf: [u8; 32],
    buf_len: usize,
    total: u64,
}

impl Default for Checksum {
    fn default() -> Self {
        Checksum::new()
    }
}

impl Checksum {
    /// A fresh hasher.
    pub fn new() -> Checksum {
        Checksum {
            acc: [P1.wrapping_add(P2), P2, 0, 0u64.wrapping_sub(P1)],
            buf: [0; 32],
            buf_len: 0,
            total: 0,
        }
    }

    #[inline(always)]
    fn stripe(acc: &mut [u64; 4], s: &[u8]) {
        acc[0] = xxh_round(acc[0], read_u64(&s[0..8]));
        acc[1] = xxh_round(acc[1], read_u64(&s[8..16]));
        acc[2] = xxh_round(acc[2], read_u64(&s[16..24]));
        acc[3] = xxh_round(acc[3], read_u64(&s[24..32]));
    }

    /// Feed bytes.
    pub fn update(&mut self, mut data: &[u8]) {
        self.total = self.total.wrapping_add(data.len() as u64);
        if self.buf_len > 0 {
            let take = (32 - self.buf_len).min(data.len());
            self.buf[self.buf_len..self.buf_len + take].copy_from_slice(&data[..take]);
            self.buf_len += take;
            data = &data[take..];
            if self.buf_len < 32 {
                return;
            }
            let buf = self.buf;
            Self::stripe(&mut self.acc, &buf);
            self.buf_len = 0;
        }
        let mut chunks = data.chunks_exact(32);
        for s in &mut chunks {
            Self::stripe(&mut self.acc, s);
        }
        let rest = chunks.remainder();
        self.buf[..rest.len()].copy_from_slice(rest);
        self.buf_len = rest.len();
    }

    /// The hash of everything fed so far.
    pub fn finish(&self) -> u64 {
        let [v1, v2, v3, v4] = self.acc;
        let mut h = if self.total >= 32 {
            let mut h = v1
                .rotate_left(1)
                .wrapping_add(v2.rotate_left(7))
                .wrapping_add(v3.rotate_left(12))
                .wrapping_add(v4.rotate_left(18));
            for v in [v1, v2, v3, v4] {
                h = xxh_merge(h, v);
            }
            h
        } else {
            P5
        };
        h = h.wrapping_add(self.total);
        let mut rest = &self.buf[..self.buf_len];
        while rest.len() >= 8 {
            h ^= xxh_round(0, read_u64(rest));
            h = h.rotate_left(27).wrapping_mul(P1).wrapping_add(P4);
            rest = &rest[8..];
        }
        if rest.len() >= 4 {
            let w = u32::from_le_bytes([rest[0], rest[1], rest[2], rest[3]]) as u64;
            h ^= w.wrapping_mul(P1);
            h = h.rotate_left(23).wrapping_mul(P2).wrapping_add(P3);
            rest = &rest[4..];
        }
        for &b in rest {
            h ^= (b as u64).wrapping_mul(P5);
            h = h.rotate_left(11).wrapping_mul(P1);
        }
        h ^= h >> 33;
        h = h.wrapping_mul(P2);
        h ^= h >> 29;
        h = h.wrapping_mul(P3);
        h ^= h >> 32;
        h
    }
}

/// XXH64 (seed 0) of `bytes`: the checksum used for headers and payloads.
pub fn checksum(bytes: &[u8]) -> u64 {
    let mut c = Checksum::new();
    c.update(bytes);
    c.finish()
}

// ---------------------------------------------------------------------------
// Layout helpers.

/// Offset of the payload for a header of `header_len` bytes.
pub fn payload_offset(header_len: u64) -> u64 {
    let end = PRELUDE_LEN as u64 + header_len;
    end.div_ceil(PAYLOAD_ALIGN as u64) * PAYLOAD_ALIGN as u64
}

/// Exact file length for a header of `header_len` bytes and `node_count` records
/// (`None` on overflow).
pub fn file_len(header_len: u64, node_count: u64) -> Option<u64> {
    node_count.checked_mul(NodeRecord::SIZE as u64)?.checked_add(payload_offset(header_len))
}

pub(crate) fn table_err(msg: impl Into<String>) -> Error {
    Error::table(msg)
}

/// Validate the 32-byte prelude (or as much of it as the file has) and return
/// `(format_version, header_len, header_checksum)`. A partial build's file
/// ([`PARTIAL_MAGIC`]) is [`Error::IncompleteTable`].
pub(crate) fn parse_prelude(p: &[u8], file_len: u64) -> Result<(u32, u64, u64)> {
    if p.starts_with(&PARTIAL_MAGIC) {
        return Err(Error::IncompleteTable { path: None });
    }
    let n = p.len().min(MAGIC.len());
    if p[..n] != MAGIC[..n] {
        return Err(table_err("not an omnisynth table (bad magic)"));
    }
    if p.len() < PRELUDE_LEN {
        return Err(table_err(format!(
            "truncated: expected at least {PRELUDE_LEN} bytes, file has {file_len}"
        )));
    }
    let u32_at = |o: usize| u32::from_le_bytes([p[o], p[o + 1], p[o + 2], p[o + 3]]);
    let marker = u32_at(12);
    if marker == ENDIAN_MARKER.swap_bytes() {
        return Err(table_err(
            "big-endian file (endianness marker reads 0x04030201); this build reads little-endian tables",
        ));
    }
    if marker != ENDIAN_MARKER {
        return Err(table_err(format!(
            "bad endianness marker 0x{marker:08x} (expected 0x{ENDIAN_MARKER:08x})"
        )));
    }
    let version = u32_at(8);
    if !(FLAT_FORMAT_VERSION..=FORMAT_VERSION).contains(&version) {
        return Err(Error::UnsupportedVersion {
            path: None,
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let header_len = read_u64(&p[16..24]);
    if header_len == 0 || header_len > MAX_HEADER_LEN as u64 {
        return Err(table_err(format!(
            "header length {header_len} out of range (1..={MAX_HEADER_LEN})"
        )));
    }
    let needed = PRELUDE_LEN as u64 + header_len;
    if file_len < needed {
        return Err(table_err(format!(
            "truncated: expected at least {needed} bytes (prelude and header), file has {file_len}"
        )));
    }
    Ok((version, header_len, read_u64(&p[24..32])))
}

/// Check the header bytes and contents; return the header and the exact file length.
pub(crate) fn parse_header(
    bytes: &[u8],
    version: u32,
    stored_checksum: u64,
    file_len: u64,
) -> Result<(Header, u64)> {
    let computed = checksum(bytes);
    if computed != stored_checksum {
        return Err(table_err(format!(
            "header checksum mismatch (stored 0x{stored_checksum:016x}, computed 0x{computed:016x})"
        )));
    }
    let header = header::decode(bytes, version)?;
    if header.format_version != version {
        return Err(table_err(format!(
            "header format version {} does not match the file's ({version})",
            header.format_version
        )));
    }
    header.validate()?;
    let expected = file_len_or_err(bytes.len() as u64, header.node_count)?;
    if file_len < expected {
        return Err(table_err(format!(
            "truncated: expected {expected} bytes, file has {file_len}"
        )));
    }
    if header.has_sections() {
        // The side sections follow the records (checked by parse_sections).
        return Ok((header, expected));
    }
    if file_len > expected {
        return Err(table_err(format!(
            "{} trailing bytes after the payload (expected {expected} bytes, file has {file_len})",
            file_len - expected
        )));
    }
    Ok((header, expected))
}

fn file_len_or_err(header_len: u64, node_count: u64) -> Result<u64> {
    file_len(header_len, node_count)
        .ok_or_else(|| table_err(format!("file size overflows for {node_count} nodes")))
}

pub(crate) fn check_padding(pad: &[u8], start: u64) -> Result<()> {
    match pad.iter().position(|&b| b != 0) {
        Some(p) => Err(table_err(format!("nonzero padding byte at offset {}", start + p as u64))),
        None => Ok(()),
    }
}

fn check_payload(header: &Header, payload: &[u8]) -> Result<()> {
    check_payload_checksum(header, checksum(payload))
}

/// The error of a payload whose checksum is `computed`, if the header's differs.
pub(crate) fn check_payload_checksum(header: &Header, computed: u64) -> Result<()> {
    if computed != header.payload_checksum {
        return Err(table_err(format!(
            "payload checksum mismatch (stored 0x{:016x}, computed 0x{computed:016x})",
            header.payload_checksum
        )));
    }
    Ok(())
}

/// Validate a whole file image up to the payload checksum (not the records);
/// return the header, the payload bytes and the side sections' bytes (empty
/// below format version 4).
fn parse(bytes: &[u8]) -> Result<(Header, &[u8], &[u8])> {
    let flen = bytes.len() as u64;
    let (version, hlen, hsum) = parse_prelude(&bytes[..bytes.len().min(PRELUDE_LEN)], flen)?;
    let hend = PRELUDE_LEN + hlen as usize; // ≤ file length, checked above
    let (header, end) = parse_header(&bytes[PRELUDE_LEN..hend], version, hsum, flen)?;
    let poff = payload_offset(hlen) as usize; // ≤ file length, checked above
    check_padding(&bytes[hend..poff], hend as u64)?;
    let (payload, sections) = bytes[poff..].split_at(end as usize - poff); // end ≤ file length
    check_payload(&header, payload)?;
    Ok((header, payload, sections))
}

// ---------------------------------------------------------------------------
// Side sections (format version 4).

/// Bytes of a side section's own header: kind, version (u32 each), body
/// length and XXH64 of the body (u64 each), and a reserved zero u64.
pub const SECTION_HEADER_LEN: usize = 32;
/// Every side section (header, body, zero padding) fills a multiple of this
/// many bytes, so that the next one starts aligned.
pub const SECTION_ALIGN: usize = 16;

/// The side sections of a version-4 file, `bytes` being everything after
/// its records: sections follow one another to the end of the file, at least
/// one; a cells section (at most one, only in a whole table) is decoded and
/// validated, sections of other kinds are skipped after their checksum.
pub(crate) fn parse_sections(header: &Header, mut bytes: &[u8]) -> Result<Option<CellSets>> {
    if !header.has_sections() {
        return Ok(None);
    }
    if bytes.is_empty() {
        return Err(table_err(format!(
            "format version {CELLS_FORMAT_VERSION} without side sections after the records"
        )));
    }
    let mut cells = None;
    let mut at = 0usize;
    while !bytes.is_empty() {
        let bad =
            |m: String| table_err(format!("side section at byte {at} after the records: {m}"));
        if bytes.len() < SECTION_HEADER_LEN {
            return Err(bad(format!("truncated header ({} bytes)", bytes.len())));
        }
        let u32_at =
            |o: usize| u32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
        let (kind, version) = (u32_at(0), u32_at(4));
        let (len, sum, reserved) =
            (read_u64(&bytes[8..16]), read_u64(&bytes[16..24]), read_u64(&bytes[24..32]));
        if reserved != 0 {
            return Err(bad("reserved field is not zero".into()));
        }
        let total = (len as u128 + SECTION_HEADER_LEN as u128).div_ceil(SECTION_ALIGN as u128)
            * SECTION_ALIGN as u128;
        if total > bytes.len() as u128 {
            return Err(bad(format!(
                "truncated: a body of {len} bytes, {} bytes left in the file",
                bytes.len() - SECTION_HEADER_LEN
            )));
        }
        let (body, pad) = bytes[SECTION_HEADER_LEN..total as usize].split_at(len as usize);
        if pad.iter().any(|&b| b != 0) {
            return Err(bad("nonzero padding after the body".into()));
        }
        let computed = checksum(body);
        if computed != sum {
            return Err(bad(format!(
                "checksum mismatch (stored 0x{sum:016x}, computed 0x{computed:016x})"
            )));
        }
        if kind == CELLS_SECTION_KIND {
            if cells.is_some() {
                return Err(bad("a second cells section".into()));
            }
            if !header.is_whole() {
                return Err(bad("a shard cannot carry a cells section".into()));
            }
            cells = Some(CellSets::decode(version, body, &header.spec)?);
        }
        bytes = &bytes[total as usize..];
        at += total as usize;
    }
    Ok(cells)
}

/// The side-section bytes of `cells` (header, body, padding).
fn cells_section(cells: &CellSets) -> Vec<u8> {
    let body = cells.encode();
    let mut out = Vec::with_capacity(SECTION_HEADER_LEN + body.len() + SECTION_ALIGN);
    out.extend_from_slice(&CELLS_SECTION_KIND.to_le_bytes());
    out.extend_from_slice(&CELLS_SECTION_VERSION.to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&checksum(&body).to_le_bytes());
    out.extend_from_slice(&0u64.to_le_bytes());
    out.extend_from_slice(&body);
    out.resize(out.len().div_ceil(SECTION_ALIGN) * SECTION_ALIGN, 0);
    out
}

/// Decode little-endian record bytes (length a multiple of 16) into a vector.
fn records_from_le(payload: &[u8]) -> Vec<NodeRecord> {
    if cfg!(target_endian = "little") {
        let mut v = vec![NodeRecord::zeroed(); payload.len() / NodeRecord::SIZE];
        bytemuck::cast_slice_mut::<NodeRecord, u8>(&mut v).copy_from_slice(payload);
        v
    } else {
        payload
            .chunks_exact(NodeRecord::SIZE)
            .map(|c| {
                let mut b = [0u8; 16];
                b.copy_from_slice(c);
                NodeRecord::from_le_bytes(&b)
            })
            .collect()
    }
}

/// Convert records just read as raw little-endian bytes to native order (a no-op on LE targets).
fn fix_endian_in_place(records: &mut [NodeRecord]) {
    if cfg!(target_endian = "big") {
        for r in records {
            *r = NodeRecord::from_le_bytes(bytemuck::cast_ref(r));
        }
    }
}

/// The payload bytes of `records` (borrowed on little-endian targets).
fn payload_bytes(records: &[NodeRecord]) -> Cow<'_, [u8]> {
    if cfg!(target_endian = "little") {
        Cow::Borrowed(bytemuck::cast_slice(records))
    } else {
        Cow::Owned(records.iter().flat_map(|r| r.to_le_bytes()).collect())
    }
}

// ---------------------------------------------------------------------------
// Writing.

/// Everything but the payload, ready to write: what comes before it and
/// the side sections after it.
struct Prepared<'a> {
    front: Vec<u8>,
    payload: Cow<'a, [u8]>,
    back: Vec<u8>,
}

fn prepare<'a>(
    header: &Header,
    records: &'a [NodeRecord],
    cells: Option<&CellSets>,
) -> Result<Prepared<'a>> {
    let version =
        if cells.is_some() { CELLS_FORMAT_VERSION } else { header.version_without_sections() };
    if header.format_version != version {
        return Err(table_err(format!(
            "header format version {} cannot be written for these grids (version {version} is)",
            header.format_version
        )));
    }
    header.grids().validate().map_err(|e| table_err(format!("grid spec invalid: {e}")))?;
    let want = header.grids().node_count();
    let n = records.len() as u64;
    if header.first_node.checked_add(n).is_none_or(|e| e > want) || n == 0 {
        return Err(table_err(format!(
            "{n} records from node {} given but the grid spec has {want} nodes",
            header.first_node
        )));
    }
    validate_records(records)?;
    if let Some(c) = cells {
        if header.first_node != 0 || n != want {
            return Err(table_err("a shard cannot carry a cells section"));
        }
        if !c.fits(&header.spec) {
            return Err(table_err("the cells section does not match the main grid"));
        }
    }
    let back = cells.map(cells_section).unwrap_or_default();
    let payload = payload_bytes(records);
    let mut h = header.clone();
    h.node_count = n;
    h.payload_checksum = checksum(&payload);
    h.validate()?;
    let front = front_bytes(&h, MAGIC)?;
    Ok(Prepared { front, payload, back })
}

/// The bytes before the payload of a file with header `h` (as given: its
/// `node_count` and `payload_checksum` are not filled in) and first eight
/// bytes `magic` ([`MAGIC`], or [`PARTIAL_MAGIC`] for a streaming build's
/// partial file): the prelude, the header and the zero padding.
pub(crate) fn front_bytes(h: &Header, magic: [u8; 8]) -> Result<Vec<u8>> {
    let hbytes = header::encode(h)?;
    let hlen = hbytes.len() as u64;
    let poff = payload_offset(hlen) as usize;
    let mut front = Vec::with_capacity(poff);
    front.extend_from_slice(&magic);
    front.extend_from_slice(&h.format_version.to_le_bytes());
    front.extend_from_slice(&ENDIAN_MARKER.to_le_bytes());
    front.extend_from_slice(&hlen.to_le_bytes());
    front.extend_from_slice(&checksum(&hbytes).to_le_bytes());
    front.extend_from_slice(&hbytes);
    front.resize(poff, 0);
    Ok(front)
}

/// The exact bytes [`write_atomic`] writes: `header` with `node_count` and
/// `payload_checksum` filled in, followed by `records`. Fails (with
/// [`Error::InvalidTable`]) when the header or records would not read back: bad
/// format version or grid spec, a record count that does not match the spec,
/// an invalid record, or an oversized header.
pub fn to_bytes(header: &Header, records: &[NodeRecord]) -> Result<Vec<u8>> {
    to_bytes_with_cells(header, records, None)
}

/// [`to_bytes`] with the cell candidate sets as a side section (format
/// version 4: `header.format_version` must be
/// [`CELLS_FORMAT_VERSION`](header::CELLS_FORMAT_VERSION) when `cells` is
/// given, and the table whole).
pub fn to_bytes_with_cells(
    header: &Header,
    records: &[NodeRecord],
    cells: Option<&CellSets>,
) -> Result<Vec<u8>> {
    let p = prepare(header, records, cells)?;
    let mut out = Vec::with_capacity(p.front.len() + p.payload.len() + p.back.len());
    out.extend_from_slice(&p.front);
    out.extend_from_slice(&p.payload);
    out.extend_from_slice(&p.back);
    Ok(out)
}

fn io_err(path: &Path, source: std::io::Error) -> Error {
    Error::Io { path: path.display().to_string(), source }
}

/// Write a table atomically: the bytes of [`to_bytes`] go to a temporary
/// file `.<name>.<pid>.<counter>.tmp` in the target's directory
/// ([`output::create_temp`]), which is flushed, fsynced and renamed over
/// `path`. The header's `node_count` and `payload_checksum` are filled in
/// here.
///
/// The target must be a new path or a writable regular file
/// ([`output::check_target`], checked before writing and again just before
/// the rename): a symbolic link, directory, FIFO, socket, device node or
/// read-only file is refused with [`Error::OutputRefused`] and left as it
/// is. A replaced file keeps its permission bits. Temporary files of this
/// target left by writers that died are removed first
/// ([`output::remove_stale_temps`]). On any failure the temporary file is
/// removed and an existing `path` is left untouched.
///
/// Errors: [`Error::InvalidTable`] for contents that cannot be written (see
/// [`to_bytes`]), [`Error::OutputRefused`] for a path that must not be
/// replaced, [`Error::Io`] with the path involved for I/O failures.
pub fn write_atomic(path: impl AsRef<Path>, header: &Header, records: &[NodeRecord]) -> Result<()> {
    write_atomic_with_cells(path, header, records, None)
}

/// [`write_atomic`] with the cell candidate sets as a side section (see
/// [`to_bytes_with_cells`]).
pub fn write_atomic_with_cells(
    path: impl AsRef<Path>,
    header: &Header,
    records: &[NodeRecord],
    cells: Option<&CellSets>,
) -> Result<()> {
    let path = path.as_ref();
    let prepared = prepare(header, records, cells)?;
    let (dir, name) = output::split_target(path)?;
    output::check_target(path)?;
    output::remove_stale_temps(path);
    let (tmp, file) = output::create_temp(&dir, &name)?;
    let written = (|| -> std::io::Result<()> {
        let mut w = BufWriter::with_capacity(1 << 20, file);
        w.write_all(&prepared.front)?;
        w.write_all(&prepared.payload)?;
        w.write_all(&prepared.back)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(io_err(&tmp, e));
    }
    if let Err(e) = commit_temp(&tmp, path, &dir) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    Ok(())
}

/// Rename the finished temporary file `tmp` over the target `path` (in
/// `dir`), checking the target again first (it may have changed while the
/// table was written) and keeping its permission bits, then make the rename
/// durable. `tmp` is left where it was on failure.
pub(crate) fn commit_temp(tmp: &Path, path: &Path, dir: &Path) -> Result<()> {
    if let Some(perms) = output::check_target(path)? {
        std::fs::set_permissions(tmp, perms).map_err(|e| io_err(tmp, e))?;
    }
    std::fs::rename(tmp, path).map_err(|e| io_err(path, e))?;
    // Make the rename durable (best effort: not every platform can fsync a directory).
    #[cfg(unix)]
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Reading.

/// Read as many bytes as possible into `buf` (stops early only at end of file).
fn read_full(f: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match f.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

/// Read and validate a table file. The records are read straight into an
/// aligned `Vec<NodeRecord>` (no second copy). Errors: [`Error::Io`] with the
/// path for I/O failures, [`Error::InvalidTable`] (prefixed with the path) for
/// malformed contents.
pub fn read(path: impl AsRef<Path>) -> Result<TableData> {
    let path = path.as_ref();
    let with_path = |e: Error| e.with_path(path);
    let io = |e| io_err(path, e);
    let mut f = File::open(path).map_err(io)?;
    let flen = f.metadata().map_err(io)?.len();

    let mut prelude = [0u8; PRELUDE_LEN];
    let got = read_full(&mut f, &mut prelude).map_err(io)?;
    let (version, hlen, hsum) = parse_prelude(&prelude[..got], flen).map_err(with_path)?;

    let mut hbytes = vec![0u8; hlen as usize]; // ≤ MAX_HEADER_LEN
    f.read_exact(&mut hbytes).map_err(io)?;
    let (header, _) = parse_header(&hbytes, version, hsum, flen).map_err(with_path)?;

    let hend = PRELUDE_LEN as u64 + hlen;
    let poff = payload_offset(hlen);
    let mut pad = vec![0u8; (poff - hend) as usize];
    f.read_exact(&mut pad).map_err(io)?;
    check_padding(&pad, hend).map_err(with_path)?;

    let n = usize::try_from(header.node_count)
        .ok()
        .filter(|n| n.checked_mul(NodeRecord::SIZE).is_some())
        .ok_or_else(|| with_path(table_err("table too large for this platform's address space")))?;
    let mut records = vec![NodeRecord::zeroed(); n];
    f.read_exact(bytemuck::cast_slice_mut(&mut records)).map_err(io)?;
    let mut rest = Vec::new();
    if header.has_sections() {
        f.read_to_end(&mut rest).map_err(io)?;
    } else {
        let mut extra = [0u8; 1];
        if read_full(&mut f, &mut extra).map_err(io)? != 0 {
            return Err(with_path(table_err("file grew while being read (trailing bytes)")));
        }
    }
    check_payload(&header, bytemuck::cast_slice(&records)).map_err(with_path)?;
    fix_endian_in_place(&mut records);
    validate_records(&records).map_err(with_path)?;
    let cells = parse_sections(&header, &rest).map_err(with_path)?;
    Ok(TableData { header, records: Records::Owned(records), cells })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xxh64_vectors() {
        assert_eq!(checksum(b""), 0xEF46_DB37_51D8_E999);
        assert_eq!(checksum(b"a"), 0xD24E_C4F1_A98C_6E5B);
        assert_eq!(checksum(b"abc"), 0x44BC_2CF5_AD77_0999);
        assert_eq!(checksum(b"Nobody inspects the spammish repetition"), 0xFBCE_A83C_8A37_8BF1);
    }

    #[test]
    fn streaming_matches_one_shot() {
        let data: Vec<u8> =
            (0..1000u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8).collect();
        for len in [0, 1, 3, 4, 7, 8, 31, 32, 33, 63, 64, 65, 100, 1000] {
            let want = checksum(&data[..len]);
            for split in [1usize, 3, 5, 17, 32, 33] {
                let mut c = Checksum::new();
                for chunk in data[..len].chunks(split) {
                    c.update(chunk);
                }
                assert_eq!(c.finish(), want, "len {len} split {split}");
            }
        }
    }

    #[test]
    fn layout_numbers() {
        assert_eq!(payload_offset(1), 64);
        assert_eq!(payload_offset(32), 64);
        assert_eq!(payload_offset(33), 128);
        assert_eq!(file_len(32, 10), Some(64 + 160));
        assert_eq!(file_len(1, u64::MAX), None);
    }

    #[test]
    fn aligned_coerces_and_aligns() {
        static A: &Aligned<[u8]> = &Aligned([1, 2, 3, 4, 5]);
        assert_eq!(A.0.len(), 5);
        assert_eq!(A.0.as_ptr() as usize % 64, 0);
        assert_eq!(std::mem::align_of::<Aligned<[u8; 3]>>(), 64);
    }

    /// A small valid table, as header and records.
    fn small_table() -> (Header, Vec<NodeRecord>) {
        use crate::table::{Cpu, GridSpec, InnerGrid, TableBuilder};
        let spec = GridSpec::new(2.0, 4, 6).unwrap();
        let built = TableBuilder::new(spec)
            .inner(InnerGrid::None)
            .command("format test")
            .build(&Cpu)
            .unwrap();
        (built.header, built.records)
    }

    /// A fresh scratch directory under the target directory.
    fn scratch(name: &str) -> std::path::PathBuf {
        let d =
            std::env::temp_dir().join(format!("omnisynth-format-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Files in `dir` other than `keep`.
    fn others(dir: &Path, keep: &[&str]) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| !keep.contains(&n.as_str()))
            .collect();
        v.sort();
        v
    }

    /// Paths that are not regular files, and symbolic links, are refused
    /// with a typed error and left exactly as they were; nothing else is left
    /// behind.
    #[cfg(unix)]
    #[test]
    fn special_targets_are_refused_and_kept() {
        use crate::error::OutputRefusal;
        use std::os::unix::fs::FileTypeExt;
        let (h, r) = small_table();
        let d = scratch("special");
        let status = |c: &mut std::process::Command| c.status().unwrap().success();
        // A FIFO.
        let fifo = d.join("f.omt");
        assert!(status(std::process::Command::new("mkfifo").arg(&fifo)));
        let e = write_atomic(&fifo, &h, &r).unwrap_err();
        assert!(matches!(&e, Error::OutputRefused { kind: OutputRefusal::Fifo, .. }), "{e:?}");
        assert!(e.to_string().contains("named pipe"), "{e}");
        assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
        // A symbolic link to a regular file: neither is replaced.
        let target = d.join("target.omt");
        std::fs::write(&target, b"keep me").unwrap();
        let link = d.join("l.omt");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let e = write_atomic(&link, &h, &r).unwrap_err();
        assert!(matches!(e, Error::OutputRefused { kind: OutputRefusal::Symlink, .. }), "{e:?}");
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read(&target).unwrap(), b"keep me");
        // A dangling link.
        let dangling = d.join("dangling.omt");
        std::os::unix::fs::symlink(d.join("nowhere"), &dangling).unwrap();
        let e = write_atomic(&dangling, &h, &r).unwrap_err();
        assert!(matches!(e, Error::OutputRefused { kind: OutputRefusal::Symlink, .. }), "{e:?}");
        assert!(!d.join("nowhere").exists());
        // A directory.
        let sub = d.join("sub.omt");
        std::fs::create_dir(&sub).unwrap();
        let e = write_atomic(&sub, &h, &r).unwrap_err();
        assert!(matches!(e, Error::OutputRefused { kind: OutputRefusal::Directory, .. }), "{e:?}");
        assert!(sub.is_dir());
        // A socket.
        let sock = d.join("s.omt");
        let _listener = std::os::unix::net::UnixListener::bind(&sock).unwrap();
        let e = write_atomic(&sock, &h, &r).unwrap_err();
        assert!(matches!(e, Error::OutputRefused { kind: OutputRefusal::Socket, .. }), "{e:?}");
        assert!(std::fs::symlink_metadata(&sock).unwrap().file_type().is_socket());
        // A character device (a copy of /dev/full's node; creating one needs root).
        let dev = d.join("full.omt");
        if status(std::process::Command::new("mknod").arg(&dev).args(["c", "1", "7"])) {
            let e = write_atomic(&dev, &h, &r).unwrap_err();
            assert!(
                matches!(e, Error::OutputRefused { kind: OutputRefusal::CharDevice, .. }),
                "{e:?}"
            );
            assert!(std::fs::symlink_metadata(&dev).unwrap().file_type().is_char_device());
            std::fs::remove_file(&dev).unwrap();
        }
        assert_eq!(
            others(&d, &["f.omt", "target.omt", "l.omt", "dangling.omt", "sub.omt", "s.omt"]),
            Vec::<String>::new()
        );
        let _ = std::fs::remove_dir_all(&d);
    }

    /// A replaced file keeps its permission bits; a read-only one is refused
    /// and keeps its contents and mode.
    #[cfg(unix)]
    #[test]
    fn permissions_are_kept_and_read_only_files_refused() {
        use crate::error::OutputRefusal;
        use std::os::unix::fs::PermissionsExt;
        let (h, r) = small_table();
        let d = scratch("perms");
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o7777;
        let f = d.join("t.omt");
        std::fs::write(&f, b"old").unwrap();
        std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o640)).unwrap();
        write_atomic(&f, &h, &r).unwrap();
        assert_eq!(mode(&f), 0o640);
        assert_eq!(read(&f).unwrap().records(), &r[..]);
        let ro = d.join("ro.omt");
        std::fs::write(&ro, b"old").unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
        let e = write_atomic(&ro, &h, &r).unwrap_err();
        assert!(
            matches!(e, Error::OutputRefused { kind: OutputRefusal::ReadOnly { mode: 0o444 }, .. }),
            "{e:?}"
        );
        assert!(e.to_string().contains("read-only (mode 0444)"), "{e}");
        assert_eq!(std::fs::read(&ro).unwrap(), b"old");
        assert_eq!(mode(&ro), 0o444);
        assert_eq!(others(&d, &["t.omt", "ro.omt"]), Vec::<String>::new());
        let _ = std::fs::remove_dir_all(&d);
    }

    /// The temporary file of a writer killed with SIGKILL is removed by the
    /// next write to the same target; those of live processes and of other
    /// targets are not.
    #[cfg(target_os = "linux")]
    #[test]
    fn stale_temporaries_of_killed_writers_are_removed() {
        let (h, r) = small_table();
        let d = scratch("stale");
        let target = d.join("t.omt");
        // A writer that creates its temporary file (named by its own pid) and hangs.
        let mut child = std::process::Command::new("sh")
            .arg("-c")
            .arg("head -c 100000 /dev/zero > .t.omt.$$.0.tmp && echo ready && exec sleep 60")
            .current_dir(&d)
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut line = String::new();
        std::io::BufRead::read_line(
            &mut std::io::BufReader::new(child.stdout.take().unwrap()),
            &mut line,
        )
        .unwrap();
        assert_eq!(line.trim(), "ready");
        let dead = child.id();
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let stale = format!(".t.omt.{dead}.0.tmp");
        assert!(d.join(&stale).exists());
        // A live process's (ours) and another target's temporaries stay.
        let live = format!(".t.omt.{}.999.tmp", std::process::id());
        let other = format!(".u.omt.{dead}.0.tmp");
        std::fs::write(d.join(&live), b"").unwrap();
        std::fs::write(d.join(&other), b"").unwrap();
        write_atomic(&target, &h, &r).unwrap();
        assert!(!d.join(&stale).exists(), "the dead writer's temporary file is still there");
        assert_eq!(others(&d, &["t.omt"]), vec![live, other]);
        let _ = std::fs::remove_dir_all(&d);
    }
}
