//! The robot's trajectory for people: drawn step by step, with blocked
//! moves named as such, and in JSON as decoded states (the agent's cell,
//! what it carries, every object's state) next to the state indices.

use super::*;
use rlsp::envs::{Carried, Direction, Object, Scene};
use rlsp::planning::Trajectory;

/// The actions that move the agent one cell.
const MOVES: [&str; 4] = ["north", "south", "east", "west"];

/// The agent's cell in state `s`, where the world draws its states.
fn agent_cell(p: &Problem, s: usize) -> Option<(usize, usize)> {
    p.world.scene(s).map(|sc| (sc.agent.x, sc.agent.y))
}

/// The label of step `t`: its action, and "blocked: stays put" when a move
/// left the agent in its cell.
fn step_label(p: &Problem, trajectory: &Trajectory, t: usize) -> String {
    if t == 0 {
        return "t=0 s_0".to_string();
    }
    let action = action_label(
        p,
        trajectory.actions[t - 1],
        trajectory.states[t - 1],
        trajectory.states[t],
    );
    format!("t={t} {action}")
}

/// Action `a` taken in state `from` that led to `to`, with "(blocked: stays
/// put)" when it is a move that left the agent in its cell (a wall): the
/// robot's trajectory and `explain`'s most likely past both say so.
pub(super) fn action_label(p: &Problem, a: usize, from: usize, to: usize) -> String {
    let action = &p.world.action_names()[a];
    let stayed = agent_cell(p, from) == agent_cell(p, to) && agent_cell(p, to).is_some();
    if MOVES.contains(&action.as_str()) && stayed {
        format!("{action} (blocked: stays put)")
    } else {
        action.to_string()
    }
}

/// The robot's rollout from s_0, one drawn state per step, five to a row.
pub(super) fn print_trajectory(p: &Problem, trajectory: &Trajectory) {
    println!(
        "\nrobot trajectory from s_0 (legend: {}):\n",
        p.world.legend().unwrap_or("states are numbered, not drawn")
    );
    let blocks: Vec<String> = (0..trajectory.states.len())
        .map(|t| {
            let s = trajectory.states[t];
            format!("{}\n{}", step_label(p, trajectory, t), draw(p, s))
        })
        .collect();
    print!("{}", side_by_side(&blocks, 5));
}

fn direction(d: Direction) -> &'static str {
    match d {
        Direction::North => "north",
        Direction::South => "south",
        Direction::East => "east",
        Direction::West => "west",
        Direction::Stay => "none",
    }
}

/// One state as JSON: the agent (cell, facing, carrying), the objects and
/// the status line.
fn scene_json(s: usize, scene: &Scene) -> serde_json::Value {
    let mut agent = json!({"at": [scene.agent.x, scene.agent.y]});
    let mut objects = Vec::new();
    for (cell, object) in &scene.objects {
        let at = json!([cell.x, cell.y]);
        let entry = match *object {
            Object::Agent { facing, carrying } => {
                agent["facing"] = json!(facing.map(direction));
                agent["carrying"] = json!(carrying.map(|c| match c {
                    Carried::Apple => "apple",
                    Carried::Battery => "battery",
                }));
                continue;
            }
            Object::Vase { broken } => json!({"kind": "vase", "at": at, "broken": broken}),
            Object::Train { broken, life } => {
                json!({"kind": "train", "at": at, "broken": broken, "life": life})
            }
            Object::Tree { apple } => json!({"kind": "tree", "at": at, "apple": apple}),
            Object::Basket { count } => json!({"kind": "basket", "at": at, "apples": count}),
            Object::Battery => json!({"kind": "battery", "at": at}),
        };
        objects.push(entry);
    }
    json!({"state": s, "agent": agent, "objects": objects, "status": scene.status})
}

/// The trajectory as JSON: state indices, action names, whether each move
/// was blocked, and the decoded states (null for a world without pictures).
pub(super) fn trajectory_json(p: &Problem, trajectory: &Trajectory) -> serde_json::Value {
    let actions = p.world.action_names();
    let decoded: Vec<serde_json::Value> = trajectory
        .states
        .iter()
        .map(|&s| {
            p.world
                .scene(s)
                .map_or(serde_json::Value::Null, |sc| scene_json(s, &sc))
        })
        .collect();
    let blocked: Vec<bool> = (1..trajectory.states.len())
        .map(|t| step_label(p, trajectory, t).ends_with("(blocked: stays put)"))
        .collect();
    json!({
        "states": trajectory.states,
        "actions": trajectory.actions.iter().map(|&a| actions[a].as_str()).collect::<Vec<_>>(),
        "blocked": blocked,
        "decoded": decoded,
    })
}

/// Why a score lies outside [0, 1], where it does.
pub(super) fn score_note(score: f64, temperature: f64) -> Option<String> {
    if score > 1.0 + 1e-12 {
        Some(if temperature > 0.0 {
            format!("above 1: at robot temperature {temperature} the reference is the soft policy for theta_true, which a soft policy for another reward can beat")
        } else {
            "above 1: the policy earns more true return than the one planned with theta_true (planning ties or a different horizon)".into()
        })
    } else if score < 0.0 {
        Some("below 0: the policy's true return, living reward included, is negative".into())
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::score_note;

    #[test]
    fn scores_outside_zero_to_one_are_explained() {
        assert!(score_note(0.5, 0.0).is_none());
        assert!(score_note(1.0, 0.0).is_none());
        assert!(score_note(1.2, 0.5)
            .unwrap()
            .contains("soft policy for theta_true"));
        assert!(score_note(1.2, 0.0).unwrap().starts_with("above 1"));
        assert!(score_note(-0.1, 0.0).unwrap().contains("negative"));
    }
}
