//! `omnisynth.compare`: which wheel layout is fastest on a distribution of
//! tasks (docs/compare.md), every pair solved exactly on every layout
//! (`omnisynth::compare::compare`), with the times as NumPy arrays.

use crate::errors::{guard, guard_lib, lib_err};
use crate::layout::PyLayout;
use crate::poses::{batch_len, Poses};
use numpy::{PyArray1, PyArray2};
use omnisynth::compare::{compare as compare_lib, Disc, Entry, Headings, Scale};
use omnisynth::Pose;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The normalisation named by `normalise`.
fn scale_of(normalise: &str, footprint: f64) -> PyResult<Scale> {
    match normalise {
        "footprint" => Ok(Scale::Footprint { radius: footprint }),
        "top-speed" => Ok(Scale::TopSpeed { radius: footprint }),
        "as-given" => Ok(Scale::AsGiven),
        other => Err(PyValueError::new_err(format!(
            "normalise={other:?}: use \"footprint\", \"top-speed\" or \"as-given\""
        ))),
    }
}

/// Compare wheel layouts on a distribution of tasks: every start/goal pair
/// solved exactly on every layout (the layout's own solver, as
/// :func:`solve` with ``layout=``), under a normalisation (docs/compare.md):
/// ``"footprint"`` (default: the same rim-speed bound and footprint radius
/// ``footprint``, each layout's geometry scaled to it), ``"top-speed"``
/// (also the same top translation speed) or ``"as-given"``.
///
/// The pairs are ``goals`` (an ``(n, 3)`` array) from ``starts`` (one pose,
/// an ``(n, 3)`` array or ``None``: the origin), or, with ``goals=None``,
/// ``samples`` goals from the origin uniform in the disc of ``radius``,
/// headings uniform (``heading=None``) or fixed, generator ``seed``.
///
/// Returns a dict: ``names`` (list), ``times`` (``(layouts, pairs)``
/// float64), ``mean``, ``median``, ``p95``, ``max`` and ``fastest`` (share
/// of pairs on which the layout is fastest, ties within a relative 1e-9
/// shared) as ``(layouts,)`` float64 arrays, ``certified`` (``(layouts,)``
/// int64: answers certified by their costate) and ``normalisation`` (str).
/// Bad arguments raise ``ValueError``.
#[pyfunction]
#[pyo3(signature = (layouts, goals = None, starts = None, *, radius = 3.0, samples = 1000, heading = None, seed = 1, normalise = "footprint", footprint = 1.0))]
#[allow(clippy::too_many_arguments)]
pub fn compare<'py>(
    py: Python<'py>,
    layouts: Vec<PyRef<'py, PyLayout>>,
    goals: Option<&Bound<'py, PyAny>>,
    starts: Option<&Bound<'py, PyAny>>,
    radius: f64,
    samples: usize,
    heading: Option<f64>,
    seed: u64,
    normalise: &str,
    footprint: f64,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        if layouts.is_empty() {
            return Err(PyValueError::new_err("compare needs at least one layout"));
        }
        let scale = scale_of(normalise, footprint)?;
        let entries = layouts
            .iter()
            .map(|l| Entry::new(l.inner.spec().to_string(), (*l.inner).clone(), scale))
            .collect::<omnisynth::Result<Vec<Entry>>>()
            .map_err(|e| lib_err(e, None))?;
        let pairs: Vec<(Pose, Pose)> = match Poses::parse_opt(goals, "goals")? {
            Some(g) => {
                let s = Poses::parse_opt(starts, "starts")?;
                let (gr, sr) = (g.rows(), s.as_ref().map(Poses::rows));
                let n = batch_len(&gr, sr.as_ref())?.unwrap_or(1);
                (0..n)
                    .map(|i| (sr.as_ref().map_or(Pose::IDENTITY, |s| s.get(i)), gr.get(i)))
                    .collect()
            }
            None => {
                let headings = heading.map_or(Headings::Uniform, Headings::Fixed);
                Disc { radius, headings, samples, seed }.sample().map_err(|e| lib_err(e, None))?
            }
        };
        let c = py
            .detach(|| guard_lib(|| compare_lib(&entries, &pairs, &|_| {})))
            .map_err(|e| e.into_py(None))?;
        let d = PyDict::new(py);
        d.set_item("names", c.names.clone())?;
        d.set_item("times", PyArray2::from_vec2(py, &c.times)?)?;
        let stat = |f: fn(&omnisynth::compare::Stats) -> f64| -> Vec<f64> {
            c.stats.iter().map(f).collect()
        };
        d.set_item("mean", PyArray1::from_vec(py, stat(|s| s.mean)))?;
        d.set_item("median", PyArray1::from_vec(py, stat(|s| s.median)))?;
        d.set_item("p95", PyArray1::from_vec(py, stat(|s| s.p95)))?;
        d.set_item("max", PyArray1::from_vec(py, stat(|s| s.max)))?;
        d.set_item("fastest", PyArray1::from_vec(py, c.wins.clone()))?;
        let cert: Vec<i64> = c.certified.iter().map(|&n| n as i64).collect();
        d.set_item("certified", PyArray1::from_vec(py, cert))?;
        d.set_item("normalisation", scale.to_string())?;
        Ok(d)
    })
}
