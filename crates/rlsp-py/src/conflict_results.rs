//! The conflict report (``Problem.conflicts``) as typed results: one
//! ``FeatureConflict`` per feature and the ``PlanCheck``, each pickling
//! like the other results. ``report["plan"]``-style indexing still reads
//! the dict of ``rlsp conflicts --json`` (``to_dict``), as it did when the
//! report was a dict.

use crate::pickle::picklable;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rlsp::evaluation::ConflictReport as LibReport;

/// One feature's verdict: theta_Alice's marginal posterior against
/// theta_spec.
#[pyclass(module = "rlsp", frozen, get_all)]
pub struct FeatureConflict {
    /// The feature's name.
    pub feature: String,
    /// theta_spec's weight on it.
    pub theta_spec: f64,
    /// Posterior mean of theta_Alice's weight.
    pub mean: f64,
    /// Posterior standard deviation.
    pub std: f64,
    /// Lower end of the central ``confidence`` interval.
    pub lower: f64,
    /// Upper end of that interval.
    pub upper: f64,
    /// Posterior probability of the sign opposite theta_spec's (None where
    /// theta_spec's weight is 0).
    pub p_opposite: Option<f64>,
    /// "conflict", "agrees", "learned" or "uncertain".
    pub verdict: String,
}

/// What the posterior's uncertainty does to the robot's plan.
#[pyclass(module = "rlsp", frozen, get_all)]
pub struct PlanCheck {
    /// Posterior draws replanned for.
    pub samples: usize,
    /// Fraction of draws for which the robot's plan stays optimal.
    pub stays_optimal: f64,
    /// Mean regret of the plan over the draws.
    pub expected_regret: f64,
    /// Mean regret when only each feature varies, ``[F]``.
    pub regret_by_feature: Vec<f64>,
    /// The feature whose uncertainty changes the plan most (None: none).
    pub most_plan_changing: Option<String>,
}

/// Which of Alice's inferred preferences conflict with theta_spec, agree,
/// are learned where it is 0, or are uncertain, and the plan check.
#[pyclass(module = "rlsp", frozen, get_all)]
pub struct ConflictReport {
    /// The probability a verdict needs.
    pub confidence: f64,
    /// One verdict per feature, in feature order.
    pub features: Vec<Py<FeatureConflict>>,
    /// The plan check.
    pub plan: Py<PlanCheck>,
}

impl ConflictReport {
    pub fn new(py: Python<'_>, r: &LibReport, names: &[String]) -> PyResult<Self> {
        let features = r
            .features
            .iter()
            .map(|f| {
                Py::new(
                    py,
                    FeatureConflict {
                        feature: f.feature.clone(),
                        theta_spec: f.theta_spec,
                        mean: f.mean,
                        std: f.std,
                        lower: f.lower,
                        upper: f.upper,
                        p_opposite: f.p_opposite,
                        verdict: f.verdict.name().to_string(),
                    },
                )
            })
            .collect::<PyResult<_>>()?;
        let plan = Py::new(
            py,
            PlanCheck {
                samples: r.plan.samples,
                stays_optimal: r.plan.stays_optimal,
                expected_regret: r.plan.expected_regret,
                regret_by_feature: r.plan.regret_by_feature.clone(),
                most_plan_changing: r.plan.most_plan_changing.map(|f| names[f].clone()),
            },
        )?;
        Ok(Self {
            confidence: r.confidence,
            features,
            plan,
        })
    }
}

#[pymethods]
impl FeatureConflict {
    fn __repr__(&self) -> String {
        format!(
            "FeatureConflict(feature={:?}, verdict={:?}, mean={:.4}, theta_spec={})",
            self.feature, self.verdict, self.mean, self.theta_spec
        )
    }

    /// The dict of ``rlsp conflicts --json``'s ``features`` entries.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("feature", &self.feature)?;
        d.set_item("theta_spec", self.theta_spec)?;
        d.set_item("mean", self.mean)?;
        d.set_item("std", self.std)?;
        d.set_item("lower", self.lower)?;
        d.set_item("upper", self.upper)?;
        d.set_item("p_opposite", self.p_opposite)?;
        d.set_item("verdict", &self.verdict)?;
        Ok(d)
    }
}

#[pymethods]
impl PlanCheck {
    fn __repr__(&self) -> String {
        format!(
            "PlanCheck(stays_optimal={:.4}, expected_regret={:.4}, most_plan_changing={:?})",
            self.stays_optimal, self.expected_regret, self.most_plan_changing
        )
    }

    /// The dict of ``rlsp conflicts --json``'s ``plan``.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("samples", self.samples)?;
        d.set_item("stays_optimal", self.stays_optimal)?;
        d.set_item("expected_regret", self.expected_regret)?;
        d.set_item("regret_by_feature", self.regret_by_feature.clone())?;
        d.set_item("most_plan_changing", self.most_plan_changing.clone())?;
        Ok(d)
    }
}

#[pymethods]
impl ConflictReport {
    fn __repr__(&self, py: Python<'_>) -> String {
        let verdicts: Vec<String> = self
            .features
            .iter()
            .map(|f| {
                let f = f.borrow(py);
                format!("{}: {}", f.feature, f.verdict)
            })
            .collect();
        format!(
            "ConflictReport(confidence={}, {})",
            self.confidence,
            verdicts.join(", ")
        )
    }

    /// The dict of ``rlsp conflicts --json`` (``confidence``, ``features``,
    /// ``plan``).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for key in ["confidence", "features", "plan"] {
            d.set_item(key, self.__getitem__(py, key)?)?;
        }
        Ok(d)
    }

    /// ``report["plan"]`` and the other keys of ``to_dict``, as when the
    /// report was that dict.
    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        use pyo3::IntoPyObjectExt as _;
        match key {
            "confidence" => self.confidence.into_bound_py_any(py),
            "features" => {
                let features = PyList::empty(py);
                for f in &self.features {
                    features.append(f.borrow(py).to_dict(py)?)?;
                }
                Ok(features.into_any())
            }
            "plan" => Ok(self.plan.borrow(py).to_dict(py)?.into_any()),
            _ => Err(pyo3::exceptions::PyKeyError::new_err(key.to_string())),
        }
    }
}

picklable!(FeatureConflict {
    feature: String,
    theta_spec: f64,
    mean: f64,
    std: f64,
    lower: f64,
    upper: f64,
    p_opposite: Option<f64>,
    verdict: String,
});

picklable!(PlanCheck {
    samples: usize,
    stays_optimal: f64,
    expected_regret: f64,
    regret_by_feature: Vec<f64>,
    most_plan_changing: Option<String>,
});

picklable!(ConflictReport {
    confidence: f64,
    features: Vec<Py<FeatureConflict>>,
    plan: Py<PlanCheck>,
});
