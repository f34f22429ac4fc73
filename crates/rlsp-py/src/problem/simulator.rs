//! `rlsp.Problem.from_gymnasium`: a problem whose MDP was enumerated from a
//! simulator by `rlsp.simulators` (Python), which keeps the map between the
//! simulator's states and the MDP's (`TabularMdp.simulator`).

use super::PyProblem;
use pyo3::prelude::*;

#[pymethods]
impl PyProblem {
    /// A Gymnasium environment as an RLSP problem: s_0 is the
    /// environment's current state (it is left there), the MDP is
    /// ``TabularMdp.from_gymnasium``'s, Alice starts from its reset
    /// state(s) (``start="reset"``) or uniformly. ``theta_spec`` and
    /// ``theta_true`` may be dicts of feature name to weight. Keywords as
    /// ``rlsp.simulators.problem``.
    #[staticmethod]
    #[pyo3(signature = (env, features=None, **options))]
    fn from_gymnasium<'py>(
        py: Python<'py>,
        env: &Bound<'py, PyAny>,
        features: Option<&Bound<'py, PyAny>>,
        options: Option<&Bound<'py, pyo3::types::PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        crate::mdp::from_simulator(py, "problem", env, features, options)
    }
}
