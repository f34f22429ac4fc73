//! Table 1: every problem scored by every method (PAPER.md section 8).

use crate::error::Result;
use crate::evaluation::{evaluate, EvaluationParams, Method};
use crate::problems::{Problem, PROBLEM_NAMES};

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
/// # Errors
/// Any evaluation error (none are expected on the built-in problems).
pub fn table1() -> Result<Vec<Cell>> {
    let params = EvaluationParams::default();
    let mut cells = Vec::new();
    for name in PROBLEM_NAMES {
        let problem = Problem::by_name(name)?;
        for method in Method::table1() {
            let e = evaluate(&problem, &method, &params)?;
            cells.push(Cell {
                problem: name,
                method: method.name(),
                score: e.score,
            });
        }
    }
    Ok(cells)
}
