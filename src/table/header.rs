//! The table header: grid, units, provenance and payload checksum, serialised
//! with bincode 2 (serde mode, fixed-width little-endian integers). This is the
//! only module that touches bincode; the rest of the file layout is in
//! [`format`](super::format).

use super::grid::GridSpec;
use super::nested::TableGrids;
use crate::error::{fmt_num, Error, Result};
use crate::layout::{Layout, LayoutSpec};
use bincode::config::{Configuration, Fixint, Limit, LittleEndian};

/// The newest format version this build reads and writes: version 4, a
/// table with side sections after its records (the cell candidate sets,
/// `cells`).
pub const FORMAT_VERSION: u32 = CELLS_FORMAT_VERSION;
/// The format version of kiwi tables without an inner grid (written as
/// such, so that older builds read them).
pub const FLAT_FORMAT_VERSION: u32 = 1;
/// The format version of kiwi tables with an inner grid ([`TableGrids`]).
pub const NESTED_FORMAT_VERSION: u32 = 2;
/// The format version of tables of any other wheel layout: version 2's
/// header followed by the layout ([`LayoutRecord`]). Kiwi tables are never
/// written in it (versions 1 and 2 are the kiwi's).
pub const LAYOUT_FORMAT_VERSION: u32 = 3;
/// The format version of tables with side sections: version 2's header
/// followed by an optional layout ([`LayoutRecord`]; none for the kiwi),
/// the records, then the sections (docs/format.md). Tables without side
/// sections are never written in it.
pub const CELLS_FORMAT_VERSION: u32 = 4;

/// Largest relative difference between a recorded layout's rows and the
/// rows its spec gives on this platform (the spec's trigonometry may differ
/// by an ulp between platforms' maths libraries).
pub const LAYOUT_ROWS_REL: f64 = 1e-12;

/// Largest encoded header accepted or produced, in bytes. Decoding is limited
/// to this many bytes, so a corrupt string length cannot allocate more.
pub const MAX_HEADER_LEN: usize = 64 * 1024;

/// The units the table's times and positions are expressed in.
///
/// Tables are built in model units (wheel distance 1, wheel speed bound 1,
/// docs/MATH.md §1); a robot with wheel distance `d` and wheel speed `v` scales
/// positions by `d` and times by `d / v`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Normalisation {
    /// Distance from the robot's centre to each wheel (model units: 1).
    pub wheel_distance: f64,
    /// Bound on each wheel's speed (model units: 1).
    pub wheel_speed: f64,
}

impl Normalisation {
    /// Model units: wheel distance 1, wheel speed 1.
    pub const MODEL: Normalisation = Normalisation { wheel_distance: 1.0, wheel_speed: 1.0 };
}

impl Default for Normalisation {
    fn default() -> Self {
        Normalisation::MODEL
    }
}

/// Where a table came from.
#[derive(Clone, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct Provenance {
    /// The builder backend (e.g. `"cpu"`, `"gpu: <adapter name>"`).
    pub backend: String,
    /// The omnisynth version that built the table.
    pub crate_version: String,
    /// The command line (or other description) that built it.
    pub command: String,
    /// Build time, seconds since the Unix epoch.
    pub created_unix: u64,
}

impl Provenance {
    /// Provenance for a table built now by this crate version.
    pub fn new(backend: impl Into<String>, command: impl Into<String>) -> Provenance {
        let created_unix = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0);
        Provenance {
            backend: backend.into(),
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            command: command.into(),
            created_unix,
        }
    }
}

/// The wheel layout a table was built for (format version 3): how it was
/// given and its rows `m_i`, exactly (docs/MATH.md §11.1).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LayoutRecord {
    /// How the layout was given ([`Layout::spec`]).
    pub spec: LayoutSpec,
    /// Its rows, as the builder used them ([`Layout::rows_of_m`]).
    pub rows: Vec<[f64; 3]>,
}

