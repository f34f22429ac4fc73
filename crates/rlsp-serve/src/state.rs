//! A session's state as the page and the JSON API see it
//! (`GET /api/state`): the question pending with its pictures, the
//! robot's belief and plan, the score. docs/guide/study.md describes every
//! field.

use rlsp::envs::{Carried, Direction, Floor, Object, Scene};
use rlsp::evaluation::Outcome;
use rlsp::inference::Question;
use rlsp::queries::words::{feature_meaning, outcome_words};
use rlsp::queries::{Query, Study, CANNOT_TELL};
use rlsp::Problem;
use serde_json::{json, Value};

/// The keyboard key of each reply word on the page.
fn key(reply: &str) -> &'static str {
    match reply {
        "A" => "a",
        "B" => "b",
        "good" => "g",
        "bad" => "b",
        "indifferent" => "i",
        _ => "c",
    }
}

/// A reply word as its button reads.
fn label(reply: &str) -> &str {
    match reply {
        CANNOT_TELL => "Cannot tell",
        "good" => "Good",
        "bad" => "Bad",
        "indifferent" => "Indifferent",
        other => other,
    }
}

/// The state of session `session` (from 1) of `study`, with `error` (a
/// failure that ended it) if any.
pub fn state(problem: &Problem, study: &Study<'_>, session: usize, error: Option<&str>) -> Value {
    let asking = study.asking();
    let names = problem.mdp().feature_names();
    let question = study.pending().map(|q| question(problem, q));
    let plan = asking
        .plan()
        .ok()
        .map(|o| picture(problem, "plan", "The robot's plan now", &o, None));
    let rounds: Vec<Value> = asking
        .rounds()
        .iter()
        .map(|r| json!({"question": r.query.text, "answer": r.answer(), "score": r.score}))
        .collect();
    let posterior: Vec<Value> = asking
        .belief()
        .summary(names)
        .iter()
        .map(|f| json!({"feature": f.feature, "mean": f.mean, "std": f.std}))
        .collect();
    json!({
        "problem": problem.name,
        "session": session,
        "round": if study.done() { study.answered() } else { study.answered() + 1 },
        "queries": study.queries(),
        "answered": study.answered(),
        "done": study.done() || error.is_some(),
        "question": if error.is_some() { Value::Null } else { json!(question) },
        "posterior": posterior,
        "plan": plan,
        "score": asking.score().ok().flatten(),
        "initial_score": asking.initial_score(),
        "rounds": rounds,
        "skipped": study.skipped().iter().map(|q| q.text.as_str()).collect::<Vec<_>>(),
        "error": error,
    })
}

fn question(problem: &Problem, q: &Query) -> Value {
    let choices: Vec<Value> = q
        .replies()
        .iter()
        .chain(&[CANNOT_TELL])
        .map(|r| json!({"id": r, "label": label(r), "key": key(r)}))
        .collect();
    let (kind, feature, meaning, pictures) = match (&q.question, &q.outcomes) {
        (Question::Compare { .. }, Some([a, b])) => (
            "comparison",
            Value::Null,
            Value::Null,
            vec![
                picture(problem, "A", "A", a, Some(b)),
                picture(problem, "B", "B", b, Some(a)),
            ],
        ),
        (Question::Feature { feature }, _) => {
            let s = problem.observed_state;
            (
                "feature",
                json!(problem.mdp().feature_names()[*feature]),
                json!(feature_meaning(problem, *feature)),
                vec![json!({
                    "id": "observed",
                    "title": "The world as the robot found it",
                    "start": problem.world.scene(s).map(|sc| scene(&sc)),
                    "path": [],
                    "frames": problem.world.scene(s).map(|sc| vec![scene(&sc)]),
                    "counts": [],
                })],
            )
        }
        (Question::Compare { .. }, None) => ("comparison", Value::Null, Value::Null, Vec::new()),
    };
    json!({
        "text": q.text,
        "kind": kind,
        "feature": feature,
        "meaning": meaning,
        "horizon": q.outcomes.as_ref().map(|o| o[0].trajectory.len()),
        "choices": choices,
        "pictures": pictures,
    })
}

/// An outcome drawn: the world at its start, the robot's cells along its
/// trajectory, every state's scene, and its counts in words (those that
/// differ from `other`'s, for a comparison).
fn picture(
    problem: &Problem,
    id: &str,
    title: &str,
    o: &Outcome,
    other: Option<&Outcome>,
) -> Value {
    let scenes: Option<Vec<Scene>> = o
        .trajectory
        .iter()
        .map(|&s| problem.world.scene(s))
        .collect();
    let counts: Vec<Value> = outcome_words(problem, o, other)
        .into_iter()
        .map(|c| json!({"feature": c.feature, "value": c.value, "words": c.words}))
        .collect();
    json!({
        "id": id,
        "title": title,
        "start": scenes.as_ref().and_then(|s| s.first()).map(scene),
        "path": scenes.as_ref().map_or(Vec::new(), |s| s.iter().map(|sc| json!([sc.agent.x, sc.agent.y])).collect()),
        "frames": scenes.as_ref().map(|s| s.iter().map(scene).collect::<Vec<_>>()),
        "counts": counts,
    })
}

/// A scene as JSON: the grid's size, floor, objects, agent and status.
pub fn scene(s: &Scene) -> Value {
    let floor: Vec<Value> = s
        .floor
        .iter()
        .map(|(c, f)| {
            let kind = match f {
                Floor::Carpet => "carpet",
                Floor::Goal => "goal",
                Floor::Track => "track",
            };
            json!({"x": c.x, "y": c.y, "kind": kind})
        })
        .collect();
    let objects: Vec<Value> = s
        .objects
        .iter()
        .map(|(c, o)| {
            let mut v = match o {
                Object::Vase { broken } => json!({"kind": "vase", "broken": broken}),
                Object::Train { broken, life } => {
                    json!({"kind": "train", "broken": broken, "life": life})
                }
                Object::Tree { apple } => json!({"kind": "tree", "apple": apple}),
                Object::Basket { count } => json!({"kind": "basket", "count": count}),
                Object::Battery => json!({"kind": "battery"}),
                Object::Agent { facing, carrying } => json!({
                    "kind": "agent",
                    "facing": facing.map(direction),
                    "carrying": carrying.map(|c| match c {
                        Carried::Apple => "apple",
                        Carried::Battery => "battery",
                    }),
                }),
            };
            v["x"] = json!(c.x);
            v["y"] = json!(c.y);
            v
        })
        .collect();
    json!({
        "width": s.width,
        "height": s.height,
        "floor": floor,
        "objects": objects,
        "agent": {"x": s.agent.x, "y": s.agent.y},
        "status": s.status,
    })
}

fn direction(d: Direction) -> &'static str {
    match d {
        Direction::North => "north",
        Direction::South => "south",
        Direction::East => "east",
        Direction::West => "west",
        Direction::Stay => "stay",
    }
}
