//! The extremal atlas (docs/MATH.md §7): generic extremals integrated once on a grid
//! of switching lines `(θ0, y0)`, their endpoints sampled along `T` and indexed
//! by where they land in the canonical goal wedge. A query looks up its goal's
//! bin and gets candidate `(θ0, y0, T)` seeds, one per basin, for the damped
//! Newton refinement of [`crate::solver::newton`].
//!
//! The sweep covers one fundamental domain of the start parameters,
//! `θ0 ∈ [0, π/3]`, `y0 ∈ [−2, 2]`: the D3 images of these extremals fold onto
//! the same canonical goals. Three families of starts are swept:
//! - a uniform grid,
//! - starts just off the switching curves `y0 = 2 sin(θ0 + a_i) + δ` (the
//!   first-switch degeneracy makes Newton stall on open sets there),
//! - a log-polar fan around the double-switch point `(π/6, 1)` where `λ0 = 3`,
//!   which short multi-switch extremals need (tiny goals).
//!
//! Bins are cubes of side 0.2 in `(x, y, θ)` beyond unit size and halve with
//! each halving of the goal's size below it, so tiny goals get fine bins.

use crate::model::{Pose, Twist, WHEEL_ANGLES};
use crate::solver::extremal::{integrate, Piece, MAX_PIECES};
use crate::solver::limits::REFERENCE_SIZE;
use crate::symmetry::Sym;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_3, FRAC_PI_6};
use std::sync::OnceLock;

/// Longest extremal swept (docs/MATH.md §4: rolls and shuffles are searched out to |p| = 12).
pub const T_MAX: f64 = 12.5;
/// Bin side at unit scale and beyond (the f32 twin's `BIN` must agree).
pub const BIN: f64 = 0.2;
/// Deepest bin level: bins halve with each halving of the goal's size below
/// 1, down to `BIN / 2^MAX_LEVEL` (the twin's `bin_level` clamps the same).
pub const MAX_LEVEL: i64 = 30;
/// Bound of a key field `⌊v / side⌋` (clamped to ±this), and the offset that
/// makes it a 16-bit field (the twin's `key_field` uses both).
pub const KEY_FIELD_CLAMP: i64 = 30_000;
/// Offset of a key field (see [`KEY_FIELD_CLAMP`]).
pub const KEY_FIELD_OFFSET: i64 = 32_768;
/// First sample time along an extremal (geometric up to [`SAMPLE_SWITCH`]).
const SAMPLE_T0: f64 = 0.002;
/// Ratio of consecutive geometric sample times.
const SAMPLE_RATIO: f64 = 1.1;
/// From this time on, samples are uniform.
const SAMPLE_SWITCH: f64 = 0.4;
/// Step of the uniform samples.
const SAMPLE_STEP: f64 = 0.04;
/// Uniform start grid: headings θ0 over [0, π/3] …
const GRID_THETA: usize = 72;
/// … times offsets y0 over [−2, 2] (denser near ±2).
const GRID_Y: usize = 181;
/// Offsets of the starts just off each switching curve.
const CURVE_OFFSETS: [f64; 6] = [-0.03, -0.01, -0.003, 0.003, 0.01, 0.03];
/// Radii of the log-polar fan around the double-switch point: from this …
const FAN_R0: f64 = 1e-4;
/// … up to this, …
const FAN_R1: f64 = 0.6;
/// … in this ratio, …
const FAN_RATIO: f64 = 1.5;
/// … with this many directions per radius.
const FAN_DIRECTIONS: usize = 48;
/// Seeds kept per bin.
const PER_BIN: usize = 10;
/// Seeds of a scaled goal this close to a double-switch point (in `(θ0, y0)`)
/// are scaled down with the goal.
pub const DOUBLE_POINT_RADIUS: f64 = 0.1;

/// A candidate start for the Newton refinement: switching line and duration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Seed {
    /// Start heading relative to the switching line.
    pub theta0: f32,
    /// Start offset from the switching line.
    pub y0: f32,
    /// Duration at which the extremal passed through the bin.
    pub t: f32,
}

/// The atlas: sorted bin keys, and the seeds of bin `i` in `seeds[start[i]..start[i+1]]`.
#[derive(Debug, PartialEq)]
pub struct Atlas {
    keys: Vec<u64>,
    start: Vec<u32>,
    seeds: Vec<Seed>,
}