impl LayoutRecord {
    /// The record of a layout.
    #[must_use]
    pub fn of(layout: &Layout) -> LayoutRecord {
        LayoutRecord { spec: layout.spec().clone(), rows: layout.rows_of_m().to_vec() }
    }

    /// The layout, rebuilt from its spec; an error when the spec is not a
    /// layout or its rows differ from the recorded ones by more than
    /// [`LAYOUT_ROWS_REL`] (relative to the largest row).
    pub fn layout(&self) -> Result<Layout> {
        let l = Layout::from_spec(&self.spec)
            .map_err(|e| Error::table(format!("the recorded layout {}: {e}", self.spec)))?;
        let scale = l.row_scale().max(1.0);
        let same = l.rows_of_m().len() == self.rows.len()
            && l.rows_of_m()
                .iter()
                .zip(&self.rows)
                .all(|(a, b)| (0..3).all(|c| (a[c] - b[c]).abs() <= LAYOUT_ROWS_REL * scale));
        if !same {
            return Err(Error::table(format!(
                "the recorded rows of layout {} are not the rows it gives ({:?} recorded, {:?} here)",
                self.spec,
                self.rows,
                l.rows_of_m()
            )));
        }
        Ok(l)
    }
}

/// Everything in a table file besides the node records.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Header {
    /// The file format version ([`FORMAT_VERSION`]); repeated from the file's prelude.
    pub format_version: u32,
    /// The grid the records sample.
    pub spec: GridSpec,
    /// The units of positions and times.
    pub normalisation: Normalisation,
    /// Where the table came from.
    pub provenance: Provenance,
    /// Grid index of the first record: 0 for a whole table; a shard built
    /// with `--shard K/N` stores the contiguous node range
    /// `first_node .. first_node + node_count`.
    pub first_node: u64,
    /// Number of records in the payload (filled in by the writer).
    pub node_count: u64,
    /// Checksum of the payload bytes (filled in by the writer; see
    /// [`format::checksum`](super::format::checksum)).
    pub payload_checksum: u64,
    /// The finer grid near the start ([`TableGrids`]), whose
    /// records follow the main grid's. Format version 2; files of version 1
    /// have none.
    pub inner: Option<GridSpec>,
    /// The wheel layout, for tables of layouts other than the kiwi (format
    /// version 3); `None` is the kiwi (versions 1 and 2).
    pub layout: Option<LayoutRecord>,
}

/// The header of format version 1: [`Header`] without `inner` and `layout`
/// (the first fields of versions 2 and 3).
#[derive(serde::Serialize, serde::Deserialize)]
struct FlatHeader {
    format_version: u32,
    spec: GridSpec,
    normalisation: Normalisation,
    provenance: Provenance,
    first_node: u64,
    node_count: u64,
    payload_checksum: u64,
}

/// The header of format version 2: version 1's fields, then `inner` (a
/// tuple struct of a struct and a field encodes as the fields in order,
/// with nothing between them).
#[derive(serde::Serialize, serde::Deserialize)]
struct NestedHeader(FlatHeader, Option<GridSpec>);

/// The header of format version 3: version 2's fields, then the layout.
#[derive(serde::Serialize, serde::Deserialize)]
struct LayoutHeader(FlatHeader, Option<GridSpec>, LayoutRecord);

/// The header of format version 4: version 2's fields, then the layout if
/// any (the kiwi has none).
#[derive(serde::Serialize, serde::Deserialize)]
struct CellsHeader(FlatHeader, Option<GridSpec>, Option<LayoutRecord>);

impl FlatHeader {
    /// The version-1 fields of a header.
    fn of(h: &Header) -> FlatHeader {
        FlatHeader {
            format_version: h.format_version,
            spec: h.spec,
            normalisation: h.normalisation,
            provenance: h.provenance.clone(),
            first_node: h.first_node,
            node_count: h.node_count,
            payload_checksum: h.payload_checksum,
        }
    }

