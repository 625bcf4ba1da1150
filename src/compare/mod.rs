//! Which wheel layout is fastest for a given distribution of tasks (the
//! question Balkcom, Kavathekar & Mason end their paper with), answered with
//! the exact solver: [`compare`] times every start/goal pair on every
//! layout ([`solve_with`]) and reports the distribution
//! of optimal times and how often each layout is fastest; [`design`] searches
//! a family of layouts for the one that minimises a statistic of it.
//!
//! Layouts are compared under a stated normalisation ([`Scale`], docs/compare.md):
//! by default the same wheel rim-speed bound and the same *footprint
//! radius* ([`footprint_radius`]), the geometry of each layout scaled to
//! it. Scaling a layout's wheel positions by `s` (rows `(m_x, m_y, s·m_ω)`)
//! scales its optimal times exactly: `T_s(p, θ) = s·T(p/s, θ)` (the
//! trajectory slowed by `s` keeps every rim speed); so the solver is called
//! on the layout as given, at the goal `p/s`, and its time multiplied by `s`.
//!
//! ```
//! use omnisynth::compare::{compare, Disc, Entry, Scale};
//! use omnisynth::Layout;
//! # fn main() -> Result<(), omnisynth::Error> {
//! let scale = Scale::default();
//! let entries = [Entry::new("kiwi", Layout::kiwi(), scale)?, Entry::new("xdrive", Layout::xdrive(), scale)?];
//! let pairs = Disc { samples: 20, ..Disc::default() }.sample()?;
//! let c = compare(&entries, &pairs, &|_| {})?;
//! assert_eq!(c.times[0].len(), 20);
//! assert!((c.wins.iter().sum::<f64>() - 1.0).abs() < 1e-12);
//! # Ok(())
//! # }
//! ```

mod design;

pub use design::{
    design, Design, DesignOptions, Family, Objective, Step, OMNI_EVALS, OMNI_SAMPLES, RECT_SAMPLES,
};

use crate::error::{fmt_num, Error, Result};
use crate::layout::{Layout, LayoutSpec};
use crate::model::Pose;
#[cfg(test)]
use crate::solver::layouts::solve_relative_with;
use crate::solver::layouts::solve_with;
use crate::table::Table;
use rayon::prelude::*;
use std::f64::consts::{PI, TAU};
use std::sync::Arc;

/// A trajectory of a layout other than the kiwi counts as certified when
/// its costate's largest violation of the support condition is below this
/// (docs/MATH.md §11.2; the kiwi's solver is exact on its own terms).
pub const CERTIFIED_GAP: f64 = 1e-6;

/// Two layouts tie on a pair when their times are within this relative
/// difference; a tie shares the win equally.
pub const TIE_REL: f64 = 1e-9;

/// The largest number of pairs a sampler draws.
pub const MAX_SAMPLES: usize = 10_000_000;

/// How layouts are put on an equal footing (docs/compare.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// The same wheel rim-speed bound (the rows' own, 1 in model units) and
    /// the same footprint radius `radius` ([`footprint_radius`]): each
    /// layout's geometry scaled by `radius / footprint_radius(layout)`.
    Footprint {
        /// The common footprint radius (model units).
        radius: f64,
    },
    /// [`Scale::Footprint`], then each layout's rim-speed bound chosen so
    /// that its top translation speed (the fastest pure translation,
    /// `max |u|` over `P ∩ {ω = 0}`) is 1.
    TopSpeed {
        /// The common footprint radius (model units).
        radius: f64,
    },
    /// The layouts exactly as given (their rows in model units).
    AsGiven,
}

impl Default for Scale {
    /// The same rim-speed bound and footprint radius 1.
    fn default() -> Scale {
        Scale::Footprint { radius: 1.0 }
    }
}

impl std::fmt::Display for Scale {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Scale::Footprint { radius } => write!(
                f,
                "the same rim-speed bound and footprint radius {} (each layout's geometry scaled to it)",
                fmt_num(*radius)
            ),
            Scale::TopSpeed { radius } => write!(
                f,
                "footprint radius {} and the same top translation speed 1 (rim-speed bounds scaled to it)",
                fmt_num(*radius)
            ),
            Scale::AsGiven => f.write_str("the layouts as given (their rows in model units)"),
        }
    }
}

