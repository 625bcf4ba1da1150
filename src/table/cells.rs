//! The cell candidate sets: for every cell of a table's main grid, the
//! candidates that are optimal somewhere inside it (docs/MATH.md §10), so that
//! [`Table::solve`](super::Table::solve) solves only those and takes the best.
//!
//! This module is the side section's data: its in-memory form ([`CellSets`]),
//! its encoding, decoding and validation (the section body of
//! docs/format.md, "The cells section"), and the deduplicating assembler the
//! builder fills ([`CellSetsBuilder`]). It knows nothing of the solver beyond
//! walk ids; the synthesis is in `synthesis`, the solve of a set in `seeded`,
//! and the framing of sections in the file in `format`.
//!
//! Layout: one `u32` entry per cell slot `(i, j, k)` of the main grid (`i <
//! N`, `j < J`, `k < M`, index `(k·J + j)·N + i`, the cells the locator
//! returns), either [`NO_SET`] or the offset in a word array of the cell's
//! set: a header word (the candidate count, the [`SET_INCOMPLETE`] flag, the
//! lattice of the seeds' boxes), then each candidate, a tag word and, for a
//! stored seed, three `f32` words. A stored seed is tried only in the boxes
//! of the cell's sampling lattice where the synthesis needed it (its box
//! mask). Cells with equal sets share one copy.

use super::grid::GridSpec;
use super::record::NodeRecord;
use crate::error::{Error, Result};
use crate::solver::tangent::graph::walk_arcs_of_id;
use std::collections::HashMap;

/// The version of the cells section's body that this build reads and writes.
pub const CELLS_SECTION_VERSION: u32 = 1;

/// The section kind of the cell candidate sets in a version-4 file: the
/// bytes `CELL` read as a little-endian `u32`.
pub const CELLS_SECTION_KIND: u32 = u32::from_le_bytes(*b"CELL");

/// The entry of a cell without a set (cells canonical goals never reach, or
/// a section covering only some cells): [`Table::solve`](super::Table::solve)
/// answers there as for a table without sets (the corners' agreement rule).
pub const NO_SET: u32 = u32::MAX;

/// Bits of a set's header word that hold its candidate count.
pub const SET_COUNT_MASK: u32 = 0xFF;

/// Header-word flag of a set whose completeness could not be argued: the
/// full solver answers goals in the cell (its candidates are kept, for
/// diagnostics).
pub const SET_INCOMPLETE: u32 = 1 << 8;

/// Most candidates in one set (the count's bits).
pub const MAX_SET_LEN: usize = SET_COUNT_MASK as usize;

/// Shift of the set header's lattice field (bits 9..12): the samples per
/// axis `r` of the boxes the seeds' masks refer to (box `b = bx + r·(by +
/// r·bθ)`, `bx = ⌊fx·r⌋` and so on from the goal's fractions in the cell).
pub const SET_LATTICE_SHIFT: u32 = 9;

/// Largest lattice of the seeds' box masks (`r³ ≤ 27` boxes fit a tag word).
pub const MAX_LATTICE: u32 = 3;

/// Bits of a set's header word that must be zero.
const SET_RESERVED_MASK: u32 = !(SET_COUNT_MASK | SET_INCOMPLETE | 0b111 << SET_LATTICE_SHIFT);

/// Shift of a candidate word's tag (bits 28..32); the payload is bits 0..16
/// (a seed's box mask: bits 0..27).
const TAG_SHIFT: u32 = 28;
/// Candidate-word tag of a tangent walk (payload: the walk id).
const TAG_WALK: u32 = 0;
/// Candidate-word tag of a roll/shuffle basin seeded from corners (payload: the mask).
const TAG_CORNERS: u32 = 1;
/// Candidate-word tag of a roll/shuffle basin with a stored seed (three `f32` words follow).
const TAG_SEED: u32 = 2;
/// Bits of a walk's or corner mask's word between the payload and the tag, zero.
const CANDIDATE_RESERVED_MASK: u32 = 0x0FFF_0000;
/// Bits of a seed's tag word that hold its box mask.
const SEED_BOXES_MASK: u32 = (1 << 27) - 1;

/// Bytes of the section body before the entries: `N`, `J`, `M`, a reserved
/// zero word, the entry count and the word count.
pub const BODY_PREFIX_LEN: usize = 32;

