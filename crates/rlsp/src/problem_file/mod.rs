//! Problem files: an RLSP problem posed as TOML with ASCII maps
//! (`docs/problem-files.md` documents the format). The command line and the
//! Python package both load problems through this module.
//!
//! [`parse`] turns file text into a [`FileProblem`] or a
//! [`ProblemFileError`] naming the file, line and column; it never panics
//! and refuses, before enumerating anything, state spaces over
//! [`build::MAX_FILE_STATES`].

pub mod build;
pub mod error;
pub mod map;
pub mod minigrid;
mod observations;
mod reach;
pub mod text;
mod theta;
pub mod write;

use crate::envs::Cell;
use crate::Problem;
use build::Scalars;
pub use error::ProblemFileError;
use error::{Located, Position};
use map::Kind;
use serde::Deserialize;
use theta::{aliases, theta_vector, Theta};
use toml::Spanned;

/// The largest problem file read, in bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;
/// The longest horizon a problem file may give Alice.
pub const MAX_FILE_HORIZON: usize = 10_000;

/// A problem read from a file.
#[derive(Clone, Debug)]
pub struct FileProblem {
    /// The problem: its start is [`crate::Initial::Uniform`] where the file says
    /// `start = "uniform"`, and its temperature the file's (default 1).
    pub problem: Problem,
    /// Goal names, in goal order (`goals = [..]`), if given.
    pub goal_names: Vec<String>,
    /// Every observation of a file with `[[observation]]` blocks (then
    /// `problem` is the last of them, the robot's); `None` for a file of
    /// one observation written without blocks.
    pub joint: Option<crate::JointProblem>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTheta {
    spec: Option<Theta>,
    #[serde(rename = "true")]
    truth: Option<Theta>,
    /// The true frame of a file with `[[observation]]` blocks.
    frame: Option<Theta>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    kind: Spanned<Kind>,
    name: Option<String>,
    #[allow(dead_code)]
    description: Option<String>,
    horizon: Option<Spanned<i64>>,
    temperature: Option<Spanned<f64>>,
    start: Option<Spanned<String>>,
    initial: Option<Spanned<String>>,
    observed: Option<Spanned<String>>,
    observation: Option<Vec<Spanned<observations::RawObservation>>>,
    goals: Option<Spanned<Vec<String>>>,
    track_start: Option<Spanned<Vec<i64>>>,
    capacity: Option<Spanned<i64>>,
    regrowth: Option<Spanned<f64>>,
    life: Option<Spanned<i64>>,
    cell_features: Option<Spanned<bool>>,
    theta: Option<Spanned<RawTheta>>,
}

/// Reads a problem file's text, at most [`MAX_FILE_BYTES`] of it (so a
/// device or a pipe that never ends cannot exhaust memory).
///
/// # Errors
/// [`ProblemFileError::Read`] if the file cannot be read, is not UTF-8 or
/// is larger than [`MAX_FILE_BYTES`].
pub fn read(path: &str) -> Result<String, ProblemFileError> {
    use std::io::Read;
    let read = |source| ProblemFileError::Read {
        file: path.to_string(),
        source,
    };
    let file = std::fs::File::open(path).map_err(read)?;
    let mut text = String::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(read)?;
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(read(std::io::Error::other(format!(
            "the file has more than the limit of {MAX_FILE_BYTES} bytes"
        ))));
    }
    Ok(text)
}

/// Reads and parses a problem file.
///
/// # Errors
/// As [`read`], then as [`parse`].
pub fn load(path: &str) -> Result<FileProblem, ProblemFileError> {
    let text = read(path)?;
    parse(path, &text)
}

/// Parses problem-file text; `file` names it in errors and is the problem's
/// name unless the file sets `name`.
///
/// # Errors
/// [`ProblemFileError::Invalid`] naming the line and column, for every
/// malformed file (see `docs/problem-files.md`).
pub fn parse(file: &str, text: &str) -> Result<FileProblem, ProblemFileError> {
    if text.len() as u64 > MAX_FILE_BYTES {
        let reason = format!(
            "the file has {} bytes, more than the limit of {MAX_FILE_BYTES}",
            text.len()
        );
        return Err(Located::new(Position { line: 1, col: 1 }, reason).in_file(file));
    }
    parse_located(file, text).map_err(|e| e.in_file(file))
}

