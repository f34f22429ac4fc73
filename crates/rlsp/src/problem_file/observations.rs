//! A problem file's observations: one written at the top level, or several
//! as `[[observation]]` blocks (docs/problem-files.md), each with its own
//! maps, start, horizon and temperature, all sharing the file's kind,
//! scalars and feature names.

use super::build::{self, Built, Scalars};
use super::error::Located;
use super::map::{self, Kind, Map};
use super::text::MapText;
use super::theta::{aliases, theta_vector, Theta};
use super::{at, count, goal_names, temperature, FileProblem, RawFile, MAX_FILE_HORIZON};
use crate::{Initial, JointProblem, Problem};
use serde::Deserialize;
use toml::Spanned;

/// Most `[[observation]]` blocks a file may have.
pub const MAX_OBSERVATIONS: usize = 256;

/// One `[[observation]]` block as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawObservation {
    horizon: Spanned<i64>,
    temperature: Option<Spanned<f64>>,
    start: Option<Spanned<String>>,
    initial: Option<Spanned<String>>,
    observed: Spanned<String>,
    /// This person's true task, where known.
    task: Option<Theta>,
}

/// The keys that define one observation.
pub(super) struct Fields<'r> {
    pub horizon: &'r Spanned<i64>,
    pub temperature: Option<&'r Spanned<f64>>,
    pub start: Option<&'r Spanned<String>>,
    pub initial: Option<&'r Spanned<String>>,
    pub observed: &'r Spanned<String>,
}

/// An observation's start, horizon and temperature.
pub(super) struct Observed {
    pub start: Initial,
    pub horizon: usize,
    pub temperature: f64,
}

/// How an observation's s_-T is given.
#[derive(Clone, Copy, PartialEq, Eq)]
enum StartKind {
    Known,
    Uniform,
    /// Where the previous observation left the world (its s_0).
    Previous,
}

fn start_kind(
    text: &str,
    start: Option<&Spanned<String>>,
    blocks: bool,
) -> Result<StartKind, Located> {
    let Some(s) = start else {
        return Ok(StartKind::Known);
    };
    match s.get_ref().as_str() {
        "known" => Ok(StartKind::Known),
        "uniform" => Ok(StartKind::Uniform),
        "previous" if blocks => Ok(StartKind::Previous),
        other => {
            let allowed = match blocks {
                true => "\"known\", \"uniform\" or \"previous\"",
                false => "\"known\" or \"uniform\"",
            };
            Err(Located::new(
                at(text, s.span()),
                format!("start must be {allowed}, got \"{other}\""),
            ))
        }
    }
}

/// Builds one observation's world and states. `previous` is the previous
/// observation's s_0 map and state, for `start = "previous"` (`None` at
/// the top level or in the first block).
pub(super) fn observation(
    text: &str,
    kind: Kind,
    scalars: &Scalars,
    o: &Fields<'_>,
    previous: Option<Option<&Map>>,
) -> Result<(Built, Map, Observed), Located> {
    let blocks = previous.is_some();
    let horizon = count(text, "horizon", o.horizon, 0, MAX_FILE_HORIZON)?;
    let temperature = temperature(text, o.temperature)?;
    let start = start_kind(text, o.start, blocks)?;
    let observed_text = MapText::new(text, o.observed.span(), o.observed.get_ref());
    let observed = map::parse(kind, &observed_text, "s_0")?;
    let initial = match (o.initial, start) {
        (Some(m), StartKind::Known) => {
            let t = MapText::new(text, m.span(), m.get_ref());
            Some(map::parse(kind, &t, "s_-T")?)
        }
        (Some(m), other) => {
            let name = if other == StartKind::Uniform {
                "uniform"
            } else {
                "previous"
            };
            return Err(Located::new(
                at(text, m.span()),
                format!("give either an `initial` map or start = \"{name}\", not both"),
            ));
        }
        (None, StartKind::Known) => {
            return Err(Located::new(
                at(text, o.observed.span()),
                "missing the `initial` map of s_-T (or write start = \"uniform\")",
            ))
        }
        (None, StartKind::Uniform) => None,
        (None, StartKind::Previous) => match previous.flatten() {
            Some(m) => Some(m.clone()),
            None => {
                let at_start = o.start.map_or(observed.start, |s| at(text, s.span()));
                return Err(Located::new(
                    at_start,
                    "start = \"previous\" needs an observation before this one (the first has none)",
                ));
            }
        },
    };
    let built = build::build(kind, initial.as_ref(), &observed, scalars)?;
    let start = match built.initial_state {
        Some(initial_state) if start != StartKind::Uniform => {
            super::reach::check_reachable(
                built.world.mdp(),
                initial_state,
                built.observed_state,
                horizon,
            )
            .map_err(|reason| Located::new(observed.start, reason))?;
            Initial::Known(initial_state)
        }
        _ => Initial::Uniform,
    };
    Ok((
        built,
        observed,
        Observed {
            start,
            horizon,
            temperature: temperature.unwrap_or(1.0),
        },
    ))
}

