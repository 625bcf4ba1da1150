//! Poses from Python: one `(x, y, theta)` sequence, or an `(n, 3)` array of
//! float64 or float32 with any strides (anything else NumPy can turn into
//! float64 is converted once).

use numpy::ndarray::ArrayView2;
use numpy::{
    PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyReadonlyArray2, PyUntypedArray,
    PyUntypedArrayMethods,
};
use omnisynth::Pose;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyList, PyString, PyTuple};

/// Poses as given: one pose, or a borrowed `(n, 3)` array.
pub enum Poses<'py> {
    /// A single pose.
    One(Pose),
    /// An `(n, 3)` float64 array (read in place).
    F64(PyReadonlyArray2<'py, f64>),
    /// An `(n, 3)` float32 array (read in place).
    F32(PyReadonlyArray2<'py, f32>),
}

impl<'py> Poses<'py> {
    /// Parse `obj`; `what` names the argument in error messages.
    pub fn parse(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Poses<'py>> {
        // Fast path: a tuple or list of three numbers.
        if let Ok(t) = obj.cast::<PyTuple>() {
            if t.len() == 3 {
                if let Some(p) = three(t.get_item(0)?, t.get_item(1)?, t.get_item(2)?) {
                    return Ok(Poses::One(p));
                }
            }
        } else if let Ok(l) = obj.cast::<PyList>() {
            if l.len() == 3 {
                if let Some(p) = three(l.get_item(0)?, l.get_item(1)?, l.get_item(2)?) {
                    return Ok(Poses::One(p));
                }
            }
        }
        let arr = as_numeric_array(obj, what)?;
        check_rows(&arr, what)?;
        if let Ok(a) = arr.cast::<PyArray2<f64>>() {
            return Ok(Poses::F64(readonly(a, what)?));
        }
        if let Ok(a) = arr.cast::<PyArray2<f32>>() {
            return Ok(Poses::F32(readonly(a, what)?));
        }
        // One pose: copy its three numbers out (no borrow needed).
        if let Ok(a) = arr.cast::<PyArray1<f64>>() {
            let v = |k: usize| a.get_owned([k]).unwrap_or(f64::NAN);
            return Ok(Poses::One(Pose::new(v(0), v(1), v(2))));
        }
        if let Ok(a) = arr.cast::<PyArray1<f32>>() {
            let v = |k: usize| a.get_owned([k]).map_or(f64::NAN, f64::from);
            return Ok(Poses::One(Pose::new(v(0), v(1), v(2))));
        }
        // Another numeric dtype (integers, float16, non-native byte order):
        // convert once to float64 and read that.
        let np = PyModule::import(obj.py(), "numpy")?;
        let conv = np.getattr("asarray")?.call1((arr, np.getattr("float64")?))?;
        Poses::parse(&conv, what)
    }

    /// Parse an optional argument (`None` stays `None`).
    pub fn parse_opt(obj: Option<&Bound<'py, PyAny>>, what: &str) -> PyResult<Option<Poses<'py>>> {
        match obj {
            None => Ok(None),
            Some(o) if o.is_none() => Ok(None),
            Some(o) => Poses::parse(o, what).map(Some),
        }
    }

    /// A thread-shareable view of the rows.
    pub fn rows(&self) -> Rows<'_> {
        match self {
            Poses::One(p) => Rows::One(*p),
            // `as_slice` also accepts Fortran order: only C order is row-major.
            Poses::F64(a) => match a.as_slice() {
                Ok(flat) if a.is_c_contiguous() => Rows::Flat(flat),
                _ => Rows::F64(a.as_array()),
            },
            Poses::F32(a) => Rows::F32(a.as_array()),
        }
    }
}

/// Rows of poses readable from any thread (the GIL may be released).
#[derive(Clone)]
pub enum Rows<'a> {
    /// The same pose for every row.
    One(Pose),
    /// Rows of a C-contiguous float64 array, flat (`x0, y0, θ0, x1, …`).
    Flat(&'a [f64]),
    /// Rows of a float64 array with any strides.
    F64(ArrayView2<'a, f64>),
    /// Rows of a float32 array with any strides.
    F32(ArrayView2<'a, f32>),
}

impl Rows<'_> {
    /// Number of rows, `None` for a single (broadcast) pose.
    pub fn len(&self) -> Option<usize> {
        match self {
            Rows::One(_) => None,
            Rows::Flat(a) => Some(a.len() / 3),
            Rows::F64(a) => Some(a.nrows()),
            Rows::F32(a) => Some(a.nrows()),
        }
    }

    /// Row `i` (any `i` for a single pose; `i < len` otherwise).
    #[inline]
    pub fn get(&self, i: usize) -> Pose {
        match self {
            Rows::One(p) => *p,
            Rows::Flat(a) => Pose::new(a[3 * i], a[3 * i + 1], a[3 * i + 2]),
            Rows::F64(a) => Pose::new(a[[i, 0]], a[[i, 1]], a[[i, 2]]),
            Rows::F32(a) => Pose::new(a[[i, 0]] as f64, a[[i, 1]] as f64, a[[i, 2]] as f64),
        }
    }
}

/// The number of rows of a batch call: that of `goals`, which `starts` must
/// match unless it is one pose or absent. `None` when both are single poses.
pub fn batch_len(goals: &Rows, starts: Option<&Rows>) -> PyResult<Option<usize>> {
    let (g, s) = (goals.len(), starts.and_then(Rows::len));
    match (g, s) {
        (Some(a), Some(b)) if a != b => Err(PyValueError::new_err(format!(
            "starts has {b} rows but goals has {a}; pass one start, None or one start per goal"
        ))),
        (Some(a), _) => Ok(Some(a)),
        (None, Some(b)) => Ok(Some(b)),
        (None, None) => Ok(None),
    }
}

/// Three Python numbers as a pose (`None` if any is not a number).
fn three(a: Bound<'_, PyAny>, b: Bound<'_, PyAny>, c: Bound<'_, PyAny>) -> Option<Pose> {
    let (x, y, t) = (a.extract::<f64>().ok()?, b.extract::<f64>().ok()?, c.extract::<f64>().ok()?);
    Some(Pose::new(x, y, t))
}

/// The longest `repr` of a refused value quoted in a message.
const REPR_MAX: usize = 60;

/// `obj`'s `repr`, cut to [`REPR_MAX`] characters.
fn short_repr(obj: &Bound<'_, PyAny>) -> String {
    let r = obj.repr().map_or_else(|_| "?".to_string(), |r| r.to_string());
    if r.chars().count() <= REPR_MAX {
        return r;
    }
    format!("{}...", r.chars().take(REPR_MAX).collect::<String>())
}

/// `obj` as a NumPy array of a real numeric dtype. Text is refused, not
/// parsed: NumPy would turn `('1', '2', '3')` into numbers.
fn as_numeric_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyAny>> {
    let py = obj.py();
    let not_text = || {
        PyTypeError::new_err(format!(
            "{what} must be numbers, not text (got {}); convert with float() first",
            short_repr(obj)
        ))
    };
    let asarray = || PyModule::import(py, "numpy")?.getattr("asarray");
    let shape_err = |e: PyErr| {
        PyTypeError::new_err(format!(
            "{what} must be one pose (x, y, theta) or an (n, 3) array of numbers: {}",
            e.value(py)
        ))
    };
    let raw = if obj.cast::<PyUntypedArray>().is_ok() {
        obj.clone()
    } else {
        asarray()?.call1((obj,)).map_err(shape_err)?
    };
    let arr = match raw.cast::<PyUntypedArray>()?.dtype().kind() {
        b'U' | b'S' => return Err(not_text()),
        b'O' => {
            // Python objects: numbers (Decimal, Fraction, …) are converted,
            // text is not.
            for x in raw.getattr("flat")?.try_iter()? {
                let x = x?;
                if x.is_instance_of::<PyString>() || x.is_instance_of::<PyBytes>() {
                    return Err(not_text());
                }
            }
            asarray()?.call1((raw, "float64")).map_err(shape_err)?
        }
        _ => raw,
    };
    let kind = arr.cast::<PyUntypedArray>()?.dtype().kind();
    if !matches!(kind, b'f' | b'i' | b'u' | b'b') {
        return Err(PyTypeError::new_err(format!(
            "{what} must hold real numbers (got an array of dtype kind '{}')",
            kind as char
        )));
    }
    Ok(arr)
}

/// Check the shape: `(3,)` or `(n, 3)`.
fn check_rows(arr: &Bound<'_, PyAny>, what: &str) -> PyResult<()> {
    let shape = arr.cast::<PyUntypedArray>()?.shape().to_vec();
    match shape.as_slice() {
        [3] | [_, 3] => Ok(()),
        _ => Err(PyValueError::new_err(format!(
            "{what} must be one pose (x, y, theta) or an (n, 3) array; got shape {}",
            shape_str(&shape)
        ))),
    }
}

/// A shape as Python writes it: `(2,)`, `(4, 2)`.
fn shape_str(shape: &[usize]) -> String {
    match shape {
        [] => "()".into(),
        [a] => format!("({a},)"),
        _ => format!("({})", shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// A read-only borrow, as a Python error if the array is mutably borrowed.
fn readonly<'py, T: numpy::Element>(
    a: &Bound<'py, PyArray2<T>>,
    what: &str,
) -> PyResult<PyReadonlyArray2<'py, T>> {
    a.try_readonly().map_err(|e| PyValueError::new_err(format!("{what}: {e}")))
}

/// A pose as a Python tuple.
pub fn pose_tuple(p: &Pose) -> (f64, f64, f64) {
    (p.x, p.y, p.theta)
}