pub(crate) fn at(text: &str, span: std::ops::Range<usize>) -> Position {
    Position::of_offset(text, span.start)
}

pub(crate) fn count(
    text: &str,
    what: &str,
    v: &Spanned<i64>,
    min: i64,
    max: usize,
) -> Result<usize, Located> {
    let value = *v.get_ref();
    if value < min {
        let bound = if min == 0 {
            "a non-negative whole number".to_string()
        } else {
            format!("a whole number of at least {min}")
        };
        return Err(Located::new(
            at(text, v.span()),
            format!("{what} must be {bound}, got {value}"),
        ));
    }
    usize::try_from(value)
        .ok()
        .filter(|&u| u <= max)
        .ok_or_else(|| {
            Located::new(
                at(text, v.span()),
                format!("{what} must be at most {max}, got {value}"),
            )
        })
}

fn wrong_kind<T>(
    text: &str,
    key: &str,
    v: &Option<Spanned<T>>,
    kind: Kind,
    for_kinds: &str,
) -> Result<(), Located> {
    match v {
        Some(v) => Err(Located::new(
            at(text, v.span()),
            format!(
                "`{key}` applies to {for_kinds} problems, not {}",
                kind.name()
            ),
        )),
        None => Ok(()),
    }
}

fn scalars(text: &str, raw: &RawFile, kind: Kind) -> Result<Scalars, Located> {
    let apples = kind == Kind::Apples;
    let trains = matches!(kind, Kind::Train | Kind::Batteries);
    if !apples {
        wrong_kind(text, "capacity", &raw.capacity, kind, "apples")?;
        wrong_kind(text, "regrowth", &raw.regrowth, kind, "apples")?;
    }
    if kind != Kind::Batteries {
        wrong_kind(text, "life", &raw.life, kind, "batteries")?;
    }
    if kind != Kind::Room {
        wrong_kind(text, "cell_features", &raw.cell_features, kind, "room")?;
    }
    if !trains {
        wrong_kind(
            text,
            "track_start",
            &raw.track_start,
            kind,
            "train and batteries",
        )?;
    }
    let capacity = match &raw.capacity {
        Some(v) => count(text, "capacity", v, 0, map::MAX_MAP_NUMBER)?,
        None => 10,
    };
    let regrowth = match &raw.regrowth {
        Some(v) => {
            let r = *v.get_ref();
            if !(0.0..=1.0).contains(&r) {
                return Err(Located::new(
                    at(text, v.span()),
                    format!("regrowth must be a probability in [0, 1], got {r}"),
                ));
            }
            r
        }
        None => 0.1,
    };
    let life = match &raw.life {
        Some(v) => count(text, "life", v, 1, 1000)?,
        None => 10,
    };
    let track_start = match &raw.track_start {
        Some(v) => {
            let p = at(text, v.span());
            match v.get_ref().as_slice() {
                &[x, y] if x >= 0 && y >= 0 => Some((Cell::new(x as usize, y as usize), p)),
                other => {
                    return Err(Located::new(
                        p,
                        format!("track_start must be a cell [x, y] of two non-negative whole numbers, got {other:?}"),
                    ))
                }
            }
        }
        None => None,
    };
    Ok(Scalars {
        capacity,
        regrowth,
        life,
        track_start,
        cell_features: raw.cell_features.as_ref().is_some_and(|c| *c.get_ref()),
    })
}

