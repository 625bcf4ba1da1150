//! The structs the host shares with the WGSL kernels (declared in
//! `shaders/layout.wgsl`; `tests/wgsl.rs` checks sizes and offsets):
//! `#[repr(C)]`, [`bytemuck::Pod`], laid out by WGSL's uniform/storage rules
//! (every struct a multiple of 16 bytes where it sits in a uniform buffer),
//! in the path's scalar type `F` (explicit padding where f64 alignment
//! needs it). Their contents are computed here, on the host, once, so that
//! the GPU and the CPU twins read the very same numbers. A host module: its
//! functions have no WGSL counterpart.

use super::F;
use bytemuck::{Pod, Zeroable};
use omnisynth::internal::model::{Pose, Twist};
use omnisynth::internal::solver::atlas::Atlas;
use omnisynth::internal::solver::tangent;
use omnisynth::internal::table::grid::GridSpec;
use std::f64::consts::FRAC_PI_3;
use std::ops::Range;
use std::sync::OnceLock;

/// Per-dispatch grid parameters (WGSL `GridParams`, a uniform: 64 bytes in
/// f32, 80 in f64).
///
/// A dispatch evaluates the `count` nodes `first .. first + count` of the
/// grid. The node of local index `l` has
/// `r = rem_base + l`, `k = k_base + r / slice_len`, `s = r % slice_len`,
/// `j = s / nx`, `i = s % nx` — all in `u32` (a slice has at most
/// 65 536 · 56 757 < 2³² nodes and a tile at most 2²⁸, see
/// [`super::tile::tile_plan`]). The local index of invocation `gid` is
/// `gid.x + gid.y · row_stride` (2-D dispatches).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GridParams {
    /// Node spacing `h = R / N`.
    pub h: F,
    /// Heading spacing `2π / M`.
    pub dtheta: F,
    /// `R` (informational).
    pub extent: F,
    /// Canonical goals farther than this get no roll/shuffle search.
    pub generic_radius: F,
    /// Nodes along x, `N + 1`.
    pub nx: u32,
    /// Nodes along y, `J + 1`.
    pub ny: u32,
    /// Nodes along the heading, `M`.
    pub nt: u32,
    /// `nx · ny`.
    pub slice_len: u32,
    /// Heading index of the dispatch's first node.
    pub k_base: u32,
    /// The first node's index within its heading slice.
    pub rem_base: u32,
    /// Nodes in this dispatch.
    pub count: u32,
    /// Invocations per row of a 2-D dispatch (`groups_x · workgroup size`).
    pub row_stride: u32,
    /// Low word of the first node's global index (informational).
    pub first_lo: u32,
    /// High word of the first node's global index (informational).
    pub first_hi: u32,
    /// Sweep dispatches: the number of active nodes (invocations that
    /// write); 0 in first-pass tiles.
    pub n_active: u32,
    /// Padding to 64 bytes.
    pub pad1: u32,
}

/// Roll/shuffle searches stop at this canonical distance (as the exact
/// solver's [`omnisynth::internal::solver::limits::GENERIC_RADIUS`]).
pub const GENERIC_RADIUS: F = omnisynth::internal::solver::limits::GENERIC_RADIUS as F;

impl GridParams {
    /// Parameters for the nodes `range` of `spec` (at most `2²⁸` nodes)
    /// dispatched with rows of `row_stride` invocations.
    pub fn for_range(spec: &GridSpec, range: Range<u64>, row_stride: u32) -> GridParams {
        let slice = spec.slice_len();
        assert!(slice <= u32::MAX as u64, "heading slice too large for u32 indexing");
        let count = range.end - range.start;
        assert!(count <= 1 << 28, "tile of {count} nodes is larger than 2^28");
        GridParams {
            h: spec.h() as F,
            dtheta: spec.dtheta() as F,
            extent: spec.extent as F,
            generic_radius: GENERIC_RADIUS,
            nx: spec.nx(),
            ny: spec.ny(),
            nt: spec.nt(),
            slice_len: slice as u32,
            k_base: (range.start / slice) as u32,
            rem_base: (range.start % slice) as u32,
            count: count as u32,
            row_stride,
            first_lo: range.start as u32,
            first_hi: (range.start >> 32) as u32,
            n_active: 0,
            pad1: 0,
        }
    }
}

