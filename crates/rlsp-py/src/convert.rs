//! Python values in, Python values out: numpy arrays to flat vectors with
//! their shapes, flat vectors back to shaped arrays, and library errors to
//! the exceptions of `rlsp.errors`.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyType;

/// The exception classes of `rlsp.errors` (defined in Python so that
/// `InvalidInputError` can derive from both `RlspError` and `ValueError`).
#[derive(Clone, Copy)]
pub enum Kind {
    /// An error of no narrower kind (`rlsp.RlspError` itself): an answer
    /// callback that raised.
    Rlsp,
    /// A wrong value: shapes, ranges, lengths, names (a `ValueError`).
    InvalidInput,
    /// A problem file that does not parse or build (a `ValueError`).
    ProblemFile,
    /// A computation that cannot be done for valid inputs: s_0 unreachable,
    /// an underflow of the plain-f64 reference.
    Inference,
    /// Work whose estimated memory exceeds the budget (a `MemoryError`).
    MemoryBudget,
}

/// A Python exception of `kind` with a one-line message.
pub fn error(kind: Kind, message: impl Into<String>) -> PyErr {
    let name = match kind {
        Kind::Rlsp => "RlspError",
        Kind::InvalidInput => "InvalidInputError",
        Kind::ProblemFile => "ProblemFileError",
        Kind::Inference => "InferenceError",
        Kind::MemoryBudget => "MemoryBudgetError",
    };
    let message = message.into();
    Python::attach(|py| {
        let class = py
            .import("rlsp.errors")
            .and_then(|m| m.getattr(name))
            .and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from));
        match class {
            Ok(class) => PyErr::from_type(class, message),
            Err(e) => e,
        }
    })
}

/// A wrong value (`rlsp.InvalidInputError`, a `ValueError`).
pub fn invalid(message: impl Into<String>) -> PyErr {
    error(Kind::InvalidInput, message)
}

/// The exception for a library error (or the core's), with the library's
/// message (the one the command line prints).
pub fn lib_error(e: impl Into<rlsp::RlspError>) -> PyErr {
    use rlsp::{CoreError as C, RlspError as E};
    let e = e.into();
    let kind = match e {
        E::Core(
            C::Unreachable { .. } | C::Underflow { .. } | C::StuckChain { .. } | C::Sampler { .. },
        ) => Kind::Inference,
        E::Core(C::MemoryBudget { .. }) => Kind::MemoryBudget,
        _ => Kind::InvalidInput,
    };
    let option = match &e {
        E::Core(C::MemoryBudget { .. }) => Some(rlsp::Opt::MaxMemory),
        _ => e.option(),
    }
    .map(rlsp::Opt::name);
    let err = error(kind, e.render(&crate::options::KEYWORDS));
    // The option to change, for a program to act on: `err.option`.
    Python::attach(|py| {
        let _ = err.value(py).setattr("option", option);
    });
    err
}

/// `Result` of the library (or of its core) into `PyResult`.
pub trait OrRaise<T> {
    /// Raises the library error as its Python exception.
    fn or_raise(self) -> PyResult<T>;
}

impl<T, E: Into<rlsp::RlspError>> OrRaise<T> for Result<T, E> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(lib_error)
    }
}

/// An array-like as a C-contiguous float64 array: its values and shape.
///
/// # Errors
/// `InvalidInputError` naming `what` if numpy cannot convert it.
pub fn floats(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let py = obj.py();
    let np = py.import("numpy")?;
    if obj.is_none() {
        return Err(invalid(format!(
            "{what} must be an array of numbers, got None"
        )));
    }
    let arr = np.call_method1("asarray", (obj,)).map_err(|e| {
        invalid(format!(
            "{what} must be an array of numbers: {}",
            e.value(py)
        ))
    })?;
    // numpy would turn complex numbers into their real parts (with a
    // warning) and strings into the numbers they spell; both are refused.
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    match kind.as_str() {
        "c" => {
            return Err(invalid(format!(
                "{what} must be real numbers, got a complex array (take .real if the imaginary parts are 0)"
            )))
        }
        "U" | "S" | "V" | "M" | "m" => {
            let dtype: String = arr.getattr("dtype")?.str()?.extract()?;
            return Err(invalid(format!(
                "{what} must be an array of numbers, got dtype {dtype}"
            )));
        }
        _ => {}
    }
    let arr = np
        .call_method1("ascontiguousarray", (arr, "float64"))
        .map_err(|e| {
            invalid(format!(
                "{what} must be an array of numbers: {}",
                e.value(py)
            ))
        })?;
    let arr = arr.cast_into::<PyArrayDyn<f64>>().map_err(PyErr::from)?;
    let ro = arr.readonly();
    let shape = ro.shape().to_vec();
    let values = ro
        .as_slice()
        .map_err(|e| invalid(format!("{what}: {e}")))?
        .to_vec();
    Ok((values, shape))
}

