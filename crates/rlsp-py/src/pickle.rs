//! Pickling of the result classes, so that a result can come back from a
//! `multiprocessing`, Dask or Ray worker: `__reduce__` hands pickle the
//! class and its fields in declaration order, and the class's constructor
//! takes them back in that order.

/// Makes a frozen result class picklable. Lists every field with its type,
/// in declaration order; the generated `__new__` is what unpickling calls
/// (results are made by `Problem`'s methods, not by users).
macro_rules! picklable {
    ($ty:ident { $($field:ident : $t:ty),* $(,)? }) => {
        #[pyo3::pymethods]
        impl $ty {
            /// Rebuilds a result from its fields (what unpickling calls).
            // One argument per field, in order: that is the pickle format.
            #[allow(clippy::too_many_arguments)]
            #[new]
            #[pyo3(signature = ($($field),*))]
            fn __pickle_new(
                $($field: <$t as $crate::pickle::Field>::Given),*
            ) -> pyo3::PyResult<Self> {
                Ok(Self {
                    $($field: <$t as $crate::pickle::Field>::take(stringify!($field), $field)?),*
                })
            }

            fn __reduce__<'py>(
                slf: &pyo3::Bound<'py, Self>,
            ) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::types::PyTuple>> {
                use pyo3::IntoPyObjectExt as _;
                let py = slf.py();
                let this = slf.get();
                let fields = pyo3::types::PyTuple::new(
                    py,
                    [$((&this.$field).into_bound_py_any(py)?),*],
                )?;
                pyo3::types::PyTuple::new(py, [slf.get_type().into_any(), fields.into_any()])
            }
        }
    };
}

pub(crate) use picklable;

/// How a result's constructor takes one field back: as it is, or, for the
/// unsigned counts, as any Python int range-checked here (so a bad value
/// is `InvalidInputError` naming the field, never an `OverflowError`). A
/// count is checked as a count only ([`crate::convert::whole`]), not
/// against the range of an option that shares its name: a run's `steps`
/// may be 0 where the `steps=` option may not.
pub(crate) trait Field: Sized {
    /// What the constructor accepts.
    type Given;
    /// The field from what was given.
    fn take(name: &str, given: Self::Given) -> pyo3::PyResult<Self>;
}

macro_rules! as_given {
    ($($t:ty),*) => {$(
        impl Field for $t {
            type Given = $t;
            fn take(_: &str, given: $t) -> pyo3::PyResult<Self> {
                Ok(given)
            }
        }
    )*};
}

as_given!(
    f64,
    bool,
    String,
    Option<f64>,
    Option<bool>,
    Option<String>,
    Vec<f64>,
    Vec<String>,
    Option<pyo3::Py<pyo3::PyAny>>
);

impl<T> Field for pyo3::Py<T> {
    type Given = pyo3::Py<T>;
    fn take(_: &str, given: Self) -> pyo3::PyResult<Self> {
        Ok(given)
    }
}

impl<T> Field for Vec<pyo3::Py<T>> {
    type Given = Vec<pyo3::Py<T>>;
    fn take(_: &str, given: Self) -> pyo3::PyResult<Self> {
        Ok(given)
    }
}

impl Field for usize {
    type Given = crate::convert::Whole;
    fn take(name: &str, given: Self::Given) -> pyo3::PyResult<Self> {
        crate::convert::whole(name, given)
    }
}

impl Field for u64 {
    type Given = crate::convert::Whole;
    fn take(name: &str, given: Self::Given) -> pyo3::PyResult<Self> {
        Ok(crate::convert::whole(name, given)? as u64)
    }
}

impl Field for Option<usize> {
    type Given = Option<crate::convert::Whole>;
    fn take(name: &str, given: Self::Given) -> pyo3::PyResult<Self> {
        given.map(|w| crate::convert::whole(name, w)).transpose()
    }
}

impl Field for Vec<usize> {
    type Given = Vec<crate::convert::Whole>;
    fn take(name: &str, given: Self::Given) -> pyo3::PyResult<Self> {
        given
            .into_iter()
            .map(|w| crate::convert::whole(name, w))
            .collect()
    }
}