/// The footprint radius of a layout: the largest distance of a wheel from
/// the base's centre. Omniwheel layouts (the kiwi, the X drive, `omni`) have
/// their wheels at distance 1; mecanum `(a, b)` at `√(a² + b²)`. Rows given
/// directly do not record wheel positions: their radius is the largest lever
/// arm `|m_ω| / |(m_x, m_y)|` (the distance of a wheel's line of drive from
/// the centre, which is the wheel's distance for tangential omniwheels), 1
/// when no row has a linear part.
#[must_use]
pub fn footprint_radius(layout: &Layout) -> f64 {
    match layout.spec() {
        LayoutSpec::Kiwi | LayoutSpec::XDrive | LayoutSpec::Omni { .. } => 1.0,
        LayoutSpec::Mecanum { a, b } => a.hypot(*b),
        LayoutSpec::Rows { rows } => {
            let arm = rows
                .iter()
                .filter(|r| r[0].hypot(r[1]) > 0.0)
                .map(|r| r[2].abs() / r[0].hypot(r[1]))
                .fold(0.0, f64::max);
            if arm > 0.0 {
                arm
            } else {
                1.0
            }
        }
    }
}

/// The fastest pure translation of a layout: `max |u|` over the vertices of
/// `P ∩ {ω = 0}` ([`Layout::translations`]).
#[must_use]
pub fn top_speed(layout: &Layout) -> f64 {
    layout.translations().iter().map(|t| t.u[0].hypot(t.u[1])).fold(0.0, f64::max)
}

/// A layout to compare, normalised by its [`Scale`], and optionally a table
/// to answer from instead of the solver.
#[derive(Clone, Debug)]
pub struct Entry {
    /// How the layout is named in reports.
    pub name: String,
    /// The layout, as given.
    pub layout: Layout,
    /// The layout the solver is called on: the given one with its geometry
    /// scaled by `s` where that is a layout of the same kind (mecanum
    /// `(s·a, s·b)`, rows `(m_x, m_y, s·m_ω)`), the given one otherwise
    /// (then `length` is `s`).
    pub solved: Layout,
    /// Goal positions are divided by this before solving `solved`: 1, or
    /// `s` for omniwheel layouts scaled away from their radius 1 (the exact
    /// law `T_s(p, θ) = s·T(p/s, θ)`).
    pub length: f64,
    /// Solver times are multiplied by this: `length` times the rim-speed
    /// factor of [`Scale::TopSpeed`] (1 under [`Scale::Footprint`] with
    /// radius 1 and under [`Scale::AsGiven`]).
    pub time: f64,
    /// The geometry's scale `s` (footprint radius over the layout's own).
    pub scale: f64,
    /// The rim-speed factor of [`Scale::TopSpeed`] (1 otherwise).
    pub speed: f64,
    /// Answer from this table's interpolated cost instead of the solver
    /// (an estimate, not the optimum; [`Entry::with_table`]).
    pub table: Option<Arc<Table>>,
}

/// `layout` with its wheel positions scaled by `s` (its rows' ω column
/// times `s`), as a layout of the same kind: `None` for the omniwheel
/// kinds (kiwi, X drive, `omni`), whose wheels sit at distance 1 by
/// definition.
fn scaled_geometry(layout: &Layout, s: f64) -> Result<Option<Layout>> {
    if s == 1.0 {
        return Ok(Some(layout.clone()));
    }
    match layout.spec() {
        LayoutSpec::Mecanum { a, b } => Layout::mecanum(a * s, b * s).map(Some),
        LayoutSpec::Rows { rows } => {
            let r: Vec<[f64; 3]> = rows.iter().map(|r| [r[0], r[1], s * r[2]]).collect();
            Layout::rows(&r).map(Some)
        }
        LayoutSpec::Kiwi | LayoutSpec::XDrive | LayoutSpec::Omni { .. } => Ok(None),
    }
}

