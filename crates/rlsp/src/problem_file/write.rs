//! Problem files written from problems, the inverse of [`super::parse`]:
//! [`to_toml`] gives the text of a file that builds exactly the same
//! problem (states and their numbering, transitions, features, s_{-T}, s_0,
//! thetas, horizon, temperature), so a user can start a new problem from a
//! paper one. [`maps`] draws states with the same legend.
//!
//! Not every problem has a file. The format numbers vases, trees and
//! batteries in reading order, draws tracks as arrows between neighbouring
//! cells, numbers at most ten goals, holds one known start or a uniform
//! one, requires theta_true, and has the size limits of
//! `docs/problem-files.md`; a problem outside these gets a [`WriteError`]
//! saying which.

mod maps;

use crate::inference::Initial;
use crate::problem::Problem;
use std::fmt::Write as _;

/// Why a problem cannot be written as a problem file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{problem} cannot be written as a problem file: {reason}")]
pub struct WriteError {
    /// The problem's name.
    pub problem: String,
    /// What the format cannot express, in words.
    pub reason: String,
}

/// The reason alone, before the problem's name is attached.
#[derive(Debug)]
struct Unwritable(String);

impl Unwritable {
    fn of(self, p: &Problem) -> WriteError {
        WriteError {
            problem: p.name.clone(),
            reason: self.0,
        }
    }
}

/// The legend of [`maps`]' characters for an environment kind, one line,
/// or `None` for a kind without maps.
pub fn legend(kind: &str) -> Option<&'static str> {
    Some(match kind {
        "room" => "A agent, V / x intact / broken vase, c carpet, 0-9 goals, . floor",
        "train" => {
            "A agent, V / x intact / broken vase, c carpet, 0-9 goals, ^ v > < track \
             (the arrow points to the next track cell), T / t intact / broken train, . floor"
        }
        "apples" => {
            "^ v > < agent facing north / south / east / west, + carrying, @ / o tree with / \
             without an apple, B<n> basket holding n apples, . floor"
        }
        "batteries" => {
            "A agent, + carrying a battery, b / - battery present / taken, 0-9 goals, ^ v > < \
             track (the arrow points to the next track cell), T<n> train with n steps of life, \
             . floor"
        }
        _ => return None,
    })
}

/// States of `problem` drawn as problem-file maps (one row per line, the
/// legend of [`legend`]), in columns of one width across all of them, so
/// that they line up side by side; or `None` where the world has no map (a
/// user's MDP) or the legend cannot draw its layout (more than ten goals,
/// a track whose consecutive cells are not neighbours). Objects numbered
/// out of reading order are drawn, though [`to_toml`] refuses them.
///
/// # Panics
/// If a state is not a state index.
pub fn maps(problem: &Problem, states: &[usize]) -> Option<Vec<String>> {
    maps::drawer(problem).ok().map(|d| d.maps(states))
}