/// An array-like of whole numbers as int64 values and shape, or `None` if
/// its dtype is not an integer type.
pub fn integers(obj: &Bound<'_, PyAny>) -> PyResult<Option<(Vec<i64>, Vec<usize>)>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj,))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if kind != "i" && kind != "u" {
        return Ok(None);
    }
    // uint64 values above i64::MAX would wrap to negatives in int64.
    if kind == "u" && arr.getattr("size")?.extract::<usize>()? > 0 {
        let max: u64 = arr.call_method0("max")?.extract()?;
        if max > i64::MAX as u64 {
            return Err(invalid(format!(
                "index {max} is far beyond any state or action"
            )));
        }
    }
    let arr = np.call_method1("ascontiguousarray", (arr, "int64"))?;
    let arr = arr.cast_into::<PyArrayDyn<i64>>().map_err(PyErr::from)?;
    let ro = arr.readonly();
    let shape = ro.shape().to_vec();
    let values = ro.as_slice().map_err(|e| invalid(e.to_string()))?.to_vec();
    Ok(Some((values, shape)))
}

/// A float vector of a given length (theta, a distribution).
pub fn vector(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let (values, shape) = floats(what, obj)?;
    if shape.len() != 1 {
        return Err(invalid(format!(
            "{what} must be a 1-D array, got shape {shape:?}"
        )));
    }
    Ok(values)
}

/// Whole numbers as indices: each must be non-negative.
pub fn indices(what: &str, values: &[i64]) -> PyResult<Vec<usize>> {
    values
        .iter()
        .map(|&v| {
            usize::try_from(v).map_err(|_| {
                invalid(format!(
                    "{what} holds {v}, which is not a state or action index"
                ))
            })
        })
        .collect()
}

/// A whole-number argument as the caller gave it: any Python int, or
/// anything with `__index__` (numpy's integers), however large, or what
/// else was passed. [`count`] and [`seed`] range-check it against the
/// option it sets, so a huge, negative or wrong value is the package's
/// error naming the keyword, never an `OverflowError` or a `TypeError`.
#[derive(Clone, Debug, PartialEq)]
pub enum Whole {
    /// A whole number within i128.
    Int(i128),
    /// A whole number beyond i128: whether it is negative, and how it
    /// reads (its digits, or its size where Python would refuse to write
    /// that many).
    Huge(bool, String),
    /// Not a whole number: its repr and type.
    Other(String),
}

impl<'a, 'py> FromPyObject<'a, 'py> for Whole {
    type Error = PyErr;

    fn extract(obj: pyo3::Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Ok(v) = obj.extract::<i64>() {
            return Ok(Whole::Int(v.into()));
        }
        let py = obj.py();
        let index = py.import("operator")?.getattr("index")?;
        let Ok(int) = index.call1((obj,)) else {
            let repr = obj.repr().map_or_else(|_| "?".into(), |r| r.to_string());
            let kind = obj
                .get_type()
                .name()
                .map_or_else(|_| "?".into(), |n| n.to_string());
            return Ok(Whole::Other(format!("{repr} ({kind})")));
        };
        Ok(match int.extract::<i128>() {
            Ok(v) => Whole::Int(v),
            Err(_) => {
                let negative = int.lt(0)?;
                let bits: u64 = int.call_method0("bit_length")?.extract()?;
                let text = match bits {
                    0..=4096 => int.str()?.to_string(),
                    _ => format!("an int of {bits} bits"),
                };
                Whole::Huge(negative, text)
            }
        })
    }
}

impl From<&Whole> for Whole {
    fn from(v: &Whole) -> Self {
        v.clone()
    }
}

impl From<i64> for Whole {
    fn from(v: i64) -> Self {
        Whole::Int(v.into())
    }
}

/// A keyword argument as the caller gave it: a `T`, or what else was
/// passed (its repr and type), refused by [`Given::value`] with the
/// package's error naming the keyword rather than pyo3's `TypeError`.
#[derive(Clone, Debug)]
pub enum Given<T> {
    /// The value, of the type asked for.
    Value(T),
    /// Something else: its repr and type.
    Other(String),
}

impl<'a, 'py, T: FromPyObject<'a, 'py>> FromPyObject<'a, 'py> for Given<T> {
    type Error = PyErr;

    fn extract(obj: pyo3::Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        Ok(match obj.extract::<T>() {
            Ok(v) => Given::Value(v),
            Err(_) => {
                let repr = obj.repr().map_or_else(|_| "?".into(), |r| r.to_string());
                let kind = obj
                    .get_type()
                    .name()
                    .map_or_else(|_| "?".into(), |n| n.to_string());
                Given::Other(format!("{repr} ({kind})"))
            }
        })
    }
}

impl<T> Given<T> {
    /// The value, or the package's error: `what` must be `expected`.
    pub fn value(self, what: &str, expected: &str) -> PyResult<T> {
        match self {
            Given::Value(v) => Ok(v),
            Given::Other(text) => Err(bad_value(what, expected, text)),
        }
    }
}

/// As [`Given::value`], for an optional argument.
pub fn given<T>(what: &str, expected: &str, v: Option<Given<T>>) -> PyResult<Option<T>> {
    v.map(|v| v.value(what, expected)).transpose()
}