    /// The header with these fields, `inner` and `layout`.
    fn with(self, inner: Option<GridSpec>, layout: Option<LayoutRecord>) -> Header {
        Header {
            format_version: self.format_version,
            spec: self.spec,
            normalisation: self.normalisation,
            provenance: self.provenance,
            first_node: self.first_node,
            node_count: self.node_count,
            payload_checksum: self.payload_checksum,
            inner,
            layout,
        }
    }
}

impl Header {
    /// A header for `spec` in model units, at the current format version, with
    /// `node_count` set from the spec and a zero payload checksum (the writer
    /// fills both in).
    pub fn new(spec: GridSpec, provenance: Provenance) -> Header {
        Header::nested(spec.into(), provenance)
    }

    /// A header for a kiwi table's grids (see [`Header::new`]): format
    /// version 2 with an inner grid, 1 without.
    pub fn nested(grids: TableGrids, provenance: Provenance) -> Header {
        Header {
            format_version: Header::version_for(&grids),
            spec: grids.outer,
            normalisation: Normalisation::MODEL,
            provenance,
            first_node: 0,
            node_count: grids.node_count(),
            payload_checksum: 0,
            inner: grids.inner,
            layout: None,
        }
    }

    /// A header for a table of `layout`'s grids: [`Header::nested`] for the
    /// kiwi (any layout solved as the kiwi: the same polytope), format
    /// version 3 with the layout recorded otherwise.
    pub fn for_layout(grids: TableGrids, provenance: Provenance, layout: &Layout) -> Header {
        let mut h = Header::nested(grids, provenance);
        if !layout.is_kiwi() {
            h.layout = Some(LayoutRecord::of(layout));
            h.format_version = LAYOUT_FORMAT_VERSION;
        }
        h
    }

    /// The format version a kiwi table of these grids is written in: the
    /// flat version 1 (readable by older builds) unless there is an inner
    /// grid (version 2).
    #[must_use]
    pub fn version_for(grids: &TableGrids) -> u32 {
        if grids.inner.is_some() {
            NESTED_FORMAT_VERSION
        } else {
            FLAT_FORMAT_VERSION
        }
    }

    /// True when the file has side sections after its records (format
    /// version [`CELLS_FORMAT_VERSION`]).
    #[must_use]
    pub fn has_sections(&self) -> bool {
        self.format_version == CELLS_FORMAT_VERSION
    }

    /// The format version this header is written in: 4 with side sections
    /// (whatever its grids and layout), 3 with a layout, otherwise
    /// [`Header::version_for`] its grids.
    #[must_use]
    pub fn expected_version(&self) -> u32 {
        if self.has_sections() {
            CELLS_FORMAT_VERSION
        } else {
            self.version_without_sections()
        }
    }

    /// The format version a table of this header without side sections is
    /// written in: 3 with a layout, otherwise [`Header::version_for`] its
    /// grids.
    #[must_use]
    pub fn version_without_sections(&self) -> u32 {
        if self.layout.is_some() {
            LAYOUT_FORMAT_VERSION
        } else {
            Header::version_for(&self.grids())
        }
    }

    /// The table's wheel layout: the recorded one (versions 3 and 4), the
    /// kiwi otherwise.
    pub fn layout(&self) -> Result<Layout> {
        self.layout.as_ref().map_or_else(|| Ok(Layout::kiwi()), LayoutRecord::layout)
    }

    /// The table's grids: the main grid and the inner one, if any.
    #[must_use]
    pub fn grids(&self) -> TableGrids {
        TableGrids { outer: self.spec, inner: self.inner }
    }

    /// True when the records cover the whole table (not a shard).
    pub fn is_whole(&self) -> bool {
        self.first_node == 0 && self.node_count == self.grids().node_count()
    }

    /// The grid index range the records cover.
    pub fn node_range(&self) -> std::ops::Range<u64> {
        self.first_node..self.first_node.saturating_add(self.node_count)
    }

