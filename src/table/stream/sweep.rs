//! The f64 neighbour sweep of a streaming build, on the partial file's
//! mapped records, in bounded memory and resumable.
//!
//! It computes exactly what [`sweep_f64`](crate::table::build::sweep_f64)
//! computes on the same records (the same Jacobi steps, each node stepped by
//! [`sweep_node`]), but holds no per-node array: a sweep reads the records
//! through a read-only mapping of the file, one window of
//! [`State::window_nodes`] nodes at a time, and appends the improvements it
//! finds to the file's journal; when the sweep is complete they are applied
//! to the records (positioned writes), and the next sweep's active nodes —
//! the neighbours of the nodes just improved — are found window by window
//! by binary search in that journal. Memory: one window's active nodes and
//! improvements. Progress is checkpointed at least every
//! [`CHECKPOINT_SECS`] and at each sweep's end, so a restarted build redoes
//! at most that much; applying a journal twice is harmless.

use super::partial::{PartialFile, State};
use crate::error::Result;
use crate::table::build::{neighbour, sweep_node, SweepStats, FACE_COUNT, MAX_SWEEPS};
use crate::table::grid::GridSpec;
use crate::table::record::NodeRecord;
use rayon::prelude::*;
use std::ops::Range;
use std::time::{Duration, Instant};

/// Most seconds between two checkpoints of a sweep.
pub const CHECKPOINT_SECS: u64 = 2;
/// Journal entries read at a time.
const READ_ENTRIES: usize = 4096;
/// Windows between two releases of the mapping's resident pages
/// ([`sys::release_resident`](crate::table::sys::release_resident)): the
/// sweep keeps at most about this many windows' records (64 MiB with the
/// default window) resident, whatever the table's size.
const RELEASE_WINDOWS: u64 = 64;

/// One grid part's sweep: the records of grid nodes `first..first + len`
/// of `spec` at record position `at` of the file.
pub struct Part<'a> {
    /// The partial file.
    pub file: &'a PartialFile,
    /// The part's grid.
    pub spec: GridSpec,
    /// Grid index of its first node.
    pub first: u64,
    /// Its node count.
    pub len: u64,
    /// Record position of its first node in the file.
    pub at: u64,
    /// `Some(chunk)` when the records are already swept within each chunk
    /// of `chunk` records (from record position 0; [`Backend::sweeps_within_chunks`](crate::table::Backend::sweeps_within_chunks)):
    /// the first sweep then steps only the nodes with a face neighbour in
    /// another chunk instead of every node.
    pub seams: Option<u64>,
}

