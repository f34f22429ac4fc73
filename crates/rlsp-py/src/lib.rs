//! The `rlsp` Python package's native module, `rlsp._rlsp`: thin wrappers
//! that convert numpy and scipy values, release the GIL, and call the `rlsp`
//! library. Every algorithm lives in the library.

mod ask_results;
mod conflict_results;
mod convert;
mod joint;
mod mdp;
mod memory;
mod options;
mod pickle;
mod posterior_results;
mod problem;
mod progress;
mod results;
mod room_map;

use convert::OrRaise;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Table 1 of the paper: every built-in problem scored by every method, as
/// the rows of ``rlsp table1 --json`` (dicts with ``problem``, ``method``
/// and ``score``). ``methods``: a list of names among "spec", "deviation",
/// "reachability", "aup" and "rlsp" (default: the paper's four); the rows
/// follow that canonical order whatever the list's order, as
/// ``rlsp table1 --methods`` does.
#[pyfunction]
#[pyo3(signature = (methods=None))]
fn table1(
    py: Python<'_>,
    methods: Option<convert::Given<Vec<String>>>,
) -> PyResult<Vec<Bound<'_, PyDict>>> {
    let methods = match convert::given("methods", "a list of method names", methods)? {
        None => rlsp::evaluation::Method::table1().to_vec(),
        Some(names) => rlsp::table1::methods_named(&names).or_raise()?,
    };
    let cells = py.detach(|| rlsp::table1::table1_of(&methods)).or_raise()?;
    cells
        .iter()
        .map(|c| {
            let row = PyDict::new(py);
            row.set_item("problem", c.problem)?;
            row.set_item("method", c.method)?;
            row.set_item("score", c.score)?;
            Ok(row)
        })
        .collect()
}

