//! The memory budget from Python: the process's (`set_max_memory`), one
//! `with` block's on its thread (`memory_budget`), and the size arguments
//! both take.

use crate::convert::{self, OrRaise};
use pyo3::prelude::*;

/// Bytes from an int or a size such as "100M"; None stays None.
pub(crate) fn size_arg(what: &str, size: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u64>> {
    let Some(v) = size else {
        return Ok(None);
    };
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(convert::invalid(format!(
            "{what}: give bytes, a size such as \"8G\", or None, not a bool"
        )));
    }
    if let Ok(b) = v.extract::<u64>() {
        return Ok(Some(rlsp::memory::check_budget(b).or_raise()?));
    }
    let text: String = v.extract().map_err(|_| {
        convert::invalid(format!(
            "{what}: give bytes, a size such as \"8G\", or None"
        ))
    })?;
    Ok(Some(rlsp::memory::parse_size(&text).or_raise()?))
}

/// Sets the memory budget: work estimated to need more is refused with
/// ``rlsp.MemoryBudgetError`` before it allocates. ``size``: bytes (int),
/// a size such as ``"100M"`` or ``"8G"``, or None for the machine's memory
/// (the default, read once). One budget per process, as
/// ``rlsp --max-memory``; ``memory_budget`` narrows it for a block.
#[pyfunction]
#[pyo3(signature = (size))]
pub(crate) fn set_max_memory(size: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
    rlsp::memory::set_max_memory(size_arg("max_memory", size)?).or_raise()
}

/// The memory budget set by ``set_max_memory`` in bytes, or None when it is
/// the machine's memory.
#[pyfunction]
pub(crate) fn max_memory() -> Option<u64> {
    rlsp::memory::max_memory()
}

/// ``with rlsp.memory_budget("2G"): ...``: a memory budget for the
/// computations this thread runs inside the block (other threads keep the
/// process's, ``set_max_memory``); the budget in force before is back
/// after the block, however it ends. The same as ``max_memory=`` of
/// ``Problem.evaluate`` for one call.
#[pyclass(name = "memory_budget", module = "rlsp._rlsp", unsendable)]
pub(crate) struct MemoryBudget {
    bytes: u64,
    /// The thread's budget the block replaced, while inside it.
    replaced: Option<Option<u64>>,
}

#[pymethods]
impl MemoryBudget {
    #[new]
    fn new(size: &Bound<'_, PyAny>) -> PyResult<Self> {
        let bytes = size_arg("memory_budget", Some(size))?.ok_or_else(|| {
            convert::invalid("memory_budget: give bytes or a size such as \"8G\"")
        })?;
        Ok(Self {
            bytes,
            replaced: None,
        })
    }

    fn __enter__(mut slf: PyRefMut<'_, Self>) -> PyRefMut<'_, Self> {
        let bytes = slf.bytes;
        slf.replaced = Some(rlsp::memory::set_thread_max_memory(Some(bytes)));
        slf
    }

    #[pyo3(signature = (*_exc))]
    fn __exit__(&mut self, _exc: &Bound<'_, pyo3::types::PyTuple>) -> bool {
        if let Some(replaced) = self.replaced.take() {
            rlsp::memory::set_thread_max_memory(replaced);
        }
        false
    }

    /// The block's budget in bytes.
    #[getter]
    fn bytes(&self) -> u64 {
        self.bytes
    }
}