impl Entry {
    /// `layout` under `scale`, named `name`; an error for a scale that is
    /// not finite and positive.
    pub fn new(name: impl Into<String>, layout: Layout, scale: Scale) -> Result<Entry> {
        let radius = match scale {
            Scale::Footprint { radius } | Scale::TopSpeed { radius } => Some(radius),
            Scale::AsGiven => None,
        };
        if let Some(r) = radius {
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::invalid(
                    "footprint radius",
                    format!("the footprint radius must be finite and > 0 (got {})", fmt_num(r)),
                ));
            }
        }
        let s = radius.map_or(1.0, |r| r / footprint_radius(&layout));
        // The top speed is the cross-section's: the geometry's scale leaves it.
        let speed = if matches!(scale, Scale::TopSpeed { .. }) { top_speed(&layout) } else { 1.0 };
        let (solved, length) = match scaled_geometry(&layout, s)? {
            Some(l) => (l, 1.0),
            None => (layout.clone(), s),
        };
        Ok(Entry {
            name: name.into(),
            layout,
            solved,
            length,
            time: length * speed,
            scale: s,
            speed,
            table: None,
        })
    }

    /// Answer from `table` (checked to be of the layout as given) instead
    /// of the solver: its interpolated cost inside its extent, the solver's
    /// time outside (docs/MATH.md §8), at the goal scaled by `1/s` and
    /// times `s` (the same scaling law). Not exact.
    pub fn with_table(mut self, table: Arc<Table>) -> Result<Entry> {
        table.check_layout(&self.layout)?;
        self.table = Some(table);
        Ok(self)
    }

    /// The optimal time from `start` to `goal` under the entry's scale, and
    /// whether the answer is certified (the kiwi's solver; for other layouts
    /// a costate gap below [`CERTIFIED_GAP`]; a table's estimate never is).
    /// With `length` 1 the time is `time ·`
    /// [`solve_with`]`(solved, start, goal)`, exactly.
    pub fn time(&self, start: &Pose, goal: &Pose) -> Result<(f64, bool)> {
        if let Some(t) = &self.table {
            start.check()?;
            goal.check()?;
            let g = start.relative(goal);
            let q = Pose::new(g.x / self.scale, g.y / self.scale, g.theta);
            return Ok((self.scale * self.speed * t.cost(&Pose::IDENTITY, &q)?, false));
        }
        let (start, goal) = if self.length == 1.0 {
            (*start, *goal)
        } else {
            start.check()?;
            goal.check()?;
            let g = start.relative(goal);
            (Pose::IDENTITY, Pose::new(g.x / self.length, g.y / self.length, g.theta))
        };
        let t = solve_with(&self.solved, &start, &goal)?;
        let certified = self.solved.is_kiwi() || self.solved.certificate(&t).gap < CERTIFIED_GAP;
        Ok((self.time * t.time(), certified))
    }
}

/// Goal headings of a [`Disc`] sampler.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Headings {
    /// Uniform on `[−π, π)`.
    Uniform,
    /// This heading (radians).
    Fixed(f64),
}

/// The sampler of start/goal pairs: the start at the origin facing `θ = 0`,
/// goal positions uniform (by area) in the disc `|p| ≤ radius`, headings
/// uniform or fixed. Seeded SplitMix64: for each pair `u1, u2` (and `u3`
/// for uniform headings) uniform in `[0, 1)`, `|p| = radius·√u1`, polar
/// angle `2π·u2`, heading `π·(2·u3 − 1)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    /// The disc's radius (model units).
    pub radius: f64,
    /// The goal headings.
    pub headings: Headings,
    /// How many pairs.
    pub samples: usize,
    /// The generator's seed.
    pub seed: u64,
}

impl Default for Disc {
    /// Radius 3, uniform headings, 1000 pairs, seed 1 (the default distribution).
    fn default() -> Disc {
        Disc { radius: 3.0, headings: Headings::Uniform, samples: 1000, seed: 1 }
    }
}

impl std::fmt::Display for Disc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let h = match self.headings {
            Headings::Uniform => "headings uniform".to_string(),
            Headings::Fixed(t) => format!("heading {}", fmt_num(t)),
        };
        write!(
            f,
            "{} goals uniform in the disc of radius {} from the origin, {h}, seed {}",
            self.samples,
            fmt_num(self.radius),
            self.seed
        )
    }
}

/// SplitMix64 (the sampler's generator).
struct SplitMix(u64);