/// One candidate of a cell's set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Candidate {
    /// The tangent walk with this id (docs/MATH.md §5), solved by the
    /// certified one-walk solve.
    Walk(u16),
    /// A roll or shuffle basin held by the cell's corners in `mask` (bit
    /// `n` for corner `n` in the order of `seeded::CellCorners`): refined
    /// from their records' `(θ0, y0, T)` interpolated at the query, in the
    /// boxes of the set's lattice in `boxes`.
    Corners {
        /// The corners holding the basin (nonzero).
        mask: u8,
        /// The boxes where it is tried (bits 0..27).
        boxes: u32,
    },
    /// A roll or shuffle basin seen inside the cell only: refined from this
    /// `(θ0, y0, T)`, the extremal at the point of the cell where it was
    /// found, in the boxes of the set's lattice in `boxes` (bit `b` for box
    /// `b`; all ones: everywhere).
    Seed {
        /// Switching-line heading `θ0`.
        theta0: f32,
        /// Switching-line offset `y0`.
        y0: f32,
        /// Duration.
        time: f32,
        /// The boxes where it is tried (bits 0..27).
        boxes: u32,
    },
}

impl Candidate {
    /// Append this candidate's words.
    fn push_words(&self, out: &mut Vec<u32>) {
        match *self {
            Candidate::Walk(id) => out.push(TAG_WALK << TAG_SHIFT | id as u32),
            Candidate::Corners { mask, boxes } => {
                out.extend([TAG_CORNERS << TAG_SHIFT | mask as u32, boxes & SEED_BOXES_MASK])
            }
            Candidate::Seed { theta0, y0, time, boxes } => out.extend([
                TAG_SEED << TAG_SHIFT | boxes & SEED_BOXES_MASK,
                theta0.to_bits(),
                y0.to_bits(),
                time.to_bits(),
            ]),
        }
    }
}

/// A cell's set, as stored: borrowed words.
#[derive(Clone, Copy, Debug)]
pub struct CellSet<'a> {
    head: u32,
    words: &'a [u32],
}

impl<'a> CellSet<'a> {
    /// True when the set's completeness could not be argued (the full
    /// solver answers the cell).
    #[inline]
    #[must_use]
    pub fn incomplete(&self) -> bool {
        self.head & SET_INCOMPLETE != 0
    }

    /// The samples per axis of the lattice the seeds' box masks refer to
    /// (0 or 1: one box, the whole cell).
    #[inline]
    #[must_use]
    pub fn lattice(&self) -> u32 {
        self.head >> SET_LATTICE_SHIFT & 0b111
    }

    /// The number of candidates.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        (self.head & SET_COUNT_MASK) as usize
    }

    /// True when the set has no candidates.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The candidates, in stored order.
    #[inline]
    pub fn candidates(&self) -> Candidates<'a> {
        Candidates { words: self.words, left: self.len() }
    }
}

/// The candidates of a [`CellSet`] (validated words: decoding cannot fail).
#[derive(Clone, Debug)]
pub struct Candidates<'a> {
    words: &'a [u32],
    left: usize,
}

impl Iterator for Candidates<'_> {
    type Item = Candidate;

    #[inline]
    fn next(&mut self) -> Option<Candidate> {
        if self.left == 0 {
            return None;
        }
        self.left -= 1;
        let w = self.words[0];
        let (c, used) = match w >> TAG_SHIFT {
            TAG_WALK => (Candidate::Walk(w as u16), 1),
            TAG_CORNERS => (Candidate::Corners { mask: w as u8, boxes: self.words[1] }, 2),
            _ => (
                Candidate::Seed {
                    theta0: f32::from_bits(self.words[1]),
                    y0: f32::from_bits(self.words[2]),
                    time: f32::from_bits(self.words[3]),
                    boxes: w & SEED_BOXES_MASK,
                },
                4,
            ),
        };
        self.words = &self.words[used..];
        Some(c)
    }
}

/// Counts over a table's cell sets, for people and reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CellCounts {
    /// Cell slots of the main grid.
    pub slots: u64,
    /// Cells with a set (the others are never reached by canonical goals).
    pub with_set: u64,
    /// Cells whose set is marked incomplete.
    pub incomplete: u64,
    /// Candidates over the complete sets, counted per cell.
    pub candidates: u64,
    /// Distinct stored sets.
    pub distinct: u64,
    /// Bytes of the encoded section body.
    pub bytes: u64,
}