/// A TOML basic string: quoted, with `"`, `\` and control characters
/// escaped.
fn quoted(text: &str) -> String {
    let mut out = String::from('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A theta as an inline table of its non-zero weights by feature name.
/// `{:?}` writes the shortest text that parses back to the same f64, and
/// always as a float (`1.0`, `1e-7`), which TOML needs.
fn theta_table(names: &[String], theta: &[f64]) -> String {
    let entries: Vec<String> = names
        .iter()
        .zip(theta)
        .filter(|(_, &w)| w != 0.0)
        .map(|(n, w)| format!("{} = {w:?}", quoted(n)))
        .collect();
    if entries.is_empty() {
        "{}".to_string()
    } else {
        format!("{{ {} }}", entries.join(", "))
    }
}

/// The header lines: name, kind, horizon, temperature, goals, scalars.
fn header(p: &Problem, d: &maps::Drawer<'_>, goal_names: &[String]) -> Result<String, Unwritable> {
    if p.horizon > super::MAX_FILE_HORIZON {
        return Err(Unwritable(format!(
            "its horizon {} exceeds a file's limit of {}",
            p.horizon,
            super::MAX_FILE_HORIZON
        )));
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# {}, written by rlsp; the format is docs/problem-files.md.",
        p.name
    );
    let _ = writeln!(out, "name = {}", quoted(&p.name));
    let _ = writeln!(out, "kind = \"{}\"", d.kind);
    let _ = writeln!(out, "horizon = {}", p.horizon);
    if p.temperature != 1.0 {
        let _ = writeln!(out, "temperature = {:?}", p.temperature);
    }
    if !goal_names.is_empty() {
        let list: Vec<String> = goal_names.iter().map(|g| quoted(g)).collect();
        let _ = writeln!(out, "goals = [{}]", list.join(", "));
    }
    for line in &d.scalars {
        let _ = writeln!(out, "{line}");
    }
    Ok(out)
}

/// The maps of s_{-T} (or `start = "uniform"`) and s_0.
fn maps_text(p: &Problem, d: &maps::Drawer<'_>) -> Result<String, Unwritable> {
    let cells = d.grid.n_cells();
    if cells > super::map::MAX_CELLS {
        return Err(Unwritable(format!(
            "its {} x {} grid has {cells} cells, more than a map's limit of {}",
            d.grid.width,
            d.grid.height,
            super::map::MAX_CELLS
        )));
    }
    let mut out = String::new();
    let _ = writeln!(out, "\n# Legend: {}.", legend(d.kind).unwrap_or(""));
    let start = p.initial_state();
    let states: Vec<usize> = start.into_iter().chain([p.observed_state]).collect();
    let mut drawn = d.maps(&states);
    let observed = drawn.pop().unwrap_or_default();
    match &p.start {
        Initial::Known(_) => {
            let _ = writeln!(out, "initial = \"\"\"\n{}\"\"\"", drawn.concat());
        }
        Initial::Uniform => out.push_str("start = \"uniform\"\n"),
        Initial::Distribution(_) => {
            return Err(Unwritable(
                "its start is a distribution over states, and a file gives one known state or a uniform start".into(),
            ))
        }
    }
    let _ = writeln!(out, "observed = \"\"\"\n{observed}\"\"\"");
    Ok(out)
}

/// The text of a problem file that builds exactly `problem`, with
/// `goal_names` (empty for none) as its `goals`.
///
/// The text is parsed back before it is returned, so a problem the format
/// cannot hold within its limits is refused here rather than by the file's
/// first reader; parsing builds the world again, so this costs one more
/// build of the problem.
///
/// # Errors
/// [`WriteError`] saying what the format cannot express: a world that is
/// not a gridworld, objects not numbered in reading order, a track whose
/// consecutive cells are not neighbours, more than ten goals, a start
/// distribution, no theta_true, a size over the file limits, or goal names
/// that do not match the goals.
///
/// # Examples
/// ```
/// use rlsp::problem_file;
/// let p = rlsp::Problem::by_name("room/default").unwrap();
/// let text = problem_file::write::to_toml(&p, &[]).unwrap();
/// let back = problem_file::parse("room-default.toml", &text).unwrap().problem;
/// assert_eq!(back.observed_state, p.observed_state);
/// assert_eq!(back.theta_true, p.theta_true);
/// ```
pub fn to_toml(problem: &Problem, goal_names: &[String]) -> Result<String, WriteError> {
    let p = problem;
    let mut d = maps::drawer(p).map_err(|e| e.of(p))?;
    if let Some(why) = d.unwritable.take() {
        return Err(why.of(p));
    }
    let truth = p.theta_true.as_deref().ok_or_else(|| {
        Unwritable("it has no theta_true, which a problem file requires".into()).of(p)
    })?;
    let names = p.mdp().feature_names();
    let mut text = header(p, &d, goal_names).map_err(|e| e.of(p))?;
    text.push_str(&maps_text(p, &d).map_err(|e| e.of(p))?);
    let _ = writeln!(text, "\n[theta]");
    let _ = writeln!(text, "spec = {}", theta_table(names, &p.theta_spec));
    let _ = writeln!(text, "true = {}", theta_table(names, truth));
    check(p, &text).map_err(|e| e.of(p))?;
    Ok(text)
}

/// Parses the written text and compares what cheaply identifies the
/// problem, so that a layout the writer misjudged fails here, not later.
fn check(p: &Problem, text: &str) -> Result<(), Unwritable> {
    let back = super::parse(&p.name, text).map_err(|e| {
        let reason = match e {
            super::ProblemFileError::Invalid { reason, .. } => reason,
            other => other.to_string(),
        };
        Unwritable(format!("the file it would give is refused: {reason}"))
    })?;
    let (a, b) = (back.problem.mdp(), p.mdp());
    let same = a.n_states() == b.n_states()
        && a.n_transitions() == b.n_transitions()
        && a.feature_names() == b.feature_names()
        && back.problem.start == p.start
        && back.problem.observed_state == p.observed_state;
    if !same {
        return Err(Unwritable(
            "the file it would give builds a different MDP (an internal error of the writer)"
                .into(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests;
