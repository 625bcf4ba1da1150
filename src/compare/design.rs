//! [`design`]: the layout of a parameterised family that minimises a
//! statistic of the optimal time over a distribution of tasks, by a
//! Nelder–Mead search over the family's parameters, every candidate timed
//! exactly on the same pairs (common random numbers).

use super::{time_all, Entry, Scale};
use crate::error::{fmt_num, Error, Result};
use crate::layout::Layout;
use crate::model::Pose;

/// Nelder–Mead's reflection, expansion, contraction and shrink coefficients.
const NM_REFLECT: f64 = 1.0;
const NM_EXPAND: f64 = 2.0;
const NM_CONTRACT: f64 = 0.5;
const NM_SHRINK: f64 = 0.5;

/// The initial simplex's step for an omniwheel angle (degrees).
const OMNI_STEP_DEG: f64 = 20.0;
/// The initial simplex's step for the rectangular family's angle (degrees).
const RECT_STEP_DEG: f64 = 10.0;

/// Pairs a [`design`] samples by default for the rectangular family (the
/// octahedral solver: tens of microseconds a solve).
pub const RECT_SAMPLES: usize = 1000;

/// Pairs a [`design`] samples by default for the general omniwheel family
/// (the general solver: about a millisecond a solve).
pub const OMNI_SAMPLES: usize = 100;

/// Candidates a [`design`] evaluates by default for the general omniwheel family.
pub const OMNI_EVALS: usize = 24;

/// The parameterised families [`design`] searches.
///
/// Mecanum wheels at `(±a, ±b)` make no family in `a` and `b` apart: their
/// rows depend on `a + b` only (docs/MATH.md §11.1), so every mecanum base
/// with the same `a + b` is the same polytope, and the footprint
/// normalisation reduces them all to one base (docs/compare.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Family {
    /// A rectangular four-omniwheel base: omniwheels at distance 1 at
    /// `±α` and `180° ± α` (`α` in degrees, the parameter; 45° is the X
    /// drive). A linear image of the X drive's polytope, so octahedral and
    /// solved in closed form (docs/MATH.md §11.4); the search starts at 45°.
    Rect,
    /// `wheels` omniwheels at distance 1 (docs/MATH.md §11.1), wheel 1 at
    /// 0° (rotating every wheel together only rotates the map of times,
    /// which leaves a rotation-invariant distribution's statistics as they
    /// are), the other angles free; the search starts from equal spacing.
    /// Its members are mostly general polytopes (the general solver, about
    /// a millisecond a solve): use few pairs ([`OMNI_SAMPLES`]).
    Omni {
        /// How many wheels (3 to 16).
        wheels: usize,
    },
}

impl Family {
    /// The number of free parameters.
    #[must_use]
    pub fn dims(&self) -> usize {
        match self {
            Family::Omni { wheels } => wheels.saturating_sub(1),
            Family::Rect => 1,
        }
    }

    /// The number of pairs a design of this family samples by default.
    #[must_use]
    pub fn default_samples(&self) -> usize {
        match self {
            Family::Omni { .. } => OMNI_SAMPLES,
            Family::Rect => RECT_SAMPLES,
        }
    }

    /// Check the family's own parameters.
    fn validate(&self) -> Result<()> {
        match *self {
            Family::Omni { wheels } if !(3..=crate::layout::MAX_WHEELS).contains(&wheels) => {
                Err(Error::invalid(
                    "wheels",
                    format!(
                        "an omniwheel family needs 3 to {} wheels (got {wheels})",
                        crate::layout::MAX_WHEELS
                    ),
                ))
            }
            _ => Ok(()),
        }
    }

    /// Where the search starts.
    #[must_use]
    pub fn start(&self) -> Vec<f64> {
        match *self {
            Family::Omni { wheels } => {
                (1..wheels).map(|k| 360.0 * k as f64 / wheels as f64).collect()
            }
            Family::Rect => vec![45.0],
        }
    }