    /// Check the header's contents: the grids are valid (an inner grid only
    /// in format versions 2 to 4), the layout (versions 3 and 4 only) is a layout
    /// whose spec gives its recorded rows, the record range `first_node ..
    /// first_node + node_count` lies inside the grids, and the normalisation
    /// is finite and positive.
    pub fn validate(&self) -> Result<()> {
        self.grids().validate().map_err(|e| Error::table(format!("grid spec invalid: {e}")))?;
        if self.format_version != self.expected_version() {
            return Err(Error::table(if self.layout.is_some() {
                format!(
                    "format version {} with a layout (version {LAYOUT_FORMAT_VERSION} records one)",
                    self.format_version
                )
            } else {
                format!(
                    "format version {} with{} an inner grid",
                    self.format_version,
                    if self.inner.is_some() { "" } else { "out" }
                )
            }));
        }
        if let Some(l) = &self.layout {
            l.layout()?;
        }
        let want = self.grids().node_count();
        let end = self.first_node.checked_add(self.node_count);
        if self.node_count == 0 || end.is_none_or(|e| e > want) {
            return Err(Error::table(format!(
                "node count in header ({} from node {}) does not match grid spec ({want})",
                self.node_count, self.first_node
            )));
        }
        let n = &self.normalisation;
        for (name, v) in [("wheel_distance", n.wheel_distance), ("wheel_speed", n.wheel_speed)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::table(format!(
                    "normalisation {name} must be finite and > 0 (got {})",
                    fmt_num(v)
                )));
            }
        }
        Ok(())
    }
}

type Config = Configuration<LittleEndian, Fixint, Limit<MAX_HEADER_LEN>>;

fn config() -> Config {
    bincode::config::standard()
        .with_little_endian()
        .with_fixed_int_encoding()
        .with_limit::<MAX_HEADER_LEN>()
}

/// Serialise a header (bincode 2, serde mode, fixed-int little-endian).
/// Fails with [`Error::InvalidTable`] if the encoding exceeds [`MAX_HEADER_LEN`].
pub fn encode(header: &Header) -> Result<Vec<u8>> {
    let bytes =
        encode_as(header).map_err(|e| Error::table(format!("cannot encode header: {e}")))?;
    if bytes.len() > MAX_HEADER_LEN {
        return Err(Error::table(format!(
            "header encodes to {} bytes, more than the {MAX_HEADER_LEN}-byte limit (provenance strings too long?)",
            bytes.len()
        )));
    }
    Ok(bytes)
}

/// Deserialise a header of the file's format `version` (1 to 4; version 1
/// has no inner grid, version 3 adds the layout, version 4 an optional
/// one); every byte of `bytes`
/// must be consumed. Does not [validate](Header::validate) the contents.
/// Fails with [`Error::InvalidTable`].
pub fn decode(bytes: &[u8], version: u32) -> Result<Header> {
    match version {
        FLAT_FORMAT_VERSION => Ok(decode_as::<FlatHeader>(bytes)?.with(None, None)),
        NESTED_FORMAT_VERSION => {
            let NestedHeader(f, inner) = decode_as(bytes)?;
            Ok(f.with(inner, None))
        }
        LAYOUT_FORMAT_VERSION => {
            let LayoutHeader(f, inner, layout) = decode_as(bytes)?;
            Ok(f.with(inner, Some(layout)))
        }
        _ => {
            let CellsHeader(f, inner, layout) = decode_as(bytes)?;
            Ok(f.with(inner, layout))
        }
    }
}

/// Serialise a header: in version 4's layout when it has side sections, in
/// version 3's when it has a layout, in version 1's when it has no inner
/// grid either, in version 2's otherwise (whatever its `format_version`
/// says otherwise; [`Header::validate`] checks that).
fn encode_as(header: &Header) -> std::result::Result<Vec<u8>, bincode::error::EncodeError> {
    let f = FlatHeader::of(header);
    if header.has_sections() {
        return bincode::serde::encode_to_vec(
            CellsHeader(f, header.inner, header.layout.clone()),
            config(),
        );
    }
    match (&header.layout, header.inner) {
        (Some(l), inner) => {
            bincode::serde::encode_to_vec(LayoutHeader(f, inner, l.clone()), config())
        }
        (None, None) => bincode::serde::encode_to_vec(&f, config()),
        (None, inner) => bincode::serde::encode_to_vec(NestedHeader(f, inner), config()),
    }
}

