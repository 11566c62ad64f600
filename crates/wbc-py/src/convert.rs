//! numpy in and out: joint configurations from any real array-like, results as float64 arrays.

use nalgebra::{Dim, Matrix, RawStorage};
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

/// Reads a joint configuration `q` of `nq` entries into a new vector.
///
/// Accepted: any 1-D array-like of real numbers (a float64 array as it is; lists,
/// tuples, float32 or integer arrays converted to float64). Refused with `TypeError`:
/// booleans, complex numbers, strings and objects that do not convert to float.
/// Refused with `ValueError`: anything not 1-D, or of another length than `nq`.
/// Non-finite entries are refused by the core, naming the joint.
pub(crate) fn configuration(q: &Bound<'_, PyAny>, nq: usize) -> PyResult<Vec<f64>> {
    if let Ok(a) = q.cast::<PyArray1<f64>>() {
        check_length(a.len(), nq)?;
        return read(a);
    }
    refuse_bools(q, "q", 0)?;
    let py = q.py();
    let asarray = py.import("numpy")?.getattr("asarray")?;
    let arr = asarray.call1((q,)).map_err(|e| {
        crate::errors::argument_error(format!("q cannot be read as an array: {}", e.value(py)))
    })?;
    let untyped = arr
        .cast::<PyUntypedArray>()
        .map_err(|_| PyTypeError::new_err("q must be a 1-D array-like of real numbers"))?;
    let dtype = untyped.dtype();
    let kind = dtype.kind();
    let name = || dtype.str().map(|s| s.to_string()).unwrap_or_default();
    let values = match kind {
        b'f' | b'i' | b'u' => {
            let floats = arr.call_method1("astype", (numpy::dtype::<f64>(py),))?;
            let floats = floats.cast_into::<PyArray1<f64>>();
            check_shape(untyped.shape(), nq)?;
            // A 1-D float64 array after the shape check.
            let floats = floats.map_err(|_| PyTypeError::new_err("q must be real numbers"))?;
            read(&floats)?
        }
        b'O' => {
            // Element by element: None, strings and complex numbers are not turned into NaN
            // or parsed; anything with __float__ or __index__ is taken.
            let flat = arr.call_method0("ravel")?;
            let mut values = Vec::with_capacity(nq);
            for (i, item) in flat.try_iter()?.enumerate() {
                let item = item?;
                let value = item.extract::<f64>().map_err(|_| {
                    let type_name = item
                        .get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_else(|_| "object".to_owned());
                    PyTypeError::new_err(format!(
                        "q must hold real numbers, entry {i} is of type '{type_name}'"
                    ))
                })?;
                values.push(value);
            }
            check_shape(untyped.shape(), nq)?;
            values
        }
        b'c' => {
            return Err(PyTypeError::new_err(format!(
                "q must hold real numbers, got complex dtype '{}'",
                name()
            )))
        }
        b'b' => {
            return Err(PyTypeError::new_err(
                "q must hold real numbers, got booleans",
            ))
        }
        b'U' | b'S' => {
            return Err(PyTypeError::new_err(format!(
                "q must hold real numbers, got strings (dtype '{}')",
                name()
            )))
        }
        _ => {
            return Err(PyTypeError::new_err(format!(
                "q must hold real numbers, got dtype '{}'",
                name()
            )))
        }
    };
    Ok(values)
}

/// `q` must be 1-D, of length `nq`.
fn check_shape(shape: &[usize], nq: usize) -> PyResult<()> {
    match shape {
        [n] => check_length(*n, nq),
        _ => Err(crate::errors::argument_error(format!(
            "q must be 1-D, got an array of shape {}",
            shape_text(shape)
        ))),
    }
}

/// The values of a float64 vector; refused (not a panic) while Rust code writes to it.
fn read(a: &Bound<'_, PyArray1<f64>>) -> PyResult<Vec<f64>> {
    values(a.to_dyn(), "q")
}