/// One directed arc of the lobe graph (WGSL `ArcEntry`: 208 bytes in f32,
/// 384 in f64), from [`tangent::arcs`]. Cumulative arrays hold the value at
/// each piece's start and, at index `npieces`, at the arc's end.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ArcEntry {
    /// Per piece: body twist `(ux, uy, ω)` and duration; unused pieces zero.
    pub piece: [[F; 4]; 3],
    /// Heading progress at piece starts (the end is π/3).
    pub cum_w: [F; 4],
    /// Time at piece starts.
    pub cum_t: [F; 4],
    /// Line-frame X at piece starts (start node at X = 0).
    pub cum_x: [F; 4],
    /// Line-frame y at piece starts.
    pub cum_y: [F; 4],
    /// Line-frame heading at piece starts (the start node's is `from · π/3`).
    pub cum_th: [F; 4],
    /// `sin` of `cum_th`.
    pub cum_sin: [F; 4],
    /// `cos` of `cum_th`.
    pub cum_cos: [F; 4],
    /// `(dir, time, delta_x, 0)`: direction ±1, duration and X travelled of the whole arc.
    pub info: [F; 4],
    /// `(from, to, npieces, inner)`.
    pub link: [u32; 4],
    /// Per piece: its wheel controls as a bit mask (bit `i` set: `v_i = +1`).
    pub ctrl: [u32; 4],
}

/// The twelve arcs (WGSL `ArcTable`, a uniform), indexed by
/// `from · 2 + (dir > 0)` as [`tangent::arcs`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ArcTable {
    /// The arcs.
    pub arcs: [ArcEntry; 12],
}

impl ArcTable {
    /// The table computed (in f64, then rounded) from [`tangent::arcs`].
    pub fn global() -> &'static ArcTable {
        static T: OnceLock<ArcTable> = OnceLock::new();
        T.get_or_init(ArcTable::build)
    }

    fn build() -> ArcTable {
        let mut out = ArcTable::zeroed();
        for (n, arc) in tangent::arcs().iter().enumerate() {
            let e = &mut out.arcs[n];
            let np = arc.segs.len();
            assert!(np <= 3);
            let mut w = 0.0;
            let mut t = 0.0;
            let mut pose = Pose::new(0.0, 0.0, arc.from as f64 * FRAC_PI_3);
            for k in 0..=np {
                e.cum_w[k] = w as F;
                e.cum_t[k] = t as F;
                e.cum_x[k] = pose.x as F;
                e.cum_y[k] = pose.y as F;
                e.cum_th[k] = pose.theta as F;
                e.cum_sin[k] = pose.theta.sin() as F;
                e.cum_cos[k] = pose.theta.cos() as F;
                if k < np {
                    let s = &arc.segs[k];
                    let c = s.controls();
                    let tw = Twist::from_controls(&c);
                    e.piece[k] = [tw.ux as F, tw.uy as F, tw.omega as F, s.duration() as F];
                    e.ctrl[k] = (0..3).map(|i| u32::from(c[i] > 0.0) << i).sum();
                    w += tw.omega.abs() * s.duration();
                    t += s.duration();
                    pose = pose.compose(&tw.exp(s.duration()));
                }
            }
            // The last progress is π/3 exactly (up to rounding of the durations).
            e.cum_w[np] = FRAC_PI_3 as F;
            e.info = [arc.dir as F, arc.time() as F, arc.delta_x() as F, 0.0];
            e.link = [arc.from as u32, arc.to() as u32, np as u32, arc.inner as u32];
        }
        out
    }
}

/// An atlas seed as the GPU reads it (WGSL `Seed`, 12 bytes, storage only).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuSeed {
    /// Switching-line angle.
    pub theta0: f32,
    /// Switching-line offset.
    pub y0: f32,
    /// Duration.
    pub t: f32,
}

/// A tangent root with negative dwell, kept as a seed for the generic search
/// or a word candidate (WGSL `TanSeed`, storage only: 36 bytes in f32, 72 in
/// f64; [`super::TAN_SEEDS`] `+` [`super::WORD_SEEDS`] per node, unused ones
/// with `t = BIG`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct TanSeed {
    /// Start line angle (canonical frame).
    pub theta0: F,
    /// Start line offset.
    pub y0: F,
    /// Arc time of the walk.
    pub t: F,
    /// Line-frame heading at the walk's end.
    pub end_theta: F,
    /// Line-frame offset at the walk's end.
    pub end_y: F,
    /// The root's dwell `D < 0` (how far the walk is from feasible).
    pub dwell: F,
    /// Start progress on the first arc.
    pub u0: F,
    /// End progress on the last arc.
    pub w1: F,
    /// The walk id.
    pub walk: u32,
    /// Padding to the f64 layout's 8-byte alignment (none in f32).
    pub pad: [u32; WORD_PAD],
}