    /// The initial simplex's step per parameter.
    fn steps(&self) -> Vec<f64> {
        match *self {
            Family::Omni { wheels } => vec![OMNI_STEP_DEG; wheels - 1],
            Family::Rect => vec![RECT_STEP_DEG],
        }
    }

    /// The wheel angles (degrees) of the member with parameters `x`.
    fn degrees(&self, x: &[f64]) -> Vec<f64> {
        match *self {
            Family::Omni { .. } => std::iter::once(0.0).chain(x.iter().copied()).collect(),
            Family::Rect => vec![x[0], -x[0], 180.0 - x[0], 180.0 + x[0]],
        }
    }

    /// The member with parameters `x` (omniwheels at the angles above); an
    /// error where that is not a layout (two wheels on one line, say).
    pub fn layout(&self, x: &[f64]) -> Result<Layout> {
        Layout::omni(&self.degrees(x))
    }

    /// The member with parameters `x`, as a `--layout` spec (`omni:…`,
    /// angles in `[0, 360)` to two decimals).
    #[must_use]
    pub fn describe(&self, x: &[f64]) -> String {
        let f =
            |v: f64| format!("{:.2}", v).trim_end_matches('0').trim_end_matches('.').to_string();
        let d: Vec<String> = self.degrees(x).iter().map(|&v| f(v.rem_euclid(360.0))).collect();
        format!("omni:{}", d.join(","))
    }
}

/// The statistic of the optimal times [`design`] minimises.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Objective {
    /// The mean.
    Mean,
    /// A percentile (`0..=100`, [`percentile`](super::percentile)).
    Percentile(f64),
}

impl Objective {
    /// The statistic of `times`.
    #[must_use]
    pub fn of(&self, times: &[f64]) -> f64 {
        match *self {
            Objective::Mean => times.iter().sum::<f64>() / times.len().max(1) as f64,
            Objective::Percentile(p) => {
                let mut s = times.to_vec();
                s.sort_by(f64::total_cmp);
                super::percentile(&s, p)
            }
        }
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Objective::Mean => f.write_str("mean"),
            Objective::Percentile(p) => write!(f, "p{}", fmt_num(*p)),
        }
    }
}

/// What [`design`] searches and how long.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignOptions {
    /// The family.
    pub family: Family,
    /// The statistic minimised.
    pub objective: Objective,
    /// The normalisation every candidate (and preset) is timed under.
    pub scale: Scale,
    /// Most candidates evaluated (the initial simplex included).
    pub max_evals: usize,
    /// Stop when the simplex's values are within this relative spread.
    pub tolerance: f64,
}

impl Default for DesignOptions {
    /// The rectangular family, the mean, [`Scale::TopSpeed`] with footprint
    /// radius 1, 40 candidates, 1e-4. (Under the same rim-speed bound alone
    /// the rectangular family has no interior optimum: as `α → 90°` its
    /// top speed across the base, `1/cos α`, grows without bound; docs/compare.md.)
    fn default() -> DesignOptions {
        DesignOptions {
            family: Family::Rect,
            objective: Objective::Mean,
            scale: Scale::TopSpeed { radius: 1.0 },
            max_evals: 40,
            tolerance: 1e-4,
        }
    }
}

/// One evaluated candidate.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// Its number (from 1).
    pub eval: usize,
    /// Its parameters.
    pub params: Vec<f64>,
    /// Its objective (`+∞` where it is not a layout or a solve failed).
    pub value: f64,
    /// The best objective so far.
    pub best: f64,
}

/// What [`design`] found.
#[derive(Clone, Debug)]
pub struct Design {
    /// The best parameters.
    pub params: Vec<f64>,
    /// The best layout.
    pub layout: Layout,
    /// Its objective.
    pub value: f64,
    /// How many of its answers are certified ([`CERTIFIED_GAP`](super::CERTIFIED_GAP)).
    pub certified: usize,
    /// Every candidate, in order (the convergence).
    pub history: Vec<Step>,
    /// The presets' objectives on the same pairs and scale: the kiwi, the X
    /// drive and mecanum `(0.5, 0.4)`.
    pub presets: Vec<(String, f64)>,
}