/// The cell candidate sets of a table's main grid (the side section).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CellSets {
    cells_x: u32,
    cells_y: u32,
    cells_t: u32,
    entries: Vec<u32>,
    words: Vec<u32>,
}

/// The cell slots `(N, J, M)` of a main grid: the cells its locator returns.
#[must_use]
pub fn cell_dims(spec: &GridSpec) -> (u32, u32, u32) {
    (spec.xy_cells, spec.j_max(), spec.theta_cells)
}

impl CellSets {
    /// The entry index of cell `(i, j, k)`.
    #[inline]
    #[must_use]
    pub fn index(&self, i: u32, j: u32, k: u32) -> usize {
        (k as usize * self.cells_y as usize + j as usize) * self.cells_x as usize + i as usize
    }

    /// The cell dimensions `(N, J, M)`.
    #[must_use]
    pub fn dims(&self) -> (u32, u32, u32) {
        (self.cells_x, self.cells_y, self.cells_t)
    }

    /// True when these sets belong to the main grid `spec`.
    #[must_use]
    pub fn fits(&self, spec: &GridSpec) -> bool {
        self.dims() == cell_dims(spec)
    }

    /// The set of cell `(i, j, k)`, or `None` for a cell without one.
    #[inline]
    #[must_use]
    pub fn set(&self, i: u32, j: u32, k: u32) -> Option<CellSet<'_>> {
        let e = *self.entries.get(self.index(i, j, k))?;
        if e == NO_SET {
            return None;
        }
        let e = e as usize;
        Some(CellSet { head: self.words[e], words: &self.words[e + 1..] })
    }

    /// Counts over the sets.
    #[must_use]
    pub fn counts(&self) -> CellCounts {
        let mut c = CellCounts {
            slots: self.entries.len() as u64,
            distinct: 0,
            bytes: self.body_len() as u64,
            ..CellCounts::default()
        };
        let mut seen = std::collections::HashSet::new();
        for &e in &self.entries {
            if e == NO_SET {
                continue;
            }
            seen.insert(e);
            c.with_set += 1;
            let head = self.words[e as usize];
            if head & SET_INCOMPLETE != 0 {
                c.incomplete += 1;
            } else {
                c.candidates += (head & SET_COUNT_MASK) as u64;
            }
        }
        c.distinct = seen.len() as u64;
        c
    }

    /// The byte length of the encoded body.
    #[must_use]
    pub fn body_len(&self) -> usize {
        BODY_PREFIX_LEN + 4 * (self.entries.len() + self.words.len())
    }

    /// The section body (docs/format.md, "The cells section"), little-endian.
    #[must_use]
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.body_len());
        for v in [self.cells_x, self.cells_y, self.cells_t, 0] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&(self.entries.len() as u64).to_le_bytes());
        out.extend_from_slice(&(self.words.len() as u64).to_le_bytes());
        for w in self.entries.iter().chain(&self.words) {
            out.extend_from_slice(&w.to_le_bytes());
        }
        out
    }

    /// Decode and validate a section body of `version` for the main grid
    /// `spec`: the dimensions are the grid's cells, the lengths match, every
    /// entry is [`NO_SET`] or the offset of a whole set, every set header and
    /// candidate word is well formed (known tags, zero reserved bits, valid
    /// walk ids, non-empty corner masks, finite seeds with `|y0| ≤ 2.2` and a
    /// positive time). Errors are [`Error::InvalidTable`] naming the problem.
    pub fn decode(version: u32, body: &[u8], spec: &GridSpec) -> Result<CellSets> {
        let bad = |m: String| Error::table(format!("cells section: {m}"));
        if version != CELLS_SECTION_VERSION {
            return Err(bad(format!(
                "version {version} not supported (this build reads version {CELLS_SECTION_VERSION})"
            )));
        }
        if body.len() < BODY_PREFIX_LEN {
            return Err(bad(format!(
                "{} bytes, shorter than its {BODY_PREFIX_LEN}-byte prefix",
                body.len()
            )));
        }
        let u32_at =
            |o: usize| u32::from_le_bytes([body[o], body[o + 1], body[o + 2], body[o + 3]]);
        let u64_at = |o: usize| u64::from(u32_at(o)) | u64::from(u32_at(o + 4)) << 32;
        let dims = (u32_at(0), u32_at(4), u32_at(8));
        let want = cell_dims(spec);
        if dims != want {
            return Err(bad(format!(
                "cells {}x{}x{} do not match the main grid's {}x{}x{}",
                dims.0, dims.1, dims.2, want.0, want.1, want.2
            )));
        }
        if u32_at(12) != 0 {
            return Err(bad("reserved word is not zero".into()));
        }
        let slots = dims.0 as u64 * dims.1 as u64 * dims.2 as u64;
        let (n_entries, n_words) = (u64_at(16), u64_at(24));
        if n_entries != slots {
            return Err(bad(format!("{n_entries} entries for {slots} cells")));
        }
        let expected = n_entries
            .checked_add(n_words)
            .and_then(|n| n.checked_mul(4))
            .and_then(|n| n.checked_add(BODY_PREFIX_LEN as u64));
        if expected != Some(body.len() as u64) {
            return Err(bad(format!(
                "{} bytes for {n_entries} entries and {n_words} words",
                body.len()
            )));
        }
        let words_of =
            |from: usize, n: usize| -> Vec<u32> { (0..n).map(|m| u32_at(from + 4 * m)).collect() };
        let entries = words_of(BODY_PREFIX_LEN, n_entries as usize);
        let words = words_of(BODY_PREFIX_LEN + 4 * n_entries as usize, n_words as usize);
        let sets = CellSets { cells_x: dims.0, cells_y: dims.1, cells_t: dims.2, entries, words };
        sets.validate()?;
        Ok(sets)
    }

    /// Check every entry and the set it points to (see [`CellSets::decode`]).
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Error::table(format!("cells section: {m}"));
        let mut checked: HashMap<u32, ()> = HashMap::new();
        for (n, &e) in self.entries.iter().enumerate() {
            if e == NO_SET || checked.contains_key(&e) {
                continue;
            }
            check_set(&self.words, e as usize).map_err(|m| bad(format!("cell {n}: {m}")))?;
            checked.insert(e, ());
        }
        Ok(())
    }
}