impl SplitMix {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

impl Disc {
    /// The pairs `(start, goal)`; an error for a radius that is not finite
    /// and positive, a heading that is not finite, or no (or too many) samples.
    pub fn sample(&self) -> Result<Vec<(Pose, Pose)>> {
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(Error::invalid(
                "radius",
                format!("the disc radius must be finite and > 0 (got {})", fmt_num(self.radius)),
            ));
        }
        if let Headings::Fixed(t) = self.headings {
            if !t.is_finite() {
                return Err(Error::invalid("heading", format!("the heading is not finite ({t})")));
            }
        }
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            return Err(Error::invalid(
                "samples",
                format!("samples must be in 1..={MAX_SAMPLES} (got {})", self.samples),
            ));
        }
        let mut rng = SplitMix(self.seed);
        Ok((0..self.samples)
            .map(|_| {
                let r = self.radius * rng.unit().sqrt();
                let a = TAU * rng.unit();
                let th = match self.headings {
                    Headings::Uniform => PI * (2.0 * rng.unit() - 1.0),
                    Headings::Fixed(t) => t,
                };
                (Pose::IDENTITY, Pose::new(r * a.cos(), r * a.sin(), th))
            })
            .collect())
    }
}

/// The `p`-th percentile (`0 ≤ p ≤ 100`) of sorted values, by linear
/// interpolation between the two nearest ranks (NumPy's default): index
/// `h = (n − 1)·p/100`. NaN for no values.
#[must_use]
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * (p / 100.0).clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Summary statistics of one layout's optimal times.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stats {
    /// Mean.
    pub mean: f64,
    /// Median ([`percentile`] 50).
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest.
    pub max: f64,
}

impl Stats {
    /// The statistics of `times`.
    #[must_use]
    pub fn of(times: &[f64]) -> Stats {
        let mut s = times.to_vec();
        s.sort_by(f64::total_cmp);
        Stats {
            mean: s.iter().sum::<f64>() / s.len().max(1) as f64,
            median: percentile(&s, 50.0),
            p95: percentile(&s, 95.0),
            max: s.last().copied().unwrap_or(f64::NAN),
        }
    }
}

/// What [`compare`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// The layouts' names, in the order given.
    pub names: Vec<String>,
    /// `times[l][i]`: layout `l`'s optimal time on pair `i`, scaled.
    pub times: Vec<Vec<f64>>,
    /// `certified[l]`: how many of layout `l`'s answers are certified.
    pub certified: Vec<usize>,
    /// `wins[l]`: the fraction of pairs on which layout `l` is fastest (a
    /// tie within [`TIE_REL`] shares the pair); the fractions sum to 1.
    pub wins: Vec<f64>,
    /// `stats[l]`: mean, median, 95th percentile and maximum of `times[l]`.
    pub stats: Vec<Stats>,
}