/// `u32` padding words after a trailing `u32` in a struct of `F`s: one in f64.
pub const WORD_PAD: usize = std::mem::size_of::<F>() / 4 - 1;

/// A record inside the kernels, in `F` (WGSL `Rec`: 68 bytes in f32, 128 in
/// f64): the tangent stage's, then the refine stage's with its `bound`, the
/// words stage's input; [`super::words::finish_rec`] makes it a table
/// [`omnisynth::internal::table::record::NodeRecord`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Rec {
    /// The time ([`super::BIG`]: no candidate).
    pub time: F,
    /// Switching-line angle (the node's frame).
    pub theta0: F,
    /// Switching-line offset.
    pub y0: F,
    /// The refine stage's best time for the goal itself (not its time
    /// reversal): the words' pruning bound; [`super::BIG`] elsewhere.
    pub bound: F,
    /// The best candidate found so far of each family: near-ties between
    /// families are decided on the host.
    pub fams: Fams,
    /// The record's label (family, reversal, walk id; reserved bits inside
    /// the kernels).
    pub label: u32,
    /// Padding to the f64 layout's 8-byte alignment (none in f32).
    pub pad: [u32; WORD_PAD],
}

impl Rec {
    /// A record of these fields.
    #[must_use]
    pub fn new(time: F, theta0: F, y0: F, bound: F, label: u32) -> Rec {
        let fams = Fams::none();
        Rec { time, theta0, y0, bound, fams, label, pad: Default::default() }
    }
}

/// The best candidate of each family, roll, shuffle, tangent (WGSL `Fams`:
/// 48 bytes in f32, 88 in f64): time ([`super::BIG`] when none), line and
/// label, in the node's frame.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Fams {
    /// Times.
    pub t: [F; 3],
    /// Switching-line angles.
    pub th: [F; 3],
    /// Switching-line offsets.
    pub y: [F; 3],
    /// Labels.
    pub label: [u32; 3],
    /// Padding to the f64 layout's 8-byte alignment (none in f32).
    pub pad: [u32; WORD_PAD],
}

impl Fams {
    /// No candidate of any family.
    #[must_use]
    pub fn none() -> Fams {
        Fams {
            t: [super::BIG; 3],
            th: [0.0; 3],
            y: [0.0; 3],
            label: [0; 3],
            pad: Default::default(),
        }
    }
}

/// The atlas flattened for upload: sorted bin keys as `(lo, hi)` words, bin
/// starts (with a final end), seeds. Each array has at least one element
/// (WGSL storage bindings cannot be empty); `bins` is the real bin count.
pub struct AtlasTables {
    /// Sorted keys, `[lo, hi]`.
    pub keys: Vec<[u32; 2]>,
    /// `seeds[starts[b]..starts[b + 1]]` are bin `b`'s.
    pub starts: Vec<u32>,
    /// The seeds.
    pub seeds: Vec<GpuSeed>,
    /// Number of bins.
    pub bins: u32,
}

impl AtlasTables {
    /// The process-wide atlas ([`Atlas::global`]) flattened.
    pub fn global() -> &'static AtlasTables {
        static T: OnceLock<AtlasTables> = OnceLock::new();
        T.get_or_init(|| AtlasTables::from_atlas(Atlas::global()))
    }

    /// Flatten an atlas.
    pub fn from_atlas(a: &Atlas) -> AtlasTables {
        let (keys, starts, seeds) = a.raw();
        let mut k: Vec<[u32; 2]> = keys.iter().map(|&x| [x as u32, (x >> 32) as u32]).collect();
        let bins = k.len() as u32;
        let mut s = starts.to_vec();
        let mut sd: Vec<GpuSeed> =
            seeds.iter().map(|x| GpuSeed { theta0: x.theta0, y0: x.y0, t: x.t }).collect();
        if k.is_empty() {
            k.push([u32::MAX, u32::MAX]);
        }
        if s.is_empty() {
            s.push(0);
        }
        if sd.is_empty() {
            sd.push(GpuSeed::zeroed());
        }
        AtlasTables { keys: k, starts: s, seeds: sd, bins }
    }

    /// A borrowed view, as the twins take it.
    pub fn view(&self) -> AtlasView<'_> {
        AtlasView {
            keys: &self.keys[..self.bins as usize],
            starts: &self.starts,
            seeds: &self.seeds,
        }
    }
}