/// The bin key of a canonical goal.
#[must_use]
pub fn bin_key(c: &Pose) -> u64 {
    let r = c.x.hypot(c.y).max(c.theta.abs());
    let level = if r >= 1.0 { 0 } else { ((-r.log2()).floor() as i64 + 1).clamp(1, MAX_LEVEL) };
    let s = BIN / (1u64 << level) as f64;
    let q = |v: f64| -> u64 {
        (((v / s).floor() as i64).clamp(-KEY_FIELD_CLAMP, KEY_FIELD_CLAMP) + KEY_FIELD_OFFSET)
            as u64
    };
    ((level as u64) << 48) | (q(c.x) << 32) | (q(c.y) << 16) | q(c.theta)
}

/// The six face neighbours' keys of a canonical goal's bin (same level).
#[must_use]
pub fn neighbour_keys(c: &Pose) -> [u64; 6] {
    let k = bin_key(c);
    let mut out = [0u64; 6];
    for (n, (shift, d)) in
        [(32u32, 1i64), (32, -1), (16, 1), (16, -1), (0, 1), (0, -1)].iter().enumerate()
    {
        let field = ((k >> shift) & 0xFFFF) as i64 + d;
        out[n] = (k & !(0xFFFFu64 << shift)) | (((field as u64) & 0xFFFF) << shift);
    }
    out
}

/// A coarse cluster of the seed parameters, so a bin keeps one seed per basin.
fn cluster(theta0: f64, y0: f64, pieces: usize) -> u32 {
    let a =
        (theta0.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU * CLUSTER_THETA) as u32;
    let b = ((y0 + 2.5) / 5.0 * CLUSTER_Y).clamp(0.0, CLUSTER_Y - 1.0) as u32;
    (a * CLUSTER_Y as u32 + b) * 32 + pieces.min(31) as u32
}

/// Cells of the seed clusters in θ0 (over a full turn) …
const CLUSTER_THETA: f64 = 36.0;
/// … and in y0 (over [−2.5, 2.5]); one seed per cluster and piece count.
const CLUSTER_Y: f64 = 20.0;

/// Sample times along an extremal: geometric from 0.002 (tiny goals), then uniform.
fn sample_times() -> &'static [f64] {
    static TIMES: OnceLock<Vec<f64>> = OnceLock::new();
    TIMES.get_or_init(|| {
        let mut v = Vec::new();
        let mut t = SAMPLE_T0;
        while t < SAMPLE_SWITCH {
            v.push(t);
            t *= SAMPLE_RATIO;
        }
        let mut t = SAMPLE_SWITCH;
        while t <= T_MAX {
            v.push(t);
            t += SAMPLE_STEP;
        }
        v
    })
}

/// The starts swept by the atlas.
fn starts() -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let (nt, ny) = (GRID_THETA, GRID_Y);
    for i in 0..=nt {
        let th = FRAC_PI_3 * i as f64 / nt as f64;
        // Denser near |y0| = 2, where rolls have short arcs (λ0 → 6) and
        // the endpoint map is steep: y0 = 2 sin(π/2 · s), s uniform.
        for j in 0..ny {
            let s = -1.0 + 2.0 * j as f64 / (ny - 1) as f64;
            out.push((th, 2.0 * (std::f64::consts::FRAC_PI_2 * s).sin()));
        }
        for a in WHEEL_ANGLES {
            let yc = 2.0 * (th + a).sin();
            for d in CURVE_OFFSETS {
                out.push((th, yc + d));
            }
        }
    }
    let (c_th, c_y) = (FRAC_PI_3 / 2.0, 1.0);
    let mut r = FAN_R0;
    while r < FAN_R1 {
        for k in 0..FAN_DIRECTIONS {
            let a = std::f64::consts::TAU * (k as f64 + 0.5) / FAN_DIRECTIONS as f64;
            out.push((c_th + r * a.cos(), c_y + r * a.sin()));
        }
        r *= FAN_RATIO;
    }
    out
}

struct Entry {
    key: u64,
    cluster: u32,
    seed: Seed,
}

fn sweep_one(theta0: f64, y0: f64, out: &mut Vec<Entry>) {
    let mut buf = [Piece { controls: [0.0; 3], duration: 0.0 }; MAX_PIECES];
    let n = integrate(theta0, y0, T_MAX, &mut buf);
    let mut k = 0;
    let mut t0 = 0.0; // start time of piece k
    let mut prefix = Pose::IDENTITY;
    let mut last_key = u64::MAX;
    for &t in sample_times() {
        while k < n && t > t0 + buf[k].duration {
            prefix = prefix.compose(&Twist::from_controls(&buf[k].controls).exp(buf[k].duration));
            t0 += buf[k].duration;
            k += 1;
        }
        if k >= n {
            break;
        }
        let g = prefix.compose(&Twist::from_controls(&buf[k].controls).exp(t - t0)).wrapped();
        if g.x == 0.0 && g.y == 0.0 {
            continue;
        }
        let (sym, c) = Sym::canonicalize(&g);
        let key = bin_key(&c);
        if key == last_key {
            continue;
        }
        last_key = key;
        let (th, y) = sym.apply_line(theta0, y0);
        out.push(Entry {
            key,
            cluster: cluster(th, y, k + 1),
            seed: Seed { theta0: th as f32, y0: y as f32, t: t as f32 },
        });
    }
}

