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

/// The methods a comma-separated `list` names (`spec,rlsp`), in table
/// order, each at most once; `flag` names the option in the message.
///
/// # Errors
/// An unknown or repeated method, as one line naming `flag`.
pub fn methods_named(flag: &str, list: &str) -> std::result::Result<Vec<Method>, String> {
    let names = crate::evaluation::METHOD_NAMES;
    let mut chosen = [false; crate::evaluation::METHOD_NAMES.len()];
    for name in list.split(',').map(str::trim) {
        let Some(i) = names.iter().position(|&m| m == name) else {
            return Err(format!(
                "{flag}: unknown method `{name}`; give a comma-separated subset of {}",
                names.join(",")
            ));
        };
        if chosen[i] {
            return Err(format!("{flag}: `{name}` is listed twice"));
        }
        chosen[i] = true;
    }
    Ok(names
        .iter()
        .zip(chosen)
        .filter(|(_, c)| *c)
        .filter_map(|(name, _)| Method::by_name(name))
        .collect())
}