/// A real-valued keyword: a number (an int is read as one), or the
/// package's error naming the keyword; a keyword that is one of the
/// library's options is checked against its declared range
/// ([`rlsp::options::schema`]).
pub fn real(what: &str, v: Option<Given<f64>>) -> PyResult<Option<f64>> {
    use rlsp::options::schema::{self, Kind};
    let declared = rlsp::Opt::from_name(what)
        .filter(|&o| matches!(schema::declaration(o).kind, Kind::Number(_)));
    let expected = declared.map_or_else(|| "a number".to_string(), schema::expected);
    match (v, declared) {
        (None, _) => Ok(None),
        (Some(Given::Other(text)), _) => {
            Err(bad_value(what, &format!("a number ({expected})"), text))
        }
        (Some(Given::Value(x)), Some(opt)) => {
            schema::check_number(opt, x).map(Some).map_err(lib_error)
        }
        (Some(Given::Value(x)), None) => Ok(Some(x)),
    }
}

/// The error for `what` (a keyword) that must be `expected`, got `got`: the
/// library's [`rlsp::CoreError::BadOption`] where `what` is one of its
/// options (so `err.option` names it), else the same words.
pub fn bad_value(what: &str, expected: &str, got: impl std::fmt::Display) -> PyErr {
    match rlsp::Opt::from_name(what) {
        Some(opt) => lib_error(rlsp::options::invalid(opt, expected, got)),
        None => invalid(format!("{what} must be {expected}, got {got}")),
    }
}

/// A whole-number argument that must not be negative (a state, a horizon,
/// a count, a seed) and fits in 64 bits; a keyword that is one of the
/// library's options is checked against its declared range
/// ([`rlsp::options::schema`]), so that `err.option` names it.
pub fn count(what: &str, v: impl Into<Whole>) -> PyResult<usize> {
    use rlsp::options::schema::{self, Kind};
    let declared = rlsp::Opt::from_name(what)
        .filter(|&o| matches!(schema::declaration(o).kind, Kind::Count { .. }));
    let v = v.into();
    if let Some(opt) = declared {
        return match v {
            Whole::Int(i) => schema::check_count(opt, i).map_err(lib_error),
            Whole::Huge(_, text) => Err(bad_value(what, &schema::expected(opt), text)),
            Whole::Other(text) => Err(bad_value(what, &schema::expected(opt), text)),
        };
    }
    whole(what, v)
}

/// A non-negative whole number below 2**64 that is not an option's value
/// (a result's count rebuilt by unpickling, a state): no declared range
/// applies, whatever the name.
pub fn whole(what: &str, v: impl Into<Whole>) -> PyResult<usize> {
    match v.into() {
        Whole::Int(i) => usize::try_from(i).map_err(|_| {
            let expected = match i < 0 {
                true => "a non-negative whole number",
                false => "a whole number below 2**64",
            };
            bad_value(what, expected, i)
        }),
        Whole::Huge(false, text) => Err(bad_value(what, "a whole number below 2**64", text)),
        Whole::Huge(true, text) => Err(bad_value(what, "a non-negative whole number", text)),
        Whole::Other(text) => Err(bad_value(what, "a non-negative whole number", text)),
    }
}

/// As [`count`], for an optional argument.
pub fn count_opt<W: Into<Whole>>(what: &str, v: Option<W>) -> PyResult<Option<usize>> {
    v.map(|v| count(what, v)).transpose()
}

/// A seed: any non-negative whole number below 2**64.
pub fn seed(what: &str, v: impl Into<Whole>) -> PyResult<u64> {
    Ok(count(what, v)? as u64)
}

/// A flat vector as a numpy array of the given shape.
pub fn array<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let flat = PyArray1::from_vec(py, values);
    Ok(flat.reshape(shape.to_vec())?.into_any())
}

/// A flat vector of indices as an int64 numpy array.
pub fn index_array<'py>(py: Python<'py>, values: &[usize]) -> Bound<'py, PyArray1<i64>> {
    PyArray1::from_vec(py, values.iter().map(|&v| v as i64).collect())
}

/// A path keyword (`log=`, `answer_log=`): a str or an `os.PathLike`.
///
/// # Errors
/// `InvalidInputError` naming `what` for anything else.
pub fn path_opt(what: &str, v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<std::path::PathBuf>> {
    let Some(v) = v else { return Ok(None) };
    let py = v.py();
    let path_like = py.import("os")?.getattr("PathLike")?;
    if v.is_instance(&path_like)? || v.is_instance_of::<pyo3::types::PyString>() {
        let text: std::path::PathBuf = py.import("os")?.call_method1("fspath", (v,))?.extract()?;
        return Ok(Some(text));
    }
    let kind = v
        .get_type()
        .name()
        .map_or_else(|_| "?".to_string(), |n| n.to_string());
    Err(bad_value(
        what,
        "a path (str or os.PathLike)",
        format!("a {kind}"),
    ))
}