/// Deserialise one header layout, consuming every byte.
fn decode_as<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T> {
    if bytes.len() > MAX_HEADER_LEN {
        return Err(Error::table(format!(
            "header length {} exceeds the {MAX_HEADER_LEN}-byte limit",
            bytes.len()
        )));
    }
    let (h, used): (T, usize) = bincode::serde::decode_from_slice(bytes, config())
        .map_err(|e| Error::table(format!("cannot decode header: {}", decode_error_words(&e))))?;
    if used != bytes.len() {
        return Err(Error::table(format!(
            "header has {} trailing bytes (decoded {used} of {})",
            bytes.len() - used,
            bytes.len()
        )));
    }
    Ok(h)
}

/// A bincode decoding error in words (bincode's own `Display` is its
/// `Debug` dump).
fn decode_error_words(e: &bincode::error::DecodeError) -> String {
    use bincode::error::DecodeError as D;
    match e {
        D::UnexpectedEnd { .. } | D::Io { .. } => "it ends before its last field".into(),
        D::LimitExceeded => "a length field exceeds the decoder's limit".into(),
        D::InvalidIntegerType { .. } | D::NonZeroTypeIsZero { .. } => {
            "an integer field is malformed".into()
        }
        D::UnexpectedVariant { type_name, found, .. } => {
            let what = type_name.rsplit("::").next().unwrap_or(type_name);
            let what = what.split('<').next().unwrap_or(what);
            format!("a field of type {what} has the unknown tag {found}")
        }
        D::Utf8 { inner } => format!("a text field is not valid UTF-8 ({inner})"),
        D::InvalidCharEncoding(_) => "a character field is not valid UTF-8".into(),
        D::InvalidBooleanValue(v) => format!("a yes/no field holds {v} (not 0 or 1)"),
        D::ArrayLengthMismatch { required, found } => {
            format!("an array field has {found} elements instead of {required}")
        }
        D::OutsideUsizeRange(v) => format!("a length field ({v}) is out of range"),
        D::Other(m) => (*m).to_string(),
        D::OtherString(m) => m.clone(),
        _ => "its bytes do not form a header".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Header {
        let spec = GridSpec { extent: 3.0, xy_cells: 8, theta_cells: 16 };
        let mut h = Header::new(
            spec,
            Provenance {
                backend: "cpu".into(),
                crate_version: "0.1.0".into(),
                command: "omnisynth table build".into(),
                created_unix: 1_700_000_000,
            },
        );
        h.payload_checksum = 0xDEAD_BEEF_0123_4567;
        h
    }

    #[test]
    fn roundtrip() {
        let h = sample();
        let b = encode(&h).unwrap();
        assert_eq!(decode(&b, 1).unwrap(), h);
        assert!(h.validate().is_ok());
        // fixed-int little-endian: the format version is the first four bytes
        assert_eq!(&b[0..4], &FLAT_FORMAT_VERSION.to_le_bytes());
        assert_eq!(&b[4..12], &3.0f64.to_le_bytes());
        assert_eq!(&b[12..16], &8u32.to_le_bytes());
    }

    /// A header with an inner grid is format version 2 and round-trips;
    /// version 1 layouts cannot carry one, and the two layouts do not decode
    /// as each other.
    #[test]
    fn nested_roundtrip() {
        let outer = GridSpec { extent: 12.0, xy_cells: 96, theta_cells: 48 };
        let grids = TableGrids::auto(outer);
        let mut h = Header::nested(grids, sample().provenance);
        assert_eq!(h.format_version, NESTED_FORMAT_VERSION);
        assert_eq!(h.grids(), grids);
        assert!(h.validate().is_ok() && h.is_whole());
        let b = encode(&h).unwrap();
        assert_eq!(decode(&b, NESTED_FORMAT_VERSION).unwrap(), h);
        assert!(decode(&b, FLAT_FORMAT_VERSION).is_err());
        let flat = encode(&sample()).unwrap();
        assert!(decode(&flat, NESTED_FORMAT_VERSION).is_err());
        h.format_version = FLAT_FORMAT_VERSION;
        assert!(h.validate().unwrap_err().to_string().contains("with an inner grid"));
        h.format_version = NESTED_FORMAT_VERSION;
        h.node_count = outer.node_count();
        h.first_node = 0;
        assert!(!h.is_whole());
    }

    #[test]
    fn decode_rejects() {
        let b = encode(&sample()).unwrap();
        for n in 0..b.len() {
            assert!(decode(&b[..n], 1).is_err(), "prefix {n}");
        }
        let mut long = b.clone();
        long.push(0);
        assert!(decode(&long, 1).unwrap_err().to_string().contains("trailing"));
        // a string length of 2^60 must fail cleanly, not allocate
        let off = 4 + 8 + 4 + 4 + 16; // version, spec, normalisation → backend length
        let mut huge = b.clone();
        huge[off..off + 8].copy_from_slice(&(1u64 << 60).to_le_bytes());
        assert!(decode(&huge, 1).is_err());
        let mut big = b.clone();
        big[off..off + 8].copy_from_slice(&(60_000u64).to_le_bytes());
        assert!(decode(&big, 1).is_err());
        assert!(decode(&vec![0u8; MAX_HEADER_LEN + 1], 1).is_err());
    }

    /// Version 4 (side sections) is version 2's header and an optional
    /// layout, with or without an inner grid; it validates for any grids and
    /// is the only version whose header may leave the layout out or record it.
    #[test]
    fn sections_version_roundtrip() {
        let outer = GridSpec { extent: 12.0, xy_cells: 96, theta_cells: 48 };
        for grids in [TableGrids::from(sample().spec), TableGrids::auto(outer)] {
            for layout in [None, Some(Layout::xdrive())] {
                let mut h = match &layout {
                    Some(l) => Header::for_layout(grids, sample().provenance, l),
                    None => Header::nested(grids, sample().provenance),
                };
                h.format_version = CELLS_FORMAT_VERSION;
                assert!(h.validate().is_ok() && h.has_sections());
                let b = encode(&h).unwrap();
                assert_eq!(&b[0..4], &CELLS_FORMAT_VERSION.to_le_bytes());
                assert_eq!(decode(&b, CELLS_FORMAT_VERSION).unwrap(), h);
                for v in [FLAT_FORMAT_VERSION, NESTED_FORMAT_VERSION, LAYOUT_FORMAT_VERSION] {
                    assert!(decode(&b, v).is_err(), "version {v} read a version-4 header");
                }
                assert_eq!(h.layout().unwrap().is_kiwi(), layout.is_none());
            }
        }
    }

    /// Every decoding failure is said in words: no debug dumps of the
    /// decoder's error values.
    #[test]
    fn decode_errors_are_words() {
        let nested = Header::nested(
            TableGrids::auto(GridSpec { extent: 12.0, xy_cells: 96, theta_cells: 48 }),
            sample().provenance,
        );
        let layout = Header::for_layout(
            TableGrids::auto(GridSpec { extent: 12.0, xy_cells: 96, theta_cells: 48 }),
            sample().provenance,
            &Layout::mecanum(0.5, 0.4).unwrap(),
        );
        for (h, version) in [
            (sample(), FLAT_FORMAT_VERSION),
            (nested, NESTED_FORMAT_VERSION),
            (layout, LAYOUT_FORMAT_VERSION),
        ] {
            let b = encode(&h).unwrap();
            let mut bad: Vec<Vec<u8>> = (0..b.len()).map(|n| b[..n].to_vec()).collect();
            for i in 0..b.len() {
                for v in [0xFF, 0x80, 0x02] {
                    let mut c = b.clone();
                    c[i] = v;
                    bad.push(c);
                }
            }
            for c in bad {
                let Err(e) = decode(&c, version) else { continue };
                let m = e.to_string();
                assert!(m.starts_with("table file: "), "{m}");
                assert!(!m.contains(['{', '}']) && !m.contains("inner:"), "{m}");
            }
            // Invalid UTF-8 in the command string.
            let at = b.windows(9).position(|w| w == b"omnisynth").unwrap();
            let mut c = b.clone();
            c[at] = 0xFF;
            let m = decode(&c, version).unwrap_err().to_string();
            assert!(m.contains("cannot decode header: a text field is not valid UTF-8"), "{m}");
        }
    }

    /// A layout table's header is format version 3 and round-trips with
    /// its layout, for every kind of spec; the kiwi (and a layout solved as
    /// the kiwi) keeps versions 1 and 2; a recorded row that its spec does
    /// not give, a spec that is no layout and a version that does not match
    /// are refused with messages.
    #[test]
    fn layout_headers_roundtrip() {
        let outer = GridSpec { extent: 6.0, xy_cells: 32, theta_cells: 24 };
        for l in [
            Layout::xdrive(),
            Layout::mecanum(0.5, 0.4).unwrap(),
            Layout::omni(&[60.0, 135.0, 225.0, 300.0]).unwrap(),
            Layout::rows(&[[1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [-1.0, -1.0, 0.5]]).unwrap(),
        ] {
            for grids in [TableGrids::from(outer), TableGrids::auto(outer)] {
                let h = Header::for_layout(grids, sample().provenance, &l);
                assert_eq!(h.format_version, LAYOUT_FORMAT_VERSION);
                assert!(h.validate().is_ok(), "{:?}", l.spec());
                let b = encode(&h).unwrap();
                assert_eq!(decode(&b, LAYOUT_FORMAT_VERSION).unwrap(), h);
                assert!(decode(&b, NESTED_FORMAT_VERSION).is_err());
                assert_eq!(h.layout().unwrap(), l);
            }
        }
        for l in [Layout::kiwi(), Layout::omni(&[0.0, 120.0, 240.0]).unwrap()] {
            let h = Header::for_layout(TableGrids::auto(outer), sample().provenance, &l);
            assert_eq!((h.format_version, h.layout.is_none()), (NESTED_FORMAT_VERSION, true));
            assert!(h.layout().unwrap().is_kiwi());
        }
        let mut h = Header::for_layout(outer.into(), sample().provenance, &Layout::xdrive());
        h.layout.as_mut().unwrap().rows[1][0] += 1e-6;
        assert!(h.validate().unwrap_err().to_string().contains("not the rows it gives"));
        let mut h = Header::for_layout(outer.into(), sample().provenance, &Layout::xdrive());
        h.layout.as_mut().unwrap().spec = LayoutSpec::Mecanum { a: -1.0, b: 0.0 };
        assert!(h.validate().unwrap_err().to_string().contains("recorded layout"));
        let mut h = Header::for_layout(outer.into(), sample().provenance, &Layout::xdrive());
        h.format_version = NESTED_FORMAT_VERSION;
        assert!(h.validate().unwrap_err().to_string().contains("with a layout"));
    }

    #[test]
    fn encode_limit_and_validation() {
        let mut h = sample();
        h.provenance.command = "x".repeat(MAX_HEADER_LEN);
        assert!(encode(&h).unwrap_err().to_string().contains("limit"));
        let mut h = sample();
        h.node_count += 1;
        assert!(h.validate().unwrap_err().to_string().contains("does not match grid spec"));
        let mut h = sample();
        h.spec.xy_cells = 0;
        assert!(h.validate().unwrap_err().to_string().contains("grid spec invalid"));
        let mut h = sample();
        h.normalisation.wheel_speed = f64::NAN;
        assert!(h.validate().unwrap_err().to_string().contains("wheel_speed"));
    }
}