/// One candidate's objective and certified count (`+∞` and 0 when it is
/// not a layout or a solve fails).
fn evaluate(
    layout: Result<Layout>,
    opts: &DesignOptions,
    pairs: &[(Pose, Pose)],
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(f64, usize)> {
    let Ok(layout) = layout else { return Ok((f64::INFINITY, 0)) };
    let entry = Entry::new("candidate", layout, opts.scale)?;
    Ok(match time_all(&entry, pairs, progress) {
        Ok((t, c)) => (opts.objective.of(&t), c.iter().filter(|&&c| c).count()),
        Err(_) => (f64::INFINITY, 0),
    })
}

/// Search `opts.family` for the layout minimising `opts.objective` of the
/// optimal times over `pairs` (the same pairs for every candidate), by
/// Nelder–Mead from the family's start, each candidate timed exactly on all
/// cores; then time the presets alike. Deterministic: the same pairs give
/// the same search. `progress` gets the solves finished, `on_step` every
/// candidate as it is evaluated.
pub fn design(
    opts: &DesignOptions,
    pairs: &[(Pose, Pose)],
    progress: &(dyn Fn(u64) + Sync),
    on_step: &mut dyn FnMut(&Step),
) -> Result<Design> {
    opts.family.validate()?;
    if pairs.is_empty() {
        return Err(Error::invalid("pairs", "a design needs at least one start/goal pair"));
    }
    if opts.max_evals < opts.family.dims() + 1 {
        return Err(Error::invalid(
            "max_evals",
            format!(
                "a search of {} parameters needs at least {} evaluations (got {})",
                opts.family.dims(),
                opts.family.dims() + 1,
                opts.max_evals
            ),
        ));
    }
    let mut history: Vec<Step> = Vec::new();
    let mut best: Option<(Vec<f64>, f64, usize)> = None;
    let mut eval = |x: &[f64], history: &mut Vec<Step>| -> Result<f64> {
        let (v, c) = evaluate(opts.family.layout(x), opts, pairs, progress)?;
        if best.as_ref().is_none_or(|b| v < b.1) {
            best = Some((x.to_vec(), v, c));
        }
        let step = Step {
            eval: history.len() + 1,
            params: x.to_vec(),
            value: v,
            best: best.as_ref().map_or(v, |b| b.1),
        };
        on_step(&step);
        history.push(step);
        Ok(v)
    };
    nelder_mead(&opts.family.start(), &opts.family.steps(), opts, &mut history, &mut eval)?;
    let (params, value, certified) = best.expect("at least one candidate was evaluated");
    let layout = opts.family.layout(&params)?;
    let mut presets = Vec::new();
    for (name, l) in [
        ("kiwi", Layout::kiwi()),
        ("xdrive", Layout::xdrive()),
        ("mecanum:0.5,0.4", Layout::mecanum(0.5, 0.4)?),
    ] {
        presets.push((name.to_string(), evaluate(Ok(l), opts, pairs, progress)?.0));
    }
    Ok(Design { params, layout, value, certified, history, presets })
}

/// The function Nelder–Mead minimises: parameters to value, recording
/// each evaluation in the history.
type Evaluator<'a> = dyn FnMut(&[f64], &mut Vec<Step>) -> Result<f64> + 'a;

/// Nelder–Mead minimisation from `x0` with initial steps `steps`, until the
/// simplex's values agree within `opts.tolerance` (relative) or
/// `opts.max_evals` evaluations.
fn nelder_mead(
    x0: &[f64],
    steps: &[f64],
    opts: &DesignOptions,
    history: &mut Vec<Step>,
    f: &mut Evaluator<'_>,
) -> Result<()> {
    let d = x0.len();
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(d + 1);
    simplex.push((x0.to_vec(), f(x0, history)?));
    for i in 0..d {
        let mut x = x0.to_vec();
        x[i] += steps[i];
        let v = f(&x, history)?;
        simplex.push((x, v));
    }
    let along = |a: &[f64], b: &[f64], t: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(a, b)| a + t * (b - a)).collect()
    };
    while history.len() < opts.max_evals {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (fb, fw) = (simplex[0].1, simplex[d].1);
        if fw.is_finite() && fw - fb <= opts.tolerance * fb.abs() {
            break;
        }
        let mut c = vec![0.0; d];
        for (x, _) in &simplex[..d] {
            for k in 0..d {
                c[k] += x[k] / d as f64;
            }
        }
        let worst = simplex[d].0.clone();
        let xr = along(&c, &worst, -NM_REFLECT);
        let fr = f(&xr, history)?;
        if fr < fb {
            if history.len() >= opts.max_evals {
                simplex[d] = (xr, fr);
                break;
            }
            let xe = along(&c, &xr, NM_EXPAND);
            let fe = f(&xe, history)?;
            simplex[d] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[d - 1].1 {
            simplex[d] = (xr, fr);
        } else {
            if history.len() >= opts.max_evals {
                break;
            }
            let (xc, fc) = if fr < fw {
                let xc = along(&c, &xr, NM_CONTRACT);
                let fc = f(&xc, history)?;
                (xc, fc)
            } else {
                let xc = along(&c, &worst, NM_CONTRACT);
                let fc = f(&xc, history)?;
                (xc, fc)
            };
            if fc < fr.min(fw) {
                simplex[d] = (xc, fc);
            } else {
                let x0 = simplex[0].0.clone();
                for p in simplex.iter_mut().skip(1) {
                    if history.len() >= opts.max_evals {
                        break;
                    }
                    let x = along(&x0, &p.0, NM_SHRINK);
                    let v = f(&x, history)?;
                    *p = (x, v);
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Nelder–Mead finds the minimum of a smooth bowl, stops within its
    /// budget and counts every evaluation.
    #[test]
    fn nelder_mead_minimises_a_bowl() {
        let opts = DesignOptions { max_evals: 200, tolerance: 1e-12, ..DesignOptions::default() };
        let mut history = Vec::new();
        let mut f = |x: &[f64], h: &mut Vec<Step>| -> Result<f64> {
            let v = (x[0] - 3.0).powi(2) + 2.0 * (x[1] + 1.0).powi(2) + 1.0;
            h.push(Step { eval: h.len() + 1, params: x.to_vec(), value: v, best: v });
            Ok(v)
        };
        nelder_mead(&[0.0, 0.0], &[1.0, 1.0], &opts, &mut history, &mut f).unwrap();
        assert!(history.len() <= 200);
        let best = history.iter().min_by(|a, b| a.value.total_cmp(&b.value)).unwrap();
        assert!(
            (best.params[0] - 3.0).abs() < 1e-3 && (best.params[1] + 1.0).abs() < 1e-3,
            "{best:?}"
        );
    }

    /// Families name their members and refuse bad parameters.
    #[test]
    fn families() {
        let f = Family::Omni { wheels: 4 };
        assert_eq!(f.start(), vec![90.0, 180.0, 270.0]);
        assert_eq!(f.describe(&[90.0, 180.0, 270.0]), "omni:0,90,180,270");
        assert_eq!(f.layout(&f.start()).unwrap().wheels(), 4);
        let r = Family::Rect;
        assert_eq!(r.describe(&[30.0]), "omni:30,330,150,210");
        // 45° is the X drive's polytope, and every member is octahedral.
        let x = r.layout(&[45.0]).unwrap();
        assert!(crate::table::lookup::same_polytope(&x, &Layout::xdrive()));
        for a in [20.0, 45.0, 63.5] {
            let l = r.layout(&[a]).unwrap();
            assert!(matches!(l.class(), crate::layout::LayoutClass::Octahedral { .. }), "{a}");
        }
        assert!(r.layout(&[0.0]).is_err());
        assert!(Family::Omni { wheels: 2 }.validate().is_err());
    }
}