/// The values of a float64 array of any shape, in C order.
fn values(a: &Bound<'_, PyArrayDyn<f64>>, what: &str) -> PyResult<Vec<f64>> {
    // A C-ordered array is its values in order: copied at once under the GIL
    // (`to_vec`), without an iterator over a view of any dimension or a
    // borrow registered and released (about 0.3 us of a step's binding).
    if a.is_c_contiguous() {
        if let Ok(values) = a.to_vec() {
            return Ok(values);
        }
    }
    let view = a
        .try_readonly()
        .map_err(|e| crate::errors::argument_error(format!("{what} cannot be read: {e}")))?;
    Ok(view.as_array().iter().copied().collect())
}

/// A shape as Python prints it: `()`, `(3,)`, `(2, 26)`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(|n| n.to_string()).collect();
            format!("({})", parts.join(", "))
        }
    }
}

fn check_length(got: usize, nq: usize) -> PyResult<()> {
    if got != nq {
        return Err(crate::errors::argument_error(format!(
            "q has {got} entries, the model has {nq} joints"
        )));
    }
    Ok(())
}

/// A C-ordered float64 array copy of a matrix.
pub(crate) fn matrix<'py, R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>> {
    let (rows, cols) = m.shape();
    Array2::from_shape_fn((rows, cols), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A float64 array copy of a slice.
pub(crate) fn vector<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// Reads any real array-like named `what` into its values (C order) and its shape.
///
/// The same rules as [`configuration`] for types (`TypeError` for booleans, complex
/// numbers, strings and objects that do not convert to float); no check of the
/// shape or of finiteness, the caller does them.
pub(crate) fn real_array(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    // Float64 arrays of any shape are read directly: the per-step inputs are.
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok((values(a, what)?, a.shape().to_vec()));
    }
    let py = obj.py();
    refuse_bools(obj, what, 0)?;
    if obj.is_instance_of::<pyo3::types::PyString>() || obj.is_instance_of::<pyo3::types::PyBytes>()
    {
        return Err(PyTypeError::new_err(format!(
            "{what} must hold real numbers, got a string"
        )));
    }
    let asarray = py.import("numpy")?.getattr("asarray")?;
    let arr = asarray.call1((obj,)).map_err(|e| {
        crate::errors::argument_error(format!(
            "{what} cannot be read as an array: {}",
            e.value(py)
        ))
    })?;
    let untyped = arr.cast::<PyUntypedArray>().map_err(|_| {
        PyTypeError::new_err(format!("{what} must be an array-like of real numbers"))
    })?;
    let shape = untyped.shape().to_vec();
    let dtype = untyped.dtype();
    let name = || dtype.str().map(|s| s.to_string()).unwrap_or_default();
    let values = match dtype.kind() {
        b'f' | b'i' | b'u' => {
            let flat = arr
                .call_method1("astype", (numpy::dtype::<f64>(py),))?
                .call_method0("ravel")?;
            let flat = flat
                .cast_into::<PyArray1<f64>>()
                .map_err(|_| PyTypeError::new_err(format!("{what} must be real numbers")))?;
            values(flat.to_dyn(), what)?
        }
        b'O' => {
            let flat = arr.call_method0("ravel")?;
            let mut values = Vec::new();
            for (i, item) in flat.try_iter()?.enumerate() {
                let item = item?;
                if item.is_instance_of::<pyo3::types::PyBool>() {
                    return Err(PyTypeError::new_err(format!(
                        "{what} must hold real numbers, entry {i} is a bool"
                    )));
                }
                let value = item.extract::<f64>().map_err(|_| {
                    let type_name = item
                        .get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_else(|_| "object".to_owned());
                    PyTypeError::new_err(format!(
                        "{what} must hold real numbers, entry {i} is of type '{type_name}'"
                    ))
                })?;
                values.push(value);
            }
            values
        }
        b'c' => {
            return Err(PyTypeError::new_err(format!(
                "{what} must hold real numbers, got complex dtype '{}'",
                name()
            )))
        }
        b'b' => {
            return Err(PyTypeError::new_err(format!(
                "{what} must hold real numbers, got booleans"
            )))
        }
        b'U' | b'S' => {
            return Err(PyTypeError::new_err(format!(
                "{what} must hold real numbers, got strings (dtype '{}')",
                name()
            )))
        }
        _ => {
            return Err(PyTypeError::new_err(format!(
                "{what} must hold real numbers, got dtype '{}'",
                name()
            )))
        }
    };
    Ok((values, shape))
}

