//! Problem files: an RLSP problem posed as TOML with ASCII maps
//! (`docs/problem-files.md` documents the format).
//!
//! [`parse`] turns file text into a [`FileProblem`] or a
//! [`ProblemFileError`] naming the file, line and column; it never panics
//! and refuses, before enumerating anything, state spaces over
//! [`build::MAX_FILE_STATES`].

pub mod build;
pub mod error;
pub mod map;

use build::Scalars;
pub use error::ProblemFileError;
use error::{nearest, Located, Position};
use map::{Kind, MapText};
use rlsp::envs::Cell;
use rlsp::Problem;
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

/// The largest problem file read, in bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;
/// The longest horizon a problem file may give Alice.
pub const MAX_FILE_HORIZON: usize = 10_000;

/// A problem read from a file.
#[derive(Clone, Debug)]
pub struct FileProblem {
    /// The problem. With a uniform start its `initial_state` is a
    /// placeholder equal to `observed_state`: use [`FileProblem::uniform_start`].
    pub problem: Problem,
    /// The file says `start = "uniform"`: s_{-T} is uniform over all states.
    pub uniform_start: bool,
    /// Alice's temperature, if the file sets one.
    pub temperature: Option<f64>,
    /// Goal names, in goal order (`goals = [..]`), if given.
    pub goal_names: Vec<String>,
}

type Theta = BTreeMap<Spanned<String>, Spanned<f64>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTheta {
    spec: Option<Theta>,
    #[serde(rename = "true")]
    truth: Option<Theta>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    kind: Spanned<Kind>,
    name: Option<String>,
    #[allow(dead_code)]
    description: Option<String>,
    horizon: Spanned<i64>,
    temperature: Option<Spanned<f64>>,
    start: Option<Spanned<String>>,
    initial: Option<Spanned<String>>,
    observed: Spanned<String>,
    goals: Option<Spanned<Vec<String>>>,
    track_start: Option<Spanned<Vec<i64>>>,
    capacity: Option<Spanned<i64>>,
    regrowth: Option<Spanned<f64>>,
    life: Option<Spanned<i64>>,
    theta: Option<Spanned<RawTheta>>,
}