/// Check the set at word offset `at`; the problem, if any.
fn check_set(words: &[u32], at: usize) -> std::result::Result<(), String> {
    let Some(&head) = words.get(at) else {
        return Err(format!("set offset {at} beyond the {} words", words.len()));
    };
    if head & SET_RESERVED_MASK != 0 {
        return Err(format!("set header 0x{head:08x} has reserved bits set"));
    }
    let lattice = head >> SET_LATTICE_SHIFT & 0b111;
    if lattice > MAX_LATTICE {
        return Err(format!("set lattice {lattice} above {MAX_LATTICE}"));
    }
    let boxes = lattice.max(1).pow(3);
    let mut p = at + 1;
    for c in 0..(head & SET_COUNT_MASK) {
        let Some(&w) = words.get(p) else {
            return Err(format!("candidate {c} beyond the words"));
        };
        if w >> TAG_SHIFT != TAG_SEED && w & CANDIDATE_RESERVED_MASK != 0 {
            return Err(format!("candidate word 0x{w:08x} has reserved bits set"));
        }
        let payload = w & 0xFFFF;
        p += match w >> TAG_SHIFT {
            TAG_WALK if walk_is_valid(payload as u16) => 1,
            TAG_WALK => return Err(format!("invalid walk id {payload}")),
            TAG_CORNERS if (1..=0xFF).contains(&payload) => {
                let Some(&mask) = words.get(p + 1) else {
                    return Err(format!("boxes of candidate {c} beyond the words"));
                };
                if mask == 0 || mask >> boxes != 0 {
                    return Err(format!("corner basin box mask 0x{mask:x} for {boxes} boxes"));
                }
                2
            }
            TAG_CORNERS => return Err(format!("invalid corner mask 0x{payload:x}")),
            TAG_SEED => {
                let mask = w & !(TAG_SEED << TAG_SHIFT);
                if mask == 0 || mask >> boxes != 0 {
                    return Err(format!("seed box mask 0x{mask:x} for {boxes} boxes"));
                }
                let Some(s) = words.get(p + 1..p + 4) else {
                    return Err(format!("seed of candidate {c} beyond the words"));
                };
                let [t0, y0, t] = [s[0], s[1], s[2]].map(f32::from_bits);
                if !(t0.is_finite() && y0.abs() <= SEED_Y0_LIMIT && t.is_finite() && t > 0.0) {
                    return Err(format!("invalid seed ({t0}, {y0}, {t})"));
                }
                4
            }
            tag => return Err(format!("unknown candidate tag {tag} (word 0x{w:08x})")),
        };
    }
    Ok(())
}

