//! The partial file of a streaming build: the table's own layout under
//! [`PARTIAL_MAGIC`], followed by the build's durable state and the sweep's
//! journal (docs/format.md, "Partial files").
//!
//! ```text
//! 0        P                 P + 16·n          + 2·SLOT_LEN
//! | front  | records         | state A | state B | journal entries …
//! ```
//!
//! * the *front* is the finished table's prelude, header and padding, with
//!   [`PARTIAL_MAGIC`] for [`MAGIC`] and a zero payload checksum;
//! * the *records* are written where the table has them, chunk by chunk;
//! * the *state* is two [`SLOT_LEN`]-byte slots written alternately, each
//!   with a sequence number and its XXH64: a torn write leaves the other
//!   slot, one checkpoint older, intact;
//! * the *journal* holds the sweep's improvements, [`ENTRY_LEN`] bytes each
//!   (the node's grid index, u64, then its new record), before they are
//!   applied to the records.
//!
//! Every checkpoint first makes the records and journal durable
//! (`fdatasync`), then writes the next state slot and syncs again.

use crate::error::{Error, Result};
use crate::table::build::MAX_SWEEPS;
use crate::table::format::{checksum, output, MAGIC, PARTIAL_MAGIC};
use crate::table::mapped::read_at;
use crate::table::record::NodeRecord;
use crate::table::sys;
use std::ffi::OsStr;
use std::fs::File;
use std::path::{Path, PathBuf};

/// The version of the state slots' layout (in each slot).
pub const STATE_VERSION: u32 = 1;
/// Bytes of one state slot.
pub const SLOT_LEN: u64 = 1024;
/// Bytes of the two state slots.
pub const STATE_LEN: u64 = 2 * SLOT_LEN;
/// Bytes of one journal entry: the grid index (u64) and the record.
pub const ENTRY_LEN: u64 = 8 + NodeRecord::SIZE as u64;
/// The first eight bytes of a valid state slot.
const STATE_MAGIC: [u8; 8] = *b"OMTSTATE";

/// Where a build stands.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Phase {
    /// Solving chunks: [`State::solved`] nodes are written.
    #[default]
    Solving,
    /// Sweeping grid part [`State::part`].
    Sweeping,
    /// Every record is final; the table is being finished.
    Done,
}

/// Totals of a build's report that survive a restart.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Totals {
    /// Seconds of wall-clock time, over every run.
    pub wall_s: f64,
    /// Seconds in device kernels.
    pub device_s: f64,
    /// Seconds of CPU work.
    pub cpu_stage_s: f64,
    /// Nodes the backend re-solved on the CPU.
    pub resolved_on_cpu: u64,
    /// Largest sweep count of any chunk or grid part.
    pub sweeps: u32,
    /// Nodes improved by the backend's sweeps and the builder's.
    pub improved: u64,
    /// Record replacements of the builder's sweeps.
    pub replacements: u64,
}

/// The durable state of a build (one state slot).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State {
    /// Checkpoint number (the newer slot has the larger).
    pub seq: u64,
    /// Nodes per chunk of this build (resumed only with the same).
    pub chunk_nodes: u64,
    /// Nodes per sweep window of this build (resumed only with the same).
    pub window_nodes: u64,
    /// Where the build stands.
    pub phase: Phase,
    /// Nodes of the range solved and written (a prefix of the range).
    pub solved: u64,
    /// The grid part being swept.
    pub part: u32,
    /// The sweep in progress in that part (1-based; 0 before the first).
    pub sweep: u32,
    /// The current sweep has found at least one node to retry.
    pub active_seen: bool,
    /// The current sweep's journal is complete and being applied.
    pub applying: bool,
    /// Next window of the current sweep to compute (a local node offset in the part).
    pub cursor: u64,
    /// Per sweep of the part (sweep `s` at `s − 1`): its first journal entry and entry count.
    pub journal: Vec<(u64, u64)>,
    /// The report so far.
    pub totals: Totals,
}

/// Little-endian field writer for a slot.
struct Put(Vec<u8>);

impl Put {
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
}

/// Little-endian field reader of a slot.
struct Get<'a>(&'a [u8]);

impl Get<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let (a, b) = self.0.split_at(N);
        self.0 = b;
        a.try_into().expect("N bytes")
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take())
    }
    fn f64(&mut self) -> f64 {
        f64::from_bits(self.u64())
    }
}

impl State {
    /// A fresh state for chunks and windows of these sizes.
    #[must_use]
    pub fn new(chunk_nodes: u64, window_nodes: u64) -> State {
        State { chunk_nodes, window_nodes, ..State::default() }
    }