fn parse_located(file: &str, text: &str) -> Result<FileProblem, Located> {
    let raw: RawFile = toml::from_str(text).map_err(|e| {
        let pos = e
            .span()
            .map_or(Position { line: 1, col: 1 }, |s| at(text, s));
        Located::new(pos, e.message().trim().to_string())
    })?;
    let kind = *raw.kind.get_ref();
    let scalars = scalars(text, &raw, kind)?;
    if raw.observation.is_some() {
        return observations::parse_joint(file, text, raw, kind, &scalars);
    }
    let missing = |field: &str| {
        Located::new(
            Position { line: 1, col: 1 },
            format!("missing field `{field}`"),
        )
    };
    let horizon = raw.horizon.as_ref().ok_or_else(|| missing("horizon"))?;
    let observed = raw.observed.as_ref().ok_or_else(|| missing("observed"))?;
    let one = observations::Fields {
        horizon,
        temperature: raw.temperature.as_ref(),
        start: raw.start.as_ref(),
        initial: raw.initial.as_ref(),
        observed,
    };
    let (built, observed_map, obs) = observations::observation(text, kind, &scalars, &one, None)?;
    let names = built.world.mdp().feature_names().to_vec();
    let goal_names = goal_names(text, raw.goals.as_ref(), &names)?;
    let aliases = aliases(&names, &goal_names);
    let theta_at = raw
        .theta
        .as_ref()
        .map_or(observed_map.start, |t| at(text, t.span()));
    let theta = raw.theta.map(Spanned::into_inner);
    if let Some(t) = theta.as_ref().and_then(|t| t.frame.as_ref()) {
        let pos = t.keys().next().map_or(theta_at, |k| at(text, k.span()));
        return Err(Located::new(
            pos,
            "theta.frame applies to a file with [[observation]] blocks (several observations); here write theta.true",
        ));
    }
    let (spec, truth) = theta.map_or((None, None), |t| (t.spec, t.truth));
    let theta_spec = theta_vector(text, "theta.spec", spec.as_ref(), &aliases, names.len())?;
    let truth = truth.ok_or_else(|| {
        Located::new(theta_at, "missing theta.true: the true reward is needed to evaluate (write [theta] true = { .. })")
    })?;
    let theta_true = theta_vector(text, "theta.true", Some(&truth), &aliases, names.len())?;
    Ok(FileProblem {
        problem: Problem {
            name: raw.name.unwrap_or_else(|| file.to_string()),
            world: built.world,
            start: obs.start,
            observed_state: built.observed_state,
            theta_spec,
            theta_true: Some(theta_true),
            horizon: obs.horizon,
            temperature: obs.temperature,
        },
        goal_names,
        joint: None,
    })
}

/// `temperature`, if given: positive, finite, with a finite inverse.
pub(crate) fn temperature(
    text: &str,
    value: Option<&Spanned<f64>>,
) -> Result<Option<f64>, Located> {
    let Some(v) = value else { return Ok(None) };
    let t = *v.get_ref();
    if !(t.is_finite() && t > 0.0) {
        return Err(Located::new(
            at(text, v.span()),
            format!("temperature must be a positive finite number, got {t}"),
        ));
    }
    if !(1.0 / t).is_finite() {
        return Err(Located::new(
            at(text, v.span()),
            format!("temperature must be at least 1e-300, got {t:e}"),
        ));
    }
    Ok(Some(t))
}

/// `goals`: one distinct, non-numeric name per goal the map numbers.
pub(crate) fn goal_names(
    text: &str,
    goals: Option<&Spanned<Vec<String>>>,
    names: &[String],
) -> Result<Vec<String>, Located> {
    let Some(g) = goals else {
        return Ok(Vec::new());
    };
    let n_goals = names.iter().filter(|n| n.starts_with("at_goal")).count();
    let list = g.get_ref();
    if list.len() != n_goals {
        return Err(Located::new(
            at(text, g.span()),
            format!(
                "`goals` names {} goals but the map numbers {n_goals}",
                list.len()
            ),
        ));
    }
    for (i, n) in list.iter().enumerate() {
        let bad = if n.is_empty() || n.chars().all(|c| c.is_ascii_digit()) {
            Some("must be a non-empty name that is not a number")
        } else if list[..i].contains(n) {
            Some("is given twice")
        } else {
            None
        };
        if let Some(why) = bad {
            return Err(Located::new(
                at(text, g.span()),
                format!("goal name \"{n}\" in `goals` {why}"),
            ));
        }
    }
    Ok(list.clone())
}

#[cfg(test)]
mod fuzz;
#[cfg(test)]
mod tests;