/// Largest `|y0|` of a stored seed (the solver's Newton clamp).
pub const SEED_Y0_LIMIT: f32 = 2.2;

/// True when `id` is a walk id the walk search produces: a first arc below
/// 12 and no bits beyond its later arcs.
#[must_use]
pub fn walk_is_valid(id: u16) -> bool {
    let Some((_, len)) = walk_arcs_of_id(id) else { return false };
    u32::from(id) >> (6 + len - 1) == 0
}

/// Assembles [`CellSets`] cell by cell, storing each distinct set once.
#[derive(Debug)]
pub struct CellSetsBuilder {
    sets: CellSets,
    known: HashMap<Vec<u32>, u32>,
}

impl CellSetsBuilder {
    /// An empty assembler for the main grid `spec`: every cell without a set.
    #[must_use]
    pub fn new(spec: &GridSpec) -> CellSetsBuilder {
        let (nx, ny, nt) = cell_dims(spec);
        CellSetsBuilder {
            sets: CellSets {
                cells_x: nx,
                cells_y: ny,
                cells_t: nt,
                entries: vec![NO_SET; nx as usize * ny as usize * nt as usize],
                words: Vec::new(),
            },
            known: HashMap::new(),
        }
    }

    /// Give cell `(i, j, k)` the set `candidates` (at most [`MAX_SET_LEN`]),
    /// marked incomplete if `incomplete`, whose seeds' box masks refer to the
    /// lattice of `lattice` samples per axis (at most [`MAX_LATTICE`]).
    pub fn put(
        &mut self,
        (i, j, k): (u32, u32, u32),
        candidates: &[Candidate],
        incomplete: bool,
        lattice: u32,
    ) {
        let n = candidates.len().min(MAX_SET_LEN);
        let head = n as u32 | if incomplete { SET_INCOMPLETE } else { 0 };
        let mut w = vec![head | lattice.min(MAX_LATTICE) << SET_LATTICE_SHIFT];
        for c in &candidates[..n] {
            c.push_words(&mut w);
        }
        let at = self.sets.index(i, j, k);
        let words = &mut self.sets.words;
        let offset = *self.known.entry(w).or_insert_with_key(|w| {
            let o = words.len() as u32;
            words.extend_from_slice(w);
            o
        });
        self.sets.entries[at] = offset;
    }

    /// The assembled sets.
    #[must_use]
    pub fn finish(self) -> CellSets {
        self.sets
    }
}

