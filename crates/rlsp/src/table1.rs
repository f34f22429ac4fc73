//! Table 1: every problem scored by every method (docs/model.md section 8).

use crate::error::Result;
use crate::evaluation::Method;
use crate::experiments::{self, Scale};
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

/// The name this type had; [`experiments::Cell`] is the experiments'
/// cell and `envs::grid::Cell` a grid's.
#[deprecated(note = "renamed `Score`")]
pub type Cell = Score;

/// Scores every built-in problem with every method of Table 1, in table
/// order (problems as [`PROBLEM_NAMES`], methods as [`crate::evaluation::Method::table1`]):
/// the cells of the `table1` experiment ([`experiments::cells`]), so the
/// command and `rlsp reproduce table1` compute the same thing one way.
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
    let cells = experiments::table1_cells(methods, Scale::Published);
    cells
        .par_iter()
        .map(|cell| {
            scope.run(|| {
                let i = PROBLEM_NAMES
                    .iter()
                    .position(|&n| n == cell.problem)
                    .expect("table 1 cells are built-in problems");
                let record = experiments::run_cell(cell, &problems[i])?
                    .into_iter()
                    .next()
                    .expect("one robot temperature per cell");
                Ok(Score {
                    problem: PROBLEM_NAMES[i],
                    method: cell.method.name(),
                    score: record.score,
                })
            })
        })
        .collect()
}