/// The library's default of every option, in words, by keyword name
/// (``rlsp.defaults()["learning_rate"] == "0.1"``): what an argument left
/// at None means.
#[pyfunction]
fn defaults(py: Python<'_>) -> PyResult<Bound<'_, pyo3::types::PyDict>> {
    let out = pyo3::types::PyDict::new(py);
    for opt in rlsp::Opt::ALL {
        if let Some(text) = rlsp::options::default_text(opt) {
            out.set_item(opt.name(), text)?;
        }
    }
    Ok(out)
}

/// Every option of the library as it is declared once for every front end
/// (``rlsp::options::schema``): a list of dicts with ``name`` (the
/// keyword), ``kind`` ("count", "number", "choice" or "text"),
/// ``expected`` (its range or values, in words), ``choices`` (for a
/// choice), ``default`` (in words, or None), ``help``, ``value_name`` and
/// ``low``, ``high`` and ``open`` (a count's least and greatest value, a
/// real's bounds and whether each is open), ``commands`` (the commands
/// that take it: "infer", "evaluate", ...) and
/// ``command_defaults`` (a command's own default where it differs).
#[pyfunction]
#[pyo3(name = "options")]
fn option_schema(py: Python<'_>) -> PyResult<Vec<Bound<'_, pyo3::types::PyDict>>> {
    use rlsp::options::schema::{self, Command, Kind};
    schema::DECLARATIONS
        .iter()
        .map(|d| {
            let out = pyo3::types::PyDict::new(py);
            out.set_item("name", d.opt.name())?;
            let kind = match d.kind {
                Kind::Count { .. } => "count",
                Kind::Number(_) => "number",
                Kind::Choice(_) => "choice",
                Kind::Text => "text",
                Kind::Switch => "switch",
            };
            out.set_item("kind", kind)?;
            out.set_item("expected", schema::expected(d.opt))?;
            let choices = match d.kind {
                Kind::Choice(names) => Some(names()),
                _ => None,
            };
            out.set_item("choices", choices)?;
            // The static range, for a program to probe: a count's least and
            // greatest value; a real's bounds and whether each is open.
            let (low, high, open) = match d.kind {
                Kind::Count { min, max } => (Some(min as f64), Some(max as f64), None),
                Kind::Number(r) => match r {
                    schema::Range::Finite => (None, None, None),
                    schema::Range::Positive => (Some(0.0), None, Some((true, true))),
                    schema::Range::NonNegative => (Some(0.0), None, Some((false, true))),
                    schema::Range::Open(lo, hi) => (Some(lo), Some(hi), Some((true, true))),
                    schema::Range::LeftOpen(lo, hi) => (Some(lo), Some(hi), Some((true, false))),
                },
                _ => (None, None, None),
            };
            out.set_item("low", low)?;
            out.set_item("high", high)?;
            out.set_item("open", open)?;
            out.set_item("default", rlsp::options::default_text(d.opt))?;
            out.set_item("help", d.help)?;
            out.set_item("value_name", d.value_name)?;
            let commands: Vec<&str> = Command::ALL
                .iter()
                .filter(|c| c.options().contains(&d.opt))
                .map(|c| c.name())
                .collect();
            out.set_item("commands", &commands)?;
            // Where a command's default differs from the option's (the
            // conflict report reads NUTS draws by default).
            let own = pyo3::types::PyDict::new(py);
            for c in Command::ALL {
                let text = c.default_text(d.opt);
                if commands.contains(&c.name()) && text != rlsp::options::default_text(d.opt) {
                    own.set_item(c.name(), text)?;
                }
            }
            out.set_item("command_defaults", own)?;
            Ok(out)
        })
        .collect()
}

/// Every named choice's values, by keyword name (``rlsp.choices()["inference"]
/// == ["gradient-ascent", "sampling", "nuts", "laplace"]``): the one
/// vocabulary of the library, the command line and this package.
#[pyfunction]
fn choices(py: Python<'_>) -> PyResult<Bound<'_, pyo3::types::PyDict>> {
    use rlsp::options::{
        AuxiliaryKind, Choice, CombineKind, ConflictInference, InferenceKind, InitKind, MethodKind,
        StartKind,
    };
    fn names<T: Choice>() -> Vec<&'static str> {
        T::VALUES.iter().map(|(n, _)| *n).collect()
    }
    let out = pyo3::types::PyDict::new(py);
    out.set_item("method", names::<MethodKind>())?;
    out.set_item("inference", names::<InferenceKind>())?;
    out.set_item("acquisition", names::<rlsp::queries::Acquisition>())?;
    out.set_item("questions", names::<rlsp::queries::QuestionKinds>())?;
    out.set_item("combine", names::<CombineKind>())?;
    out.set_item("init", names::<InitKind>())?;
    out.set_item("prior", names::<rlsp::inference::PriorFamily>())?;
    out.set_item("task_prior", names::<rlsp::evaluation::TaskPriorFamily>())?;
    out.set_item("start", names::<StartKind>())?;
    out.set_item("baseline", names::<rlsp::penalties::Baseline>())?;
    out.set_item("auxiliary", names::<AuxiliaryKind>())?;
    out.set_item("conflict_method", names::<ConflictInference>())?;
    Ok(out)
}

#[pymodule]
fn _rlsp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(defaults, m)?)?;
    m.add_function(wrap_pyfunction!(choices, m)?)?;
    m.add_function(wrap_pyfunction!(option_schema, m)?)?;
    m.add_class::<mdp::PyTabularMdp>()?;
    m.add_class::<problem::PyProblem>()?;
    m.add_class::<joint::PyJointProblem>()?;
    m.add_class::<joint::JointInference>()?;
    m.add_class::<ask_results::AskResult>()?;
    m.add_class::<ask_results::AskRound>()?;
    m.add_class::<results::InferenceResult>()?;
    m.add_class::<results::PosteriorSamples>()?;
    m.add_class::<results::Evaluation>()?;
    m.add_class::<posterior_results::NutsSamples>()?;
    m.add_class::<posterior_results::LaplaceApproximation>()?;
    m.add_class::<conflict_results::ConflictReport>()?;
    m.add_class::<conflict_results::FeatureConflict>()?;
    m.add_class::<conflict_results::PlanCheck>()?;
    m.add_function(wrap_pyfunction!(table1, m)?)?;
    m.add_function(wrap_pyfunction!(memory::set_max_memory, m)?)?;
    m.add_function(wrap_pyfunction!(memory::max_memory, m)?)?;
    m.add_class::<memory::MemoryBudget>()?;
    m.add_function(wrap_pyfunction!(mdp::_mdp_from_rows, m)?)?;
    m.add_function(wrap_pyfunction!(problem::_problem_by_name, m)?)?;
    m.add_function(wrap_pyfunction!(problem::_bench_gradient, m)?)?;
    m.add_function(wrap_pyfunction!(problem::_problem_from_text, m)?)?;
    m.add_function(wrap_pyfunction!(room_map::_room_map, m)?)?;
    m.add("PROBLEM_NAMES", rlsp::PROBLEM_NAMES.to_vec())?;
    m.add("JOINT_STEPS", rlsp::evaluation::JOINT_STEPS)?;
    m.add("FAMILY_PATTERNS", rlsp::FAMILY_PATTERNS.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