/// Nesting of lists looked into for booleans: deeper than any shape the bindings take.
const BOOL_SEARCH_DEPTH: usize = 3;

/// `TypeError` for a boolean, numpy's included, anywhere in nested lists or tuples:
/// numpy would quietly turn `[0.1, True]` into `[0.1, 1.0]`.
fn refuse_bools(obj: &Bound<'_, PyAny>, what: &str, depth: usize) -> PyResult<()> {
    if is_bool(obj) {
        return Err(PyTypeError::new_err(format!(
            "{what} must hold real numbers, got a bool"
        )));
    }
    if depth >= BOOL_SEARCH_DEPTH {
        return Ok(());
    }
    let items = if let Ok(l) = obj.cast::<pyo3::types::PyList>() {
        l.iter().collect::<Vec<_>>()
    } else if let Ok(t) = obj.cast::<pyo3::types::PyTuple>() {
        t.iter().collect()
    } else {
        return Ok(());
    };
    for item in items {
        refuse_bools(&item, what, depth + 1)?;
    }
    Ok(())
}

fn is_bool(obj: &Bound<'_, PyAny>) -> bool {
    obj.is_instance_of::<pyo3::types::PyBool>()
        || obj
            .get_type()
            .name()
            .is_ok_and(|n| n == "bool" || n == "bool_")
}

/// A real-number argument: a float or an int, not a bool (which extracting an
/// `f64` would quietly take as 0 or 1).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Real(pub(crate) f64);

impl<'a, 'py> FromPyObject<'a, 'py> for Real {
    type Error = PyErr;

    fn extract(obj: pyo3::Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        real(&obj, "the value")
    }
}

/// `obj` as a real number (a float, an int or anything with `__float__`, not a
/// bool); the `TypeError` names it `what` and its type.
pub(crate) fn real(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Real> {
    let got = || {
        let type_name = obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "object".to_owned());
        PyTypeError::new_err(format!(
            "{what} must be a real number (float or int), got {type_name}"
        ))
    };
    if is_bool(obj) {
        return Err(PyTypeError::new_err(format!(
            "{what} must be a real number (float or int), got a bool"
        )));
    }
    obj.extract::<f64>().map(Real).map_err(|_| got())
}

/// `obj` as an integer in [0, 2^64): a `TypeError` naming it `what` for another
/// type (a bool included), a `wbc.ConfigError` naming it for an int out of range.
pub(crate) fn unsigned(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<u64> {
    let expected = "must be an integer in [0, 2^64)";
    if is_bool(obj) || !obj.is_instance_of::<pyo3::types::PyInt>() {
        let type_name = obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "object".to_owned());
        return Err(PyTypeError::new_err(format!(
            "{what} {expected}, got {type_name}"
        )));
    }
    obj.extract::<u64>().map_err(|_| {
        let value = obj.str().map_or_else(|_| "?".into(), |s| s.to_string());
        crate::errors::invalid(what, format!("{expected}, got {value}"))
    })
}

/// Extractors of real arguments for `#[pyo3(from_py_with = arg::NAME)]`: their
/// `TypeError` names the argument (`t must be a real number (float or int), got
/// str`), which pyo3's own extraction does not.
pub(crate) mod arg {
    use pyo3::prelude::*;

    use super::{real, Real};