/// Every pair timed on every layout, on all cores; `progress` is called
/// with the number of solves finished since its last call. The first
/// failing solve is the error (naming the layout and the pair).
pub fn compare(
    entries: &[Entry],
    pairs: &[(Pose, Pose)],
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Comparison> {
    let mut times = Vec::with_capacity(entries.len());
    let mut certified = Vec::with_capacity(entries.len());
    for e in entries {
        let (t, c) = time_all(e, pairs, progress)?;
        certified.push(c.iter().filter(|&&c| c).count());
        times.push(t);
    }
    let mut wins = vec![0.0; entries.len()];
    for i in 0..pairs.len() {
        let best = times.iter().map(|t| t[i]).fold(f64::INFINITY, f64::min);
        let tied: Vec<usize> =
            (0..entries.len()).filter(|&l| times[l][i] <= best * (1.0 + TIE_REL)).collect();
        for &l in &tied {
            wins[l] += 1.0 / tied.len() as f64 / pairs.len() as f64;
        }
    }
    let stats = times.iter().map(|t| Stats::of(t)).collect();
    Ok(Comparison {
        names: entries.iter().map(|e| e.name.clone()).collect(),
        times,
        certified,
        wins,
        stats,
    })
}

/// One entry's times and certification on every pair, on all cores.
pub(crate) fn time_all(
    e: &Entry,
    pairs: &[(Pose, Pose)],
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Vec<f64>, Vec<bool>)> {
    const CHUNK: usize = 16;
    let parts: Vec<Result<Vec<(f64, bool)>>> = pairs
        .par_chunks(CHUNK)
        .enumerate()
        .map(|(c, chunk)| {
            let r = chunk
                .iter()
                .enumerate()
                .map(|(k, (s, g))| {
                    e.time(s, g).map_err(|err| {
                        Error::invalid(
                            "pair",
                            format!("layout {}, pair {}: {err}", e.name, c * CHUNK + k + 1),
                        )
                    })
                })
                .collect();
            progress(chunk.len() as u64);
            r
        })
        .collect();
    let mut times = Vec::with_capacity(pairs.len());
    let mut cert = Vec::with_capacity(pairs.len());
    for p in parts {
        for (t, c) in p? {
            times.push(t);
            cert.push(c);
        }
    }
    Ok((times, cert))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scaling law the footprint normalisation rests on: a layout's
    /// geometry scaled by `s` (ω column times `s`) has `T_s(p, θ) = s·T(p/s, θ)`,
    /// checked on mecanum (whose scaled layout is mecanum `(s·a, s·b)`).
    #[test]
    fn footprint_scaling_is_exact() {
        let m = Layout::mecanum(0.5, 0.4).unwrap();
        let e = Entry::new("m", m.clone(), Scale::default()).unwrap();
        let s = 1.0 / 0.5f64.hypot(0.4);
        assert_eq!((e.length, e.time), (1.0, 1.0));
        assert_eq!(e.solved, Layout::mecanum(0.5 * s, 0.4 * s).unwrap());
        // The scaling law itself, on mecanum and (through `length`) the X drive.
        let x = Entry::new("x", Layout::xdrive(), Scale::Footprint { radius: 2.0 }).unwrap();
        assert_eq!((x.length, x.time), (2.0, 2.0));
        let xrows: Vec<[f64; 3]> =
            Layout::xdrive().rows_of_m().iter().map(|r| [r[0], r[1], 2.0 * r[2]]).collect();
        let x2 = Layout::rows(&xrows).unwrap();
        for g in [Pose::new(1.0, 0.5, 0.3), Pose::new(-2.0, 1.0, 2.5), Pose::new(0.1, 0.0, -1.0)] {
            let scaled =
                s * solve_relative_with(&m, &Pose::new(g.x / s, g.y / s, g.theta)).unwrap().time();
            let direct = solve_relative_with(&e.solved, &g).unwrap().time();
            assert!(
                (scaled - direct).abs() <= 1e-9 * (1.0 + direct),
                "{g:?}: {scaled} vs {direct}"
            );
            let (t, _) = x.time(&Pose::IDENTITY, &g).unwrap();
            let direct = solve_relative_with(&x2, &g).unwrap().time();
            assert!((t - direct).abs() <= 1e-9 * (1.0 + direct), "{g:?}: {t} vs {direct}");
        }
        assert_eq!(footprint_radius(&Layout::xdrive()), 1.0);
        let rows = Layout::rows(&[[1.0, 0.0, 0.5], [0.0, 1.0, 0.25], [-1.0, -1.0, 0.1]]).unwrap();
        assert_eq!(footprint_radius(&rows), 0.5);
        assert!((top_speed(&Layout::xdrive()) - 2f64.sqrt()).abs() < 1e-12);
        assert!((top_speed(&Layout::kiwi()) - 2.0 / 3f64.sqrt()).abs() < 1e-12);
    }

    /// Percentiles interpolate as NumPy's default; the sampler is seeded
    /// and stays in its disc; bad parameters are errors.
    #[test]
    fn percentiles_and_sampler() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile(&v, 50.0), 2.5);
        assert_eq!(percentile(&v, 100.0), 4.0);
        assert!((percentile(&v, 95.0) - 3.85).abs() < 1e-12);
        let d = Disc { samples: 500, ..Disc::default() };
        let a = d.sample().unwrap();
        assert_eq!(a, d.sample().unwrap());
        assert!(a.iter().all(|(s, g)| *s == Pose::IDENTITY && g.x.hypot(g.y) <= 3.0));
        assert_ne!(a, Disc { seed: 2, ..d }.sample().unwrap());
        let fixed = Disc { headings: Headings::Fixed(0.5), ..d }.sample().unwrap();
        assert!(fixed.iter().all(|(_, g)| g.theta == 0.5));
        for bad in [
            Disc { radius: 0.0, ..d },
            Disc { radius: f64::NAN, ..d },
            Disc { samples: 0, ..d },
            Disc { headings: Headings::Fixed(f64::INFINITY), ..d },
        ] {
            assert!(bad.sample().is_err(), "{bad:?}");
        }
        assert!(Entry::new("k", Layout::kiwi(), Scale::Footprint { radius: -1.0 }).is_err());
    }
}
