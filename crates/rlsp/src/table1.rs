//! Table 1: every problem scored by every method (PAPER.md section 8).

use crate::error::Result;
use crate::evaluation::{evaluate, EvaluationParams, Method};
use crate::problems::{Problem, PROBLEM_NAMES};
use rayon::prelude::*;

/// One cell of Table 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Problem name.
    pub problem: &'static str,
    /// Method name.
    pub method: &'static str,
    /// The score (1.0 = as good as knowing the true reward).
    pub score: f64,
}

/// Scores every built-in problem with every method of Table 1, in table
/// order (problems as [`PROBLEM_NAMES`], methods as [`Method::table1`]).
///
/// Cells run in parallel; each is deterministic (RLSP's random start is
/// seeded), so the table does not depend on the thread count.
///
/// # Errors
/// Any evaluation error (none are expected on the built-in problems).
pub fn table1() -> Result<Vec<Cell>> {
    let params = EvaluationParams::default();
    let problems = PROBLEM_NAMES
        .par_iter()
        .map(|name| Problem::by_name(name))
        .collect::<Result<Vec<_>>>()?;
    let jobs: Vec<(usize, Method)> = (0..problems.len())
        .flat_map(|i| Method::table1().into_iter().map(move |m| (i, m)))
        .collect();
    jobs.par_iter()
        .map(|(i, method)| {
            let e = evaluate(&problems[*i], method, &params)?;
            Ok(Cell {
                problem: PROBLEM_NAMES[*i],
                method: method.name(),
                score: e.score,
            })
        })
        .collect()
}