/// The corner mask of the corners (in `seeded::CellCorners` order) whose
/// records satisfy `f`.
#[must_use]
pub fn mask_of(corner: &[NodeRecord; 8], f: impl Fn(&NodeRecord) -> bool) -> u8 {
    corner.iter().enumerate().filter(|(_, r)| f(r)).fold(0u8, |m, (n, _)| m | 1 << n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> (GridSpec, CellSets) {
        let spec = GridSpec::new(2.0, 4, 6).unwrap();
        let mut b = CellSetsBuilder::new(&spec);
        let seed = Candidate::Seed { theta0: 0.5, y0: -1.25, time: 3.0, boxes: 1 << 26 };
        let corners = Candidate::Corners { mask: 0b1010_0101, boxes: 0b1000_0001 };
        b.put((0, 1, 0), &[Candidate::Walk(70), corners], false, 2);
        b.put((1, 1, 0), &[Candidate::Walk(70), corners], false, 2);
        b.put((2, 2, 5), &[seed, Candidate::Walk(5)], false, 3);
        b.put((3, 0, 3), &[], true, 0);
        (spec, b.finish())
    }

    /// Sets round-trip through the body, equal sets are stored once, and
    /// cells without a set read as `None`.
    #[test]
    fn roundtrip_and_sharing() {
        let (spec, s) = sample();
        let back = CellSets::decode(CELLS_SECTION_VERSION, &s.encode(), &spec).unwrap();
        assert_eq!(back, s);
        assert_eq!(s.entries[s.index(0, 1, 0)], s.entries[s.index(1, 1, 0)]);
        let c: Vec<Candidate> = back.set(2, 2, 5).unwrap().candidates().collect();
        assert_eq!(c[0], Candidate::Seed { theta0: 0.5, y0: -1.25, time: 3.0, boxes: 1 << 26 });
        assert_eq!(c[1], Candidate::Walk(5));
        assert_eq!(back.set(2, 2, 5).unwrap().lattice(), 3);
        assert!(back.set(3, 0, 3).unwrap().incomplete());
        assert!(back.set(3, 0, 3).unwrap().is_empty());
        assert!(back.set(0, 0, 0).is_none());
        let n = back.counts();
        assert_eq!((n.with_set, n.incomplete, n.candidates, n.distinct), (4, 1, 6, 3));
        assert_eq!(n.slots, 4 * spec.j_max() as u64 * 6);
    }

    /// Every malformed body is an `InvalidTable` error naming its problem,
    /// never a panic: truncations, wrong grids, versions, lengths, offsets,
    /// tags, reserved bits, walk ids, masks and seeds.
    #[test]
    fn malformed_bodies_are_errors() {
        let (spec, s) = sample();
        let body = s.encode();
        for n in 0..body.len() {
            assert!(CellSets::decode(1, &body[..n], &spec).is_err(), "prefix {n}");
        }
        let err = |b: &[u8]| CellSets::decode(1, b, &spec).unwrap_err().to_string();
        assert!(CellSets::decode(2, &body, &spec).unwrap_err().to_string().contains("version 2"));
        let other = GridSpec::new(2.0, 4, 8).unwrap();
        assert!(CellSets::decode(1, &body, &other).unwrap_err().to_string().contains("match"));
        let mut long = body.clone();
        long.extend_from_slice(&[0; 4]);
        assert!(err(&long).contains("bytes for"));
        let words = BODY_PREFIX_LEN + 4 * s.entries.len();
        let set_at = |b: &mut Vec<u8>, off: usize, v: u32| {
            b[off..off + 4].copy_from_slice(&v.to_le_bytes());
        };
        let cases: [(usize, u32, &str); 12] = [
            (BODY_PREFIX_LEN + 4 * s.index(0, 1, 0), 9999, "beyond"),
            (words, 2 | 1 << 12, "reserved bits"),
            (words, 2 | 4 << SET_LATTICE_SHIFT, "lattice 4"),
            // The corner basin's boxes (word 3, lattice 2: 8 boxes).
            (words + 12, 0, "corner basin box mask"),
            (words + 12, 1 << 8, "corner basin box mask"),
            // The seed set (header at word 4, seed tag at 5, lattice 3).
            (words + 20, TAG_SEED << TAG_SHIFT, "box mask"),
            (words + 20, TAG_SEED << TAG_SHIFT | 1 << 27, "box mask"),
            (words + 4, TAG_WALK << TAG_SHIFT | 12, "walk id"),
            (words + 4, 7 << TAG_SHIFT, "unknown candidate tag"),
            (words + 8, TAG_CORNERS << TAG_SHIFT, "corner mask"),
            (words + 4, 1 << 20, "reserved bits"),
            (12, 1, "reserved word"),
        ];
        for (off, v, what) in cases {
            let mut b = body.clone();
            set_at(&mut b, off, v);
            assert!(err(&b).contains(what), "{what}: {}", err(&b));
        }
        // The seed set is the second distinct set: header at word 4, seed tag at 5.
        let seed_at = words + 4 * 5;
        for (k, v) in [(1, f32::NAN), (2, 3.0), (3, -1.0)] {
            let mut b = body.clone();
            set_at(&mut b, seed_at + 4 * k, v.to_bits());
            assert!(err(&b).contains("invalid seed"), "{}", err(&b));
        }
    }

    /// Walk ids are valid exactly when they decode and have no stray bits.
    #[test]
    fn walk_ids() {
        assert!(walk_is_valid(70) && walk_is_valid(5) && walk_is_valid(485));
        assert!(!walk_is_valid(12) && !walk_is_valid(0xFFFF));
        // Two arcs (length code 0) use one direction bit, bit 6.
        assert!(walk_is_valid(0b100_0000) && !walk_is_valid(0b1000_0000));
    }
}