/// A file with `[[observation]]` blocks: every observation built, their
/// features checked against the first's, the robot's problem the last.
pub(super) fn parse_joint(
    file: &str,
    text: &str,
    raw: RawFile,
    kind: Kind,
    scalars: &Scalars,
) -> Result<FileProblem, Located> {
    let blocks = raw.observation.as_deref().unwrap_or_default();
    let top = [
        ("horizon", raw.horizon.as_ref().map(|v| v.span())),
        ("temperature", raw.temperature.as_ref().map(|v| v.span())),
        ("start", raw.start.as_ref().map(|v| v.span())),
        ("initial", raw.initial.as_ref().map(|v| v.span())),
        ("observed", raw.observed.as_ref().map(|v| v.span())),
    ];
    if let Some((key, Some(span))) = top.into_iter().find(|(_, s)| s.is_some()) {
        return Err(Located::new(
            at(text, span),
            format!("`{key}` goes in each [[observation]] block of a file that has them"),
        ));
    }
    if blocks.is_empty() || blocks.len() > MAX_OBSERVATIONS {
        return Err(Located::new(
            super::error::Position { line: 1, col: 1 },
            format!(
                "a file's [[observation]] blocks must number between 1 and {MAX_OBSERVATIONS}, got {}",
                blocks.len()
            ),
        ));
    }
    let mut built_all: Vec<(Built, Map, Observed)> = Vec::with_capacity(blocks.len());
    for (k, block) in blocks.iter().enumerate() {
        let b = block.get_ref();
        let fields = Fields {
            horizon: &b.horizon,
            temperature: b.temperature.as_ref(),
            start: b.start.as_ref(),
            initial: b.initial.as_ref(),
            observed: &b.observed,
        };
        let previous = built_all.last().map(|(_, m, _)| m);
        let one = observation(text, kind, scalars, &fields, Some(previous))
            .map_err(|e| e.prefixed(&format!("observation {k}: ")))?;
        if let Some((first, _, _)) = built_all.first() {
            let (want, got) = (
                first.world.mdp().feature_names(),
                one.0.world.mdp().feature_names(),
            );
            if want != got {
                return Err(Located::new(
                    at(text, block.span()),
                    format!(
                        "observation {k}: its features [{}] are not observation 0's [{}]; every observation needs the same feature names in the same order",
                        got.join(", "),
                        want.join(", ")
                    ),
                ));
            }
        }
        built_all.push(one);
    }
    let names = built_all[0].0.world.mdp().feature_names().to_vec();
    let goal_names = goal_names(text, raw.goals.as_ref(), &names)?;
    let aliases = aliases(&names, &goal_names);
    let first_at = at(text, blocks[0].span());
    let theta_at = raw.theta.as_ref().map_or(first_at, |t| at(text, t.span()));
    let theta = raw.theta.map(Spanned::into_inner);
    let (spec, truth, frame) = theta.map_or((None, None, None), |t| (t.spec, t.truth, t.frame));
    let n = names.len();
    let theta_spec = theta_vector(text, "theta.spec", spec.as_ref(), &aliases, n)?;
    let frame = match frame {
        Some(f) => Some(theta_vector(text, "theta.frame", Some(&f), &aliases, n)?),
        None => None,
    };
    let theta_true = match (truth, &frame) {
        (Some(t), None) => theta_vector(text, "theta.true", Some(&t), &aliases, n)?,
        (None, Some(f)) => theta_spec.iter().zip(f).map(|(s, f)| s + f).collect(),
        (Some(_), Some(_)) => {
            return Err(Located::new(
                theta_at,
                "give theta.frame (the robot's true reward is then theta.spec + theta.frame) or theta.true, not both",
            ))
        }
        (None, None) => {
            return Err(Located::new(
                theta_at,
                "missing theta.frame: the true frame is needed to evaluate (write [theta] frame = { .. }; the robot's true reward is theta.spec + theta.frame)",
            ))
        }
    };
    let mut tasks = Vec::with_capacity(blocks.len());
    for (k, block) in blocks.iter().enumerate() {
        let what = format!("observation {k}'s task");
        tasks.push(theta_vector(
            text,
            &what,
            block.get_ref().task.as_ref(),
            &aliases,
            n,
        )?);
    }
    let any_task = blocks.iter().any(|b| b.get_ref().task.is_some());
    let name = raw.name.unwrap_or_else(|| file.to_string());
    let observations: Vec<Problem> = built_all
        .into_iter()
        .enumerate()
        .map(|(k, (built, _, obs))| Problem {
            name: format!("{name}#{k}"),
            world: built.world,
            start: obs.start,
            observed_state: built.observed_state,
            theta_spec: theta_spec.clone(),
            theta_true: Some(theta_true.clone()),
            horizon: obs.horizon,
            temperature: obs.temperature,
        })
        .collect();
    let mut robot = observations.last().cloned().expect("at least one block");
    robot.name = name.clone();
    let mut joint =
        JointProblem::new(name, observations).map_err(|e| Located::new(first_at, e.to_string()))?;
    joint.theta_frame_true = frame;
    joint.theta_task_true = any_task.then_some(tasks);
    Ok(FileProblem {
        problem: robot,
        goal_names,
        joint: Some(joint),
    })
}
