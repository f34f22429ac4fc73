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
            fn __pickle_new($($field: $t),*) -> Self {
                Self { $($field),* }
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