impl Part<'_> {
    /// The journal entries of sweep `s` (its `(first entry, count)`) whose
    /// grid index lies in `range`, in index order.
    fn entries_in(&self, sweep: (u64, u64), range: &Range<u64>) -> Result<Vec<(u64, NodeRecord)>> {
        let (start, count) = sweep;
        // First entry with index ≥ range.start (entries are sorted by index).
        let (mut lo, mut hi) = (0u64, count);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.file.entry_index(start + mid)? < range.start {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        let mut out = Vec::new();
        while lo < count {
            let take = ((count - lo) as usize).min(READ_ENTRIES);
            let block = self.file.read_entries(start + lo, take)?;
            let before = out.len();
            out.extend(block.iter().take_while(|(i, _)| *i < range.end).copied());
            if out.len() - before < take {
                break;
            }
            lo += take as u64;
        }
        Ok(out)
    }

    /// The nodes of the window `w` (grid indices) that sweep `s + 1` steps:
    /// the face neighbours in the part of the nodes sweep `s` improved
    /// (`prev`), sorted and without repeats.
    fn active_in(&self, prev: (u64, u64), w: &Range<u64>) -> Result<Vec<u64>> {
        let s = &self.spec;
        let (nx, slice) = (s.nx() as u64, s.slice_len());
        let wrap = slice * (s.nt() as u64).saturating_sub(1);
        let part = self.first..self.first + self.len;
        // Nodes whose neighbour may lie in `w`: `w` shifted by every face's index offset.
        let mut sources: Vec<Range<u64>> = [1, nx, slice, wrap]
            .iter()
            .flat_map(|&d| {
                [
                    w.start.saturating_sub(d)..w.end.saturating_sub(d),
                    w.start.saturating_add(d)..w.end.saturating_add(d),
                ]
            })
            .map(|r| r.start.max(part.start)..r.end.min(part.end))
            .filter(|r| r.start < r.end)
            .collect();
        sources.sort_by_key(|r| r.start);
        let mut merged: Vec<Range<u64>> = Vec::new();
        for r in sources {
            match merged.last_mut() {
                Some(m) if r.start <= m.end => m.end = m.end.max(r.end),
                _ => merged.push(r),
            }
        }
        let mut out = Vec::new();
        for r in &merged {
            for (i, _) in self.entries_in(prev, r)? {
                for face in 0..FACE_COUNT {
                    if let Some(m) = neighbour(s, i, face).filter(|m| w.contains(m)) {
                        out.push(m);
                    }
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        Ok(out)
    }

    /// The nodes of window `w` with a face neighbour in the part that lies
    /// in another chunk of `chunk` records.
    fn seam_nodes(&self, w: &Range<u64>, chunk: u64) -> Vec<u64> {
        let chunk = chunk.max(1);
        let part = self.first..self.first + self.len;
        let chunk_of = |i: u64| (self.at + (i - self.first)) / chunk;
        if self.len == 0 || chunk_of(self.first) == chunk_of(self.first + self.len - 1) {
            // The part lies in one chunk: every face neighbour is in it too.
            return Vec::new();
        }
        w.clone()
            .filter(|&i| {
                (0..FACE_COUNT).any(|face| {
                    neighbour(&self.spec, i, face)
                        .is_some_and(|m| part.contains(&m) && chunk_of(m) != chunk_of(i))
                })
            })
            .collect()
    }

    /// Nodes of the part some sweep in `journal` improved, each counted once.
    fn distinct_improved(&self, journal: &[(u64, u64)], window: u64) -> Result<u64> {
        let mut n = 0;
        let mut a = self.first;
        while a < self.first + self.len {
            let w = a..(a + window).min(self.first + self.len);
            let mut ids = Vec::new();
            for &sw in journal {
                ids.extend(self.entries_in(sw, &w)?.into_iter().map(|(i, _)| i));
            }
            ids.sort_unstable();
            ids.dedup();
            n += ids.len() as u64;
            a = w.end;
        }
        Ok(n)
    }

    /// Write sweep `sw`'s journal entries into the records.
    fn apply(&self, sw: (u64, u64)) -> Result<()> {
        let (start, count) = sw;
        let mut done = 0;
        while done < count {
            let take = ((count - done) as usize).min(READ_ENTRIES);
            for (i, rec) in self.file.read_entries(start + done, take)? {
                self.file.write_records(self.at + (i - self.first), &[rec])?;
            }
            done += take as u64;
        }
        Ok(())
    }
}

/// Run (or continue, from `state`) the sweep of `part`, checkpointing
/// through the partial file; the sweep's statistics when it is complete.
/// `state.sweep`, `cursor`, `applying` and `journal` describe where it
/// stands (all zero/empty for a part not started).
pub fn sweep_part(part: &Part<'_>, state: &mut State) -> Result<SweepStats> {
    let file = part.file;
    let window = state.window_nodes.max(1);
    let map = file.map()?;
    let lo = (file.payload_offset + part.at * NodeRecord::SIZE as u64) as usize;
    let hi = lo + (part.len as usize) * NodeRecord::SIZE;
    if state.sweep == 0 {
        state.sweep = 1;
        state.cursor = 0;
        state.active_seen = false;
        state.applying = false;
        state.journal = vec![(0, 0)];
    }
    let mut last = Instant::now();
    let mut windows = 0u64;
    loop {
        let s = state.sweep as usize;
        if !state.applying {
            let prev = (s > 1).then(|| state.journal[s - 2]);
            while state.cursor < part.len {
                let w =
                    part.first + state.cursor..part.first + (state.cursor + window).min(part.len);
                let active: Vec<u64> = match (prev, part.seams) {
                    (None, None) => w.clone().collect(),
                    (None, Some(chunk)) => part.seam_nodes(&w, chunk),
                    (Some(p), _) => part.active_in(p, &w)?,
                };
                if !active.is_empty() {
                    state.active_seen = true;
                    // The records as they were before this sweep (nothing is
                    // written to them until it is complete).
                    let snapshot: &[NodeRecord] = bytemuck::cast_slice(&map[lo..hi]);
                    let better: Vec<(u64, NodeRecord)> = active
                        .par_iter()
                        .filter_map(|&i| {
                            sweep_node(&part.spec, part.first, snapshot, (i - part.first) as usize)
                                .map(|rec| (i, rec))
                        })
                        .collect();
                    let (start, count) = state.journal[s - 1];
                    file.write_entries(start + count, &better)?;
                    state.journal[s - 1].1 += better.len() as u64;
                }
                state.cursor = w.end - part.first;
                windows += 1;
                if windows.is_multiple_of(RELEASE_WINDOWS) {
                    crate::table::sys::release_resident(&map);
                }
                if last.elapsed() >= Duration::from_secs(CHECKPOINT_SECS) {
                    file.checkpoint(state)?;
                    last = Instant::now();
                }
            }
            state.applying = true;
            file.checkpoint(state)?;
        }
        let sw = state.journal[s - 1];
        part.apply(sw)?;
        if sw.1 == 0 || s as u32 >= MAX_SWEEPS {
            let sweeps = if state.active_seen { s as u32 } else { s as u32 - 1 };
            let replacements = state.journal.iter().map(|j| j.1).sum();
            let improved = part.distinct_improved(&state.journal, window)?;
            return Ok(SweepStats { sweeps, improved, replacements });
        }
        state.sweep += 1;
        state.cursor = 0;
        state.active_seen = false;
        state.applying = false;
        state.journal.push((sw.0 + sw.1, 0));
        file.checkpoint(state)?;
        last = Instant::now();
    }
}