/// The atlas computed by [`Atlas::build`] and stored by [`Atlas::to_bytes`]
/// in `tables/atlas.bin` (regenerate with `cargo run --release -p omnisynth-tools --bin
/// gen_atlas`; `tests/atlas.rs` checks that it is current). Decoding it takes
/// a few milliseconds, building it most of a second.
static EMBEDDED: &[u8] = include_bytes!("../../tables/atlas.bin");

/// First bytes of the stored atlas (format version 1).
const MAGIC: &[u8; 8] = b"OMNIATL1";

impl Atlas {
    /// The process-wide atlas: the embedded one ([`Atlas::embedded`]), or, if
    /// that cannot be read, one built on first use.
    pub fn global() -> &'static Atlas {
        static ATLAS: OnceLock<Atlas> = OnceLock::new();
        ATLAS.get_or_init(|| Atlas::embedded().unwrap_or_else(Atlas::build))
    }

    /// The atlas stored in the library (`tables/atlas.bin`), decoded; `None`
    /// if the stored bytes are not a valid atlas.
    #[must_use]
    pub fn embedded() -> Option<Atlas> {
        Atlas::from_bytes(EMBEDDED)
    }

    /// The compact stored form: the magic `OMNIATL1`, the bin and seed counts (u32 LE),
    /// the sorted bin keys as LEB128 varints of their differences, one byte
    /// per bin with its number of seeds (at most 10), then the seeds
    /// as `(θ0, y0, t)` f32 LE.
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(16 + self.keys.len() * 3 + self.seeds.len() * 12);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&(self.keys.len() as u32).to_le_bytes());
        out.extend_from_slice(&(self.seeds.len() as u32).to_le_bytes());
        let mut prev = 0u64;
        for &k in &self.keys {
            let mut d = k - prev;
            prev = k;
            loop {
                let byte = (d & 0x7f) as u8;
                d >>= 7;
                if d == 0 {
                    out.push(byte);
                    break;
                }
                out.push(byte | 0x80);
            }
        }
        for w in self.start.windows(2) {
            out.push((w[1] - w[0]) as u8);
        }
        for s in &self.seeds {
            for v in [s.theta0, s.y0, s.t] {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        out
    }

    /// Decode [`Atlas::to_bytes`]; `None` on any inconsistency.
    #[must_use]
    pub fn from_bytes(b: &[u8]) -> Option<Atlas> {
        let rest = b.strip_prefix(MAGIC.as_slice())?;
        let u32_at = |b: &[u8], i: usize| -> Option<usize> {
            Some(u32::from_le_bytes(b.get(i..i + 4)?.try_into().ok()?) as usize)
        };
        let (nb, ns) = (u32_at(rest, 0)?, u32_at(rest, 4)?);
        let mut pos = 8;
        let mut keys = Vec::with_capacity(nb);
        let mut prev = 0u64;
        for _ in 0..nb {
            let (mut d, mut shift) = (0u64, 0u32);
            loop {
                let byte = *rest.get(pos)?;
                pos += 1;
                if shift > 63 {
                    return None;
                }
                d |= u64::from(byte & 0x7f) << shift;
                shift += 7;
                if byte & 0x80 == 0 {
                    break;
                }
            }
            let k = prev.checked_add(d)?;
            if !keys.is_empty() && k <= prev {
                return None;
            }
            keys.push(k);
            prev = k;
        }
        let counts = rest.get(pos..pos + nb)?;
        pos += nb;
        let mut start = Vec::with_capacity(nb + 1);
        let mut total = 0u32;
        start.push(0);
        for &c in counts {
            total += u32::from(c);
            start.push(total);
        }
        let body = rest.get(pos..)?;
        if total as usize != ns || body.len() != ns * 12 {
            return None;
        }
        let f = |i: usize| f32::from_le_bytes([body[i], body[i + 1], body[i + 2], body[i + 3]]);
        let seeds = (0..ns)
            .map(|k| Seed { theta0: f(12 * k), y0: f(12 * k + 4), t: f(12 * k + 8) })
            .collect();
        Some(Atlas { keys, start, seeds })
    }

    /// Sweep the extremals and index their endpoints.
    #[must_use]
    pub fn build() -> Atlas {
        let starts = starts();
        let mut entries: Vec<Entry> = starts
            .par_chunks(64)
            .flat_map_iter(|chunk| {
                let mut v = Vec::new();
                for &(th, y) in chunk {
                    sweep_one(th, y, &mut v);
                }
                v
            })
            .collect();
        entries.par_sort_unstable_by(|a, b| {
            a.key.cmp(&b.key).then(a.cluster.cmp(&b.cluster)).then(a.seed.t.total_cmp(&b.seed.t))
        });
        let mut keys = Vec::new();
        let mut start = Vec::new();
        let mut seeds = Vec::new();
        let mut i = 0;
        let mut bin: Vec<Seed> = Vec::new();
        while i < entries.len() {
            let key = entries[i].key;
            bin.clear();
            let mut last_cluster = u32::MAX;
            while i < entries.len() && entries[i].key == key {
                if entries[i].cluster != last_cluster {
                    bin.push(entries[i].seed);
                    last_cluster = entries[i].cluster;
                }
                i += 1;
            }
            bin.sort_by(|a, b| a.t.total_cmp(&b.t));
            bin.truncate(PER_BIN);
            keys.push(key);
            start.push(seeds.len() as u32);
            seeds.extend_from_slice(&bin);
        }
        start.push(seeds.len() as u32);
        Atlas { keys, start, seeds }
    }

    /// Seeds of the bin with this key.
    #[must_use]
    pub fn bin(&self, key: u64) -> &[Seed] {
        match self.keys.binary_search(&key) {
            Ok(i) => &self.seeds[self.start[i] as usize..self.start[i + 1] as usize],
            Err(_) => &[],
        }
    }

    /// Seeds for a canonical goal: its bin, then its face neighbours'.
    pub fn seeds_for(&self, c: &Pose, out: &mut Vec<Seed>) {
        out.extend_from_slice(self.bin(bin_key(c)));
        for k in neighbour_keys(c) {
            out.extend_from_slice(self.bin(k));
        }
    }

    /// Seeds for a canonical goal as `(θ0, y0, T)`, for goals of any size:
    /// [`Atlas::seeds_for`], and for goals smaller than [`REFERENCE_SIZE`] also
    /// the seeds of the same goal scaled up to that size, scaled back down.
    ///
    /// Short extremals with two or more switches start next to a double-switch
    /// point `D_k = (π/6 + kπ/3, (−1)^k)` (docs/MATH.md §4), and near it the map
    /// from `(D_k + ρ·d, T)` to the goal is homogeneous to first order: the
    /// goal of size `s` is reached from `(D_k + (s/S)·δ, (s/S)·T)` when the
    /// goal scaled to size `S` is reached from `(D_k + δ, T)`. Seeds of the
    /// scaled goal within [`DOUBLE_POINT_RADIUS`] of a double point are mapped
    /// so; the atlas itself needs no bins below the reference size.
    pub fn seeds_scaled(&self, c: &Pose, out: &mut Vec<(f64, f64, f64)>) {
        let mut tmp = Vec::new();
        self.seeds_for(c, &mut tmp);
        out.extend(tmp.iter().map(|s| (s.theta0 as f64, s.y0 as f64, s.t as f64)));
        let size = crate::model::goal_size(c);
        if !(size < REFERENCE_SIZE) || size == 0.0 {
            return;
        }
        let k = REFERENCE_SIZE / size;
        tmp.clear();
        self.seeds_for(&Pose::new(c.x * k, c.y * k, c.theta * k), &mut tmp);
        for s in &tmp {
            let (th, y) = (s.theta0 as f64, s.y0 as f64);
            let m = ((th - FRAC_PI_6) / FRAC_PI_3).round();
            let (td, yd) =
                (FRAC_PI_6 + m * FRAC_PI_3, if (m as i64) % 2 == 0 { 1.0 } else { -1.0 });
            let (dt, dy) = (th - td, y - yd);
            if dt.hypot(dy) <= DOUBLE_POINT_RADIUS {
                out.push((td + dt / k, yd + dy / k, s.t as f64 / k));
            }
        }
    }

    /// The raw arrays (sorted bin keys, bin starts with a final end, seeds),
    /// e.g. for uploading to a GPU.
    #[must_use]
    pub fn raw(&self) -> (&[u64], &[u32], &[Seed]) {
        (&self.keys, &self.start, &self.seeds)
    }

    /// Number of bins and of seeds.
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.keys.len(), self.seeds.len())
    }
}