    /// The slot bytes: fields, zero fill, XXH64 of the rest in the last 8 bytes.
    #[must_use]
    pub fn encode(&self) -> Vec<u8> {
        let mut p = Put(Vec::with_capacity(SLOT_LEN as usize));
        p.0.extend_from_slice(&STATE_MAGIC);
        p.u32(STATE_VERSION);
        p.u32(match self.phase {
            Phase::Solving => 0,
            Phase::Sweeping => 1,
            Phase::Done => 2,
        });
        p.u64(self.seq);
        p.u64(self.chunk_nodes);
        p.u64(self.window_nodes);
        p.u64(self.solved);
        p.u32(self.part);
        p.u32(self.sweep);
        p.u32(u32::from(self.active_seen) | u32::from(self.applying) << 1);
        p.u32(self.journal.len() as u32);
        p.u64(self.cursor);
        let t = &self.totals;
        p.f64(t.wall_s);
        p.f64(t.device_s);
        p.f64(t.cpu_stage_s);
        p.u64(t.resolved_on_cpu);
        p.u64(u64::from(t.sweeps));
        p.u64(t.improved);
        p.u64(t.replacements);
        for &(a, b) in &self.journal {
            p.u64(a);
            p.u64(b);
        }
        let mut b = p.0;
        b.resize(SLOT_LEN as usize - 8, 0);
        let sum = checksum(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// The state of a slot's bytes, or `None` when the slot is not a valid one.
    #[must_use]
    pub fn decode(b: &[u8]) -> Option<State> {
        if b.len() != SLOT_LEN as usize || b[..8] != STATE_MAGIC {
            return None;
        }
        let (body, sum) = b.split_at(b.len() - 8);
        if checksum(body).to_le_bytes() != sum {
            return None;
        }
        let mut g = Get(&body[8..]);
        if g.u32() != STATE_VERSION {
            return None;
        }
        let phase = match g.u32() {
            0 => Phase::Solving,
            1 => Phase::Sweeping,
            2 => Phase::Done,
            _ => return None,
        };
        let seq = g.u64();
        let chunk_nodes = g.u64();
        let window_nodes = g.u64();
        let solved = g.u64();
        let part = g.u32();
        let sweep = g.u32();
        let flags = g.u32();
        let sweeps = g.u32() as usize;
        if sweeps > MAX_SWEEPS as usize {
            return None;
        }
        let cursor = g.u64();
        let totals = Totals {
            wall_s: g.f64(),
            device_s: g.f64(),
            cpu_stage_s: g.f64(),
            resolved_on_cpu: g.u64(),
            sweeps: u32::try_from(g.u64()).ok()?,
            improved: g.u64(),
            replacements: g.u64(),
        };
        let journal = (0..sweeps).map(|_| (g.u64(), g.u64())).collect();
        Some(State {
            seq,
            chunk_nodes,
            window_nodes,
            phase,
            solved,
            part,
            sweep,
            active_seen: flags & 1 != 0,
            applying: flags & 2 != 0,
            cursor,
            journal,
            totals,
        })
    }
}

/// An I/O error on the partial file, with its path; a full disk is
/// [`Error::NoSpace`] with the space still needed.
pub fn io_error(path: &Path, e: std::io::Error, needed: u64) -> Error {
    let full = e.kind() == std::io::ErrorKind::StorageFull;
    #[cfg(unix)]
    let full = full || e.raw_os_error() == Some(libc::ENOSPC);
    if full {
        let dir = output::split_target(path).map(|(d, _)| d).unwrap_or_else(|_| ".".into());
        return Error::NoSpace {
            path: path.display().to_string(),
            needed: needed.max(1),
            available: sys::free_space(&dir).unwrap_or(0),
        };
    }
    Error::Io { path: path.display().to_string(), source: e }
}

/// A partial file open for writing.
pub struct PartialFile {
    /// Its path (this process's temporary file of the target).
    pub path: PathBuf,
    file: File,
    /// Offset of the records.
    pub payload_offset: u64,
    /// Number of records.
    pub nodes: u64,
}

impl PartialFile {
    /// Offset of the first state slot.
    fn state_offset(&self) -> u64 {
        self.payload_offset + self.nodes * NodeRecord::SIZE as u64
    }

    /// Offset of the journal's first entry.
    fn journal_offset(&self) -> u64 {
        self.state_offset() + STATE_LEN
    }

    /// Bytes of the file before any journal: front, records and state.
    #[must_use]
    pub fn base_len(&self) -> u64 {
        self.journal_offset()
    }

    /// The open file.
    #[must_use]
    pub fn file(&self) -> &File {
        &self.file
    }

    /// An I/O error on this file.
    pub fn err(&self, e: std::io::Error) -> Error {
        io_error(&self.path, e, 0)
    }

    /// Create this process's temporary file of the target `dir/name`, write
    /// `front` (the partial front, `payload_offset` bytes) and the first
    /// state, preallocating front, records and state.
    ///
    /// Fails with [`Error::NoSpace`] (naming `target`) when the file system
    /// has less room than that, checked once the file could be created (so
    /// that an unwritable directory is reported as such).
    pub fn create(
        target: &Path,
        dir: &Path,
        name: &OsStr,
        front: &[u8],
        nodes: u64,
        state: &State,
    ) -> Result<PartialFile> {
        let (path, file) = output::create_temp(dir, name)?;
        drop(file);
        let need = front.len() as u64 + nodes * NodeRecord::SIZE as u64 + STATE_LEN;
        if let Some(free) = sys::free_space(dir).filter(|&f| f < need) {
            let _ = std::fs::remove_file(&path);
            return Err(Error::NoSpace {
                path: target.display().to_string(),
                needed: need,
                available: free,
            });
        }
        // Read back too (the state, the mapping, the checksum).
        let file = match File::options().read(true).write(true).open(&path) {
            Ok(f) => f,
            Err(e) => {
                let _ = std::fs::remove_file(&path);
                return Err(io_error(&path, e, 0));
            }
        };
        let pf = PartialFile { path, file, payload_offset: front.len() as u64, nodes };
        let made = (|| {
            sys::preallocate(&pf.file, pf.base_len())
                .map_err(|e| io_error(&pf.path, e, pf.base_len()))?;
            pf.write_at(front, 0)?;
            Ok(())
        })();
        if let Err(e) = made {
            let _ = std::fs::remove_file(&pf.path);
            return Err(e);
        }
        let mut st = state.clone();
        pf.write_state(&mut st)?;
        Ok(pf)
    }

    /// Open an existing partial file (after checking its front), and its newest valid state.
    pub fn open(
        path: PathBuf,
        payload_offset: u64,
        nodes: u64,
    ) -> Result<(PartialFile, Option<State>)> {
        let file = File::options()
            .read(true)
            .write(true)
            .open(&path)
            .map_err(|e| io_error(&path, e, 0))?;
        let pf = PartialFile { path, file, payload_offset, nodes };
        let state = pf.read_state();
        Ok((pf, state))
    }

    /// Write `bytes` at `offset`.
    pub fn write_at(&self, bytes: &[u8], offset: u64) -> Result<()> {
        #[cfg(unix)]
        let r = std::os::unix::fs::FileExt::write_all_at(&self.file, bytes, offset);
        #[cfg(windows)]
        let r = (|| {
            let mut done = 0;
            while done < bytes.len() {
                done += std::os::windows::fs::FileExt::seek_write(
                    &self.file,
                    &bytes[done..],
                    offset + done as u64,
                )?;
            }
            Ok(())
        })();
        r.map_err(|e| io_error(&self.path, e, bytes.len() as u64))
    }

    /// Write records at local record position `at` (little-endian).
    pub fn write_records(&self, at: u64, recs: &[NodeRecord]) -> Result<()> {
        let off = self.payload_offset + at * NodeRecord::SIZE as u64;
        if cfg!(target_endian = "little") {
            return self.write_at(bytemuck::cast_slice(recs), off);
        }
        let bytes: Vec<u8> = recs.iter().flat_map(|r| r.to_le_bytes()).collect();
        self.write_at(&bytes, off)
    }

    /// Make everything written so far durable.
    pub fn sync(&self) -> Result<()> {
        self.file.sync_data().map_err(|e| self.err(e))
    }

    /// Checkpoint: sync the records and journal, then write the next state
    /// slot (bumping its sequence number) and sync it.
    pub fn checkpoint(&self, state: &mut State) -> Result<()> {
        self.sync()?;
        self.write_state(state)
    }

    fn write_state(&self, state: &mut State) -> Result<()> {
        state.seq += 1;
        let slot = state.seq % 2;
        self.write_at(&state.encode(), self.state_offset() + slot * SLOT_LEN)?;
        self.sync()
    }

    /// The newest valid state slot.
    #[must_use]
    pub fn read_state(&self) -> Option<State> {
        let mut best: Option<State> = None;
        for slot in 0..2 {
            let mut b = vec![0u8; SLOT_LEN as usize];
            if read_at(&self.file, &mut b, self.state_offset() + slot * SLOT_LEN).is_err() {
                continue;
            }
            if let Some(s) = State::decode(&b) {
                if best.as_ref().is_none_or(|o| s.seq > o.seq) {
                    best = Some(s);
                }
            }
        }
        best
    }

    /// Write journal entries from entry number `at`.
    pub fn write_entries(&self, at: u64, entries: &[(u64, NodeRecord)]) -> Result<()> {
        let mut b = Vec::with_capacity(entries.len() * ENTRY_LEN as usize);
        for (i, r) in entries {
            b.extend_from_slice(&i.to_le_bytes());
            b.extend_from_slice(&r.to_le_bytes());
        }
        self.write_at(&b, self.journal_offset() + at * ENTRY_LEN)
    }

    /// Read `count` journal entries from entry number `at`.
    pub fn read_entries(&self, at: u64, count: usize) -> Result<Vec<(u64, NodeRecord)>> {
        let mut b = vec![0u8; count * ENTRY_LEN as usize];
        read_at(&self.file, &mut b, self.journal_offset() + at * ENTRY_LEN)
            .map_err(|e| self.err(e))?;
        Ok(b.chunks_exact(ENTRY_LEN as usize)
            .map(|c| {
                let idx = u64::from_le_bytes(c[..8].try_into().expect("8 bytes"));
                let rec = NodeRecord::from_le_bytes(c[8..].try_into().expect("16 bytes"));
                (idx, rec)
            })
            .collect())
    }

    /// The grid index of journal entry `at`.
    pub fn entry_index(&self, at: u64) -> Result<u64> {
        let mut b = [0u8; 8];
        read_at(&self.file, &mut b, self.journal_offset() + at * ENTRY_LEN)
            .map_err(|e| self.err(e))?;
        Ok(u64::from_le_bytes(b))
    }

    /// A read-only mapping of the whole file (the records are at
    /// [`PartialFile::payload_offset`]).
    pub fn map(&self) -> Result<memmap2::Mmap> {
        sys::map_read_only(&self.file).map_err(|e| self.err(e))
    }

    /// Finish the table in place: write `front` (the finished table's
    /// prelude, header and padding, of the partial front's length) but its
    /// magic, drop the state and journal, then write [`MAGIC`]; each step
    /// synced. Every intermediate file is recognised on resume
    /// ([`super::classify`]).
    pub fn finish_in_place(&self, front: &[u8]) -> Result<()> {
        debug_assert_eq!(front.len() as u64, self.payload_offset);
        self.write_at(&front[MAGIC.len()..], MAGIC.len() as u64)?;
        self.sync()?;
        let end = self.state_offset();
        self.file.set_len(end).map_err(|e| self.err(e))?;
        self.sync()?;
        self.write_at(&MAGIC, 0)?;
        self.file.sync_all().map_err(|e| self.err(e))
    }
}

/// The first eight bytes of `path`, if it has them.
#[must_use]
pub fn magic_of(path: &Path) -> Option<[u8; 8]> {
    let f = File::open(path).ok()?;
    let mut b = [0u8; 8];
    read_at(&f, &mut b, 0).ok()?;
    Some(b)
}

/// True when `b` starts like a partial file.
#[must_use]
pub fn is_partial_magic(b: &[u8; 8]) -> bool {
    *b == PARTIAL_MAGIC
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_round_trips_and_rejects_damage() {
        let s = State {
            seq: 7,
            chunk_nodes: 1 << 18,
            window_nodes: 1 << 16,
            phase: Phase::Sweeping,
            solved: 123_456,
            part: 1,
            sweep: 3,
            active_seen: true,
            applying: false,
            cursor: 65_536,
            journal: vec![(0, 10), (10, 4), (14, 0)],
            totals: Totals {
                wall_s: 1.5,
                sweeps: 3,
                improved: 9,
                replacements: 14,
                ..Totals::default()
            },
        };
        let b = s.encode();
        assert_eq!(b.len() as u64, SLOT_LEN);
        assert_eq!(State::decode(&b), Some(s));
        for at in [0, 9, 100, 1015, 1020] {
            let mut bad = b.clone();
            bad[at] ^= 1;
            assert_eq!(State::decode(&bad), None, "byte {at}");
        }
        assert_eq!(State::decode(&vec![0; SLOT_LEN as usize]), None);
    }

    #[test]
    fn full_disks_are_no_space_errors() {
        let e =
            io_error(Path::new("/x/.t.omt.1.0.tmp"), std::io::Error::from_raw_os_error(28), 1600);
        match &e {
            Error::NoSpace { path, needed, .. } => {
                assert_eq!((path.as_str(), *needed), ("/x/.t.omt.1.0.tmp", 1600));
            }
            other => panic!("{other:?}"),
        }
        assert!(e.to_string().contains("not enough disk space"), "{e}");
        let e = io_error(Path::new("p"), std::io::Error::from_raw_os_error(13), 0);
        assert!(matches!(e, Error::Io { .. }), "{e:?}");
    }
}