    macro_rules! named {
        ($($name:ident),* $(,)?) => {
            $(
                pub(crate) fn $name(obj: &Bound<'_, PyAny>) -> PyResult<Real> {
                    real(obj, stringify!($name))
                }
            )*
        };
    }

    macro_rules! optional {
        ($($fn_name:ident => $name:literal),* $(,)?) => {
            $(
                pub(crate) fn $fn_name(obj: &Bound<'_, PyAny>) -> PyResult<Option<Real>> {
                    if obj.is_none() {
                        Ok(None)
                    } else {
                        real(obj, $name).map(Some)
                    }
                }
            )*
        };
    }

    named!(
        t,
        a0,
        growth,
        period,
        step_length,
        step_height,
        double_support,
        com_sway,
        start_ramp,
        com_drop,
        gain,
        weight,
        payload_mass,
        tilt_start,
        tilt_ramp,
        noise_std,
    );

    optional!(
        optional_t => "t",
        step_width => "step_width",
        com_height => "com_height",
    );

    /// `noise_seed`, an integer in [0, 2^64).
    pub(crate) fn noise_seed(obj: &Bound<'_, PyAny>) -> PyResult<u64> {
        super::unsigned(obj, "noise_seed")
    }

    /// `steps`, an integer in [0, 2^64), or None.
    pub(crate) fn steps(obj: &Bound<'_, PyAny>) -> PyResult<Option<u64>> {
        if obj.is_none() {
            return Ok(None);
        }
        super::unsigned(obj, "steps").map(Some)
    }

    /// `com_offset`, a pair of real numbers (x, y).
    pub(crate) fn com_offset(obj: &Bound<'_, PyAny>) -> PyResult<(Real, Real)> {
        let (x, y): (Bound<'_, PyAny>, Bound<'_, PyAny>) = obj.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "com_offset must be a pair of real numbers (x, y)",
            )
        })?;
        Ok((real(&x, "com_offset[0]")?, real(&y, "com_offset[1]")?))
    }
}

/// A real array of exactly `shape`, with finite entries; `ValueError` naming the
/// expected shape otherwise.
pub(crate) fn fixed(obj: &Bound<'_, PyAny>, what: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let (values, got) = real_array(obj, what)?;
    if got != shape {
        return Err(crate::errors::argument_error(format!(
            "{what} must have shape {}, got {}",
            shape_text(shape),
            shape_text(&got)
        )));
    }
    if values.iter().any(|x| !x.is_finite()) {
        return Err(crate::errors::argument_error(format!(
            "{what} must be finite"
        )));
    }
    Ok(values)
}

/// A shape as Python prints it (for messages).
pub(crate) fn shape_string(shape: &[usize]) -> String {
    shape_text(shape)
}

/// A level's place in the stack, 0 the highest priority: an int of any size
/// (a place past the last level is the end, as in `list.insert`), not a bool,
/// and no counting from the end.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LevelIndex(pub(crate) usize);

impl<'a, 'py> FromPyObject<'a, 'py> for LevelIndex {
    type Error = PyErr;

    fn extract(obj: pyo3::Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if is_bool(&obj) {
            return Err(PyTypeError::new_err("index must be an int, got a bool"));
        }
        let negative = || {
            crate::errors::invalid(
                "index",
                format!(
                    "must be >= 0 (the level's place, 0 the highest priority), got {}",
                    obj.str().map_or_else(|_| "?".into(), |s| s.to_string())
                ),
            )
        };
        match obj.extract::<i64>() {
            Ok(i) => usize::try_from(i).map(LevelIndex).map_err(|_| negative()),
            // An int beyond 64 bits: past every level, or below 0.
            Err(_) if obj.is_instance_of::<pyo3::types::PyInt>() => {
                if obj.lt(0)? {
                    Err(negative())
                } else {
                    Ok(LevelIndex(usize::MAX))
                }
            }
            Err(e) => Err(e),
        }
    }
}