/// Reads and parses a problem file.
///
/// # Errors
/// [`ProblemFileError::Read`] if the file cannot be read or is larger than
/// [`MAX_FILE_BYTES`], otherwise as [`parse`].
pub fn load(path: &str) -> Result<FileProblem, ProblemFileError> {
    let read = |source| ProblemFileError::Read {
        file: path.to_string(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(read)?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(read(std::io::Error::other(format!(
            "the file has {} bytes, more than the limit of {MAX_FILE_BYTES}",
            meta.len()
        ))));
    }
    let text = std::fs::read_to_string(path).map_err(read)?;
    parse(path, &text)
}

/// Parses problem-file text; `file` names it in errors and is the problem's
/// name unless the file sets `name`.
///
/// # Errors
/// [`ProblemFileError::Invalid`] naming the line and column, for every
/// malformed file (see `docs/problem-files.md`).
pub fn parse(file: &str, text: &str) -> Result<FileProblem, ProblemFileError> {
    parse_located(file, text).map_err(|e| e.in_file(file))
}

fn at(text: &str, span: std::ops::Range<usize>) -> Position {
    Position::of_offset(text, span.start)
}

fn count(text: &str, what: &str, v: &Spanned<i64>, min: i64, max: usize) -> Result<usize, Located> {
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
    let horizon = count(text, "horizon", &raw.horizon, 0, MAX_FILE_HORIZON)?;
    let temperature = match &raw.temperature {
        Some(v) => {
            let t = *v.get_ref();
            if !(t.is_finite() && t > 0.0) {
                return Err(Located::new(
                    at(text, v.span()),
                    format!("temperature must be a positive finite number, got {t}"),
                ));
            }
            Some(t)
        }
        None => None,
    };
    let scalars = scalars(text, &raw, kind)?;
    let uniform_start = match &raw.start {
        None => false,
        Some(s) => match s.get_ref().as_str() {
            "known" => false,
            "uniform" => true,
            other => {
                return Err(Located::new(
                    at(text, s.span()),
                    format!("start must be \"known\" or \"uniform\", got \"{other}\""),
                ))
            }
        },
    };
    let observed_text = MapText::new(text, raw.observed.span(), raw.observed.get_ref());
    let observed = map::parse(kind, &observed_text, "s_0")?;
    let initial = match (&raw.initial, uniform_start) {
        (Some(m), false) => {
            let t = MapText::new(text, m.span(), m.get_ref());
            Some(map::parse(kind, &t, "s_-T")?)
        }
        (Some(m), true) => {
            return Err(Located::new(
                at(text, m.span()),
                "give either an `initial` map or start = \"uniform\", not both",
            ))
        }
        (None, false) => {
            return Err(Located::new(
                at(text, raw.observed.span()),
                "missing the `initial` map of s_-T (or write start = \"uniform\")",
            ))
        }
        (None, true) => None,
    };
    let built = build::build(kind, initial.as_ref(), &observed, &scalars)?;
    let names = built.world.mdp().feature_names().to_vec();
    let goal_names = match &raw.goals {
        Some(g) => {
            let n_goals = names.iter().filter(|n| n.starts_with("at_goal")).count();
            if g.get_ref().len() != n_goals {
                return Err(Located::new(
                    at(text, g.span()),
                    format!(
                        "`goals` names {} goals but the map numbers {n_goals}",
                        g.get_ref().len()
                    ),
                ));
            }
            g.get_ref().clone()
        }
        None => Vec::new(),
    };
    let aliases = aliases(&names, &goal_names);
    let theta_at = raw
        .theta
        .as_ref()
        .map_or(observed.start, |t| at(text, t.span()));
    let theta = raw.theta.map(Spanned::into_inner);
    let (spec, truth) = theta.map_or((None, None), |t| (t.spec, t.truth));
    let theta_spec = theta_vector(text, "theta.spec", spec.as_ref(), &aliases, names.len())?;
    let truth = truth.ok_or_else(|| {
        Located::new(theta_at, "missing theta.true: the true reward is needed to evaluate (write [theta] true = { .. })")
    })?;
    let theta_true = theta_vector(text, "theta.true", Some(&truth), &aliases, names.len())?;
    let initial_state = built.initial_state.unwrap_or(built.observed_state);
    if !uniform_start {
        check_reachable(
            built.world.mdp(),
            initial_state,
            built.observed_state,
            horizon,
        )
        .map_err(|reason| Located::new(observed.start, reason))?;
    }
    Ok(FileProblem {
        problem: Problem {
            name: raw.name.unwrap_or_else(|| file.to_string()),
            world: built.world,
            initial_state,
            observed_state: built.observed_state,
            theta_spec,
            theta_true,
            horizon,
        },
        uniform_start,
        temperature,
        goal_names,
    })
}

/// Every name a theta may use, with its feature index: the feature names,
/// `goal:N` and `goal:NAME` for each goal.
fn aliases(names: &[String], goal_names: &[String]) -> Vec<(String, usize)> {
    let mut out: Vec<(String, usize)> = names.iter().cloned().zip(0..).collect();
    let goals: Vec<usize> = (0..names.len())
        .filter(|&i| names[i].starts_with("at_goal"))
        .collect();
    for (g, &i) in goals.iter().enumerate() {
        out.push((format!("goal:{g}"), i));
        if let Some(n) = goal_names.get(g) {
            out.push((format!("goal:{n}"), i));
        }
    }
    out
}

fn theta_vector(
    text: &str,
    what: &str,
    theta: Option<&Theta>,
    aliases: &[(String, usize)],
    n: usize,
) -> Result<Vec<f64>, Located> {
    let mut out = vec![0.0; n];
    let Some(theta) = theta else { return Ok(out) };
    let mut entries: Vec<_> = theta.iter().collect();
    entries.sort_by_key(|(k, _)| k.span().start);
    let mut set: Vec<Option<&str>> = vec![None; n];
    for (key, value) in entries {
        let name = key.get_ref();
        let Some(&(_, i)) = aliases.iter().find(|(a, _)| a == name) else {
            let valid: Vec<String> = aliases.iter().map(|(a, _)| a.clone()).collect();
            let hint =
                nearest(name, &valid).map_or(String::new(), |v| format!(" (did you mean `{v}`?)"));
            return Err(Located::new(
                at(text, key.span()),
                format!(
                    "unknown feature `{name}` in {what}{hint}; valid names: {}",
                    valid.join(", ")
                ),
            ));
        };
        if let Some(prev) = set[i] {
            return Err(Located::new(
                at(text, key.span()),
                format!("`{name}` in {what} names the same feature as `{prev}`"),
            ));
        }
        set[i] = Some(name);
        let v = *value.get_ref();
        if !v.is_finite() {
            return Err(Located::new(
                at(text, value.span()),
                format!("{what} weight of `{name}` must be a finite number, got {v}"),
            ));
        }
        out[i] = v;
    }
    Ok(out)
}

/// The most stored state sets while looking for a cycle, in bytes.
const CYCLE_MEMORY: usize = 64 << 20;

/// Checks that s_0 can be reached from s_{-T} in exactly `horizon` steps.
///
/// The support of D_t evolves deterministically, so once a set repeats the
/// sequence is periodic and the check stops early.
fn check_reachable(
    mdp: &rlsp::TabularMdp,
    start: usize,
    goal: usize,
    horizon: usize,
) -> Result<(), String> {
    let n = mdp.n_states();
    let words = n.div_ceil(64);
    let mut cur = vec![0u64; words];
    cur[start / 64] |= 1 << (start % 64);
    let mut seen: std::collections::HashMap<Vec<u64>, usize> = std::collections::HashMap::new();
    let mut stored = 0usize;
    let mut t = 0;
    while t < horizon {
        if stored + words * 8 <= CYCLE_MEMORY {
            if let Some(&first) = seen.get(&cur) {
                let period = t - first;
                let remaining = (horizon - t) % period;
                let target = first + remaining;
                let set = seen
                    .iter()
                    .find(|(_, &u)| u == target)
                    .map(|(s, _)| s.clone());
                if let Some(s) = set {
                    cur = s;
                    t = horizon;
                    break;
                }
            }
            stored += words * 8;
            seen.insert(cur.clone(), t);
        }
        let mut next = vec![0u64; words];
        for (w, &word) in cur.iter().enumerate() {
            let mut bitsleft = word;
            while bitsleft != 0 {
                let s = w * 64 + bitsleft.trailing_zeros() as usize;
                bitsleft &= bitsleft - 1;
                for a in 0..mdp.n_actions() {
                    for (j, p) in mdp.successors(s, a).iter() {
                        if p > 0.0 {
                            next[j / 64] |= 1 << (j % 64);
                        }
                    }
                }
            }
        }
        cur = next;
        t += 1;
    }
    debug_assert_eq!(t, horizon);
    if cur[goal / 64] >> (goal % 64) & 1 == 1 {
        Ok(())
    } else {
        Err(format!(
            "s_0 is unreachable from s_-T in exactly horizon = {horizon} actions: no trajectory of Alice's ends in it"
        ))
    }
}

#[cfg(test)]
mod fuzz;
#[cfg(test)]
mod tests;
