//! Table 1: every problem scored by every method (docs/model.md section 8).

use crate::error::Result;
use crate::evaluation::{evaluate_temperatures, EvaluationParams, Method};
use crate::problems::{Problem, PROBLEM_NAMES};
use rayon::prelude::*;

/// One score of Table 1: a problem scored by a method.
#[derive(Clone, Debug, PartialEq)]
pub struct Score {
    /// Problem name.
    pub problem: &'static str,
    /// Method name.
    pub method: &'static str,
    /// The score (1.0 = as good as knowing the true reward).
    pub score: f64,
}

/// Scores every built-in problem with every method of Table 1, in table
/// order (problems as [`PROBLEM_NAMES`], methods as [`crate::evaluation::Method::table1`]),
/// each with the default evaluation, the robot planning hard.
///
/// Cells run in parallel; each is deterministic (RLSP's random start is
/// seeded), so the table does not depend on the thread count.
///
/// # Errors
/// Any evaluation error (none are expected on the built-in problems).
pub fn table1() -> Result<Vec<Score>> {
    table1_of(&Method::table1())
}

/// [`table1`] with other columns: every built-in problem scored by each of
/// `methods`, problem by problem and in the order given (for instance
/// [`Method::all`], the paper's four and AUP).
///
/// # Errors
/// Any evaluation error.
pub fn table1_of(methods: &[Method]) -> Result<Vec<Score>> {
    // The caller's memory budget holds in every worker.
    let scope = crate::memory::Scope::current();
    let problems = PROBLEM_NAMES
        .par_iter()
        .map(|name| scope.run(|| Problem::by_name(name)))
        .collect::<Result<Vec<_>>>()?;
    let cells: Vec<(usize, &Method)> = (0..PROBLEM_NAMES.len())
        .flat_map(|i| methods.iter().map(move |m| (i, m)))
        .collect();
    cells
        .par_iter()
        .map(|&(i, method)| {
            scope.run(|| {
                let scored = evaluate_temperatures(
                    &problems[i],
                    method,
                    &EvaluationParams::default(),
                    &[0.0],
                )?;
                Ok(Score {
                    problem: PROBLEM_NAMES[i],
                    method: method.name(),
                    score: scored[0].score,
                })
            })
        })
        .collect()
}

/// The methods Table 1 scores unless told otherwise: the paper's four.
pub const DEFAULT_METHODS: &str = "spec,deviation,reachability,rlsp";

/// The methods `names` names (`["spec", "rlsp"]`), in table order, each at
/// most once, at least one.
///
/// # Errors
/// [`crate::CoreError::BadOption`] on [`crate::Opt::Methods`] for an
/// unknown or repeated method, or none.
pub fn methods_named<S: AsRef<str>>(names: &[S]) -> Result<Vec<Method>> {
    use crate::error::invalid;
    use crate::Opt;
    let known = crate::evaluation::METHOD_NAMES;
    let mut chosen = [false; crate::evaluation::METHOD_NAMES.len()];
    for name in names.iter().map(|n| n.as_ref().trim()) {
        let Some(i) = known.iter().position(|&m| m == name) else {
            let expected = format!("a subset of {}", known.join(","));
            return Err(invalid(Opt::Methods, expected, format!("`{name}`")).into());
        };
        if chosen[i] {
            return Err(invalid(
                Opt::Methods,
                "a list naming each method at most once",
                format!("`{name}` twice"),
            )
            .into());
        }
        chosen[i] = true;
    }
    if names.is_empty() {
        return Err(invalid(Opt::Methods, "at least one method", "none").into());
    }
    Ok(known
        .iter()
        .zip(chosen)
        .filter(|(_, c)| *c)
        .filter_map(|(name, _)| Method::by_name(name))
        .collect())
}

/// [`methods_named`] for a comma-separated list (`spec,rlsp`).
///
/// # Errors
/// As [`methods_named`].
pub fn methods_listed(list: &str) -> Result<Vec<Method>> {
    methods_named(&list.split(',').collect::<Vec<_>>())
}