/// Borrowed atlas arrays (the twin of the three storage bindings).
#[derive(Clone, Copy)]
pub struct AtlasView<'a> {
    /// Sorted keys, `[lo, hi]` (exactly the bins, no padding).
    pub keys: &'a [[u32; 2]],
    /// Bin starts with a final end.
    pub starts: &'a [u32],
    /// Seeds.
    pub seeds: &'a [GpuSeed],
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    /// The size of `F`.
    const W: usize = size_of::<F>();

    #[test]
    fn grid_params_layout() {
        assert_eq!(size_of::<GridParams>(), 4 * W + 48);
        assert_eq!(offset_of!(GridParams, h), 0);
        assert_eq!(offset_of!(GridParams, dtheta), W);
        assert_eq!(offset_of!(GridParams, extent), 2 * W);
        assert_eq!(offset_of!(GridParams, generic_radius), 3 * W);
        assert_eq!(offset_of!(GridParams, nx), 4 * W);
        assert_eq!(offset_of!(GridParams, count), 4 * W + 24);
        assert_eq!(offset_of!(GridParams, n_active), 4 * W + 40);
        assert_eq!(offset_of!(GridParams, pad1), 4 * W + 44);
    }

    #[test]
    fn arc_table_layout() {
        let v = 4 * W;
        assert_eq!(size_of::<ArcEntry>(), 11 * v + 32);
        assert_eq!(offset_of!(ArcEntry, piece), 0);
        assert_eq!(offset_of!(ArcEntry, cum_w), 3 * v);
        assert_eq!(offset_of!(ArcEntry, cum_cos), 9 * v);
        assert_eq!(offset_of!(ArcEntry, info), 10 * v);
        assert_eq!(offset_of!(ArcEntry, link), 11 * v);
        assert_eq!(offset_of!(ArcEntry, ctrl), 11 * v + 16);
        assert_eq!(size_of::<ArcEntry>() % (4 * W), 0, "a uniform array's stride");
        assert_eq!(size_of::<ArcTable>(), 12 * size_of::<ArcEntry>());
        assert_eq!(size_of::<GpuSeed>(), 12);
        assert_eq!(size_of::<TanSeed>(), (9 * W).next_multiple_of(W));
        assert_eq!(offset_of!(TanSeed, walk), 8 * W);
        assert_eq!(size_of::<Fams>(), (9 * W + 12).next_multiple_of(W));
        assert_eq!(size_of::<Rec>(), (4 * W + size_of::<Fams>() + 4).next_multiple_of(W));
        assert_eq!(offset_of!(Rec, fams), 4 * W);
    }

    #[test]
    fn arc_table_matches_tangent_arcs() {
        let t = ArcTable::global();
        for (n, arc) in tangent::arcs().iter().enumerate() {
            let e = &t.arcs[n];
            let np = e.link[2] as usize;
            assert_eq!(np, arc.segs.len());
            assert_eq!(e.link[1] as usize, arc.to());
            assert!((e.info[1] as f64 - arc.time()).abs() < 1e-6);
            assert!((e.cum_x[np] as f64 - arc.delta_x()).abs() < 1e-5);
            assert!(e.cum_y[np].abs() < 1e-6);
            for k in 0..=np {
                let p = arc.pose_at(e.cum_w[k] as f64);
                assert!((p.x - e.cum_x[k] as f64).abs() < 1e-5, "arc {n} piece {k}");
                assert!((p.y - e.cum_y[k] as f64).abs() < 1e-5);
                assert!((arc.time_at(e.cum_w[k] as f64) - e.cum_t[k] as f64).abs() < 1e-5);
            }
            for (k, s) in arc.segs.iter().enumerate() {
                let c = s.controls();
                for i in 0..3 {
                    assert_eq!(e.ctrl[k] >> i & 1 == 1, c[i] > 0.0, "arc {n} piece {k}");
                }
            }
        }
    }
}
