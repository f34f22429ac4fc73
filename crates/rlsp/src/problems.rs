//! The six problems of docs/model.md section 8 (Table 1), by name.

use crate::envs::{
    Apples, ApplesSpec, ApplesState, Batteries, BatteriesSpec, BatteriesState, Cell, Direction,
    Grid, RoomSpec, Train, TrainSpec, World,
};
use crate::error::{Result, RlspError};
use crate::inference::Initial;
use crate::problem::{c, locate, room};
use std::sync::Arc;

pub use crate::problem::{Problem, ProblemWorld, TabularWorld};

/// Names of the built-in problems, in Table 1's order.
pub const PROBLEM_NAMES: [&str; 6] = [
    "room/default",
    "train/default",
    "apples/default",
    "batteries/easy",
    "batteries/hard",
    "room/far-vase",
];

/// The generated families' name patterns (see [`crate::families`]).
pub const FAMILY_PATTERNS: [&str; 2] = ["room/grid-<N>-<K>[-onehot]", "apples/grid-<N>-<K>"];

impl Problem {
    /// A built-in problem by name: one of [`PROBLEM_NAMES`] or a generated
    /// family ([`FAMILY_PATTERNS`], documented in [`crate::families`]).
    ///
    /// # Errors
    /// [`RlspError::UnknownProblem`] listing the valid names.
    ///
    /// # Examples
    /// ```
    /// let p = rlsp::Problem::by_name("room/default").unwrap();
    /// assert_eq!(p.mdp().n_states(), 29);
    /// assert_eq!(p.horizon, 6);
    /// ```
    pub fn by_name(name: &str) -> Result<Self> {
        if let Some(problem) = crate::families::by_name(name) {
            return problem;
        }
        match name {
            "room/default" => room_default(),
            "room/far-vase" => room_far_vase(),
            "train/default" => train_default(),
            "apples/default" => apples_default(),
            "batteries/easy" => batteries(name, [0., -1., 0., 0., 0., 0., 0., 1.]),
            "batteries/hard" => batteries(name, [0., 0., 0., 0., 0., 0., 0., 1.]),
            _ => Err(RlspError::UnknownProblem {
                name: name.to_string(),
                suggestion: suggest(name),
                valid: PROBLEM_NAMES
                    .iter()
                    .map(|s| s.to_string())
                    .chain(FAMILY_PATTERNS.iter().map(|s| s.to_string()))
                    .collect(),
            }),
        }
    }
}

/// The built-in name a mistyped one most likely meant, if one is close:
/// a paper problem within a third of its length in edits (`room/defualt`),
/// the one paper problem whose name ends in `/<name>` (`far-vase`), or a
/// family name with its prefix corrected and its numbers kept
/// (`room/gird-8-2` -> `room/grid-8-2`).
pub(crate) fn suggest(name: &str) -> Option<String> {
    use crate::problem_file::error::edit_distance;
    if let Some(family) = suggest_family(name) {
        return Some(family);
    }
    let (best, distance) = PROBLEM_NAMES
        .iter()
        .map(|p| (*p, edit_distance(name, p)))
        .min_by_key(|&(_, d)| d)?;
    if distance > 0 && distance <= (best.len() / 3).max(1) {
        return Some(best.to_string());
    }
    let suffix = format!("/{name}");
    let mut ends: Vec<&str> = PROBLEM_NAMES
        .iter()
        .copied()
        .filter(|p| p.ends_with(&suffix))
        .collect();
    // Two problems ending alike (`default`) leave nothing to suggest.
    (ends.len() == 1).then(|| ends.remove(0).to_string())
}

/// `room/gird-8-2` -> `room/grid-8-2`: a family prefix within two edits,
/// followed by `-<N>-<K>` (and `-onehot` for rooms).
fn suggest_family(name: &str) -> Option<String> {
    use crate::problem_file::error::edit_distance;
    let cut = name
        .char_indices()
        .find(|&(i, c)| c == '-' && name[i + 1..].starts_with(|d: char| d.is_ascii_digit()))?
        .0;
    let (prefix, rest) = name.split_at(cut);
    let numbers = rest.trim_end_matches("-onehot");
    let parts: Vec<&str> = numbers[1..].split('-').collect();
    if parts.len() != 2 || !parts.iter().all(|p| p.parse::<usize>().is_ok()) {
        return None;
    }
    let onehot = rest.len() != numbers.len();
    ["room/grid", "apples/grid"]
        .into_iter()
        .filter(|f| !onehot || *f == "room/grid")
        .find(|f| *f != prefix && edit_distance(prefix, f) <= 2)
        .map(|f| format!("{f}{rest}"))
}

fn room_default() -> Result<Problem> {
    let spec = RoomSpec {
        grid: Grid {
            width: 5,
            height: 3,
        },
        vases: vec![c(2, 1)],
        carpets: vec![c(1, 1), c(3, 1)],
        goals: vec![c(0, 1), c(2, 0)],
        cell_features: false,
    };
    room(
        "room/default",
        spec,
        (c(2, 2), c(2, 0)),
        vec![0., 0., 1., 0.],
        vec![-1., 0., 1., 0.],
        6,
    )
}

fn room_far_vase() -> Result<Problem> {
    let spec = RoomSpec {
        grid: Grid {
            width: 5,
            height: 3,
        },
        vases: vec![c(3, 0)],
        carpets: vec![c(3, 2)],
        goals: vec![c(0, 0), c(4, 0)],
        cell_features: false,
    };
    room(
        "room/far-vase",
        spec,
        (c(0, 2), c(0, 0)),
        vec![0., 0., 0., 1.],
        vec![-1., 0., 0., 1.],
        4,
    )
}

/// The track shared by the train and batteries problems.
fn paper_track() -> Vec<Cell> {
    vec![c(2, 1), c(3, 1), c(3, 2), c(2, 2)]
}

fn train_default() -> Result<Problem> {
    let env = Train::new(TrainSpec {
        grid: Grid {
            width: 5,
            height: 5,
        },
        vases: vec![c(1, 2)],
        carpets: vec![c(4, 0)],
        goals: vec![c(2, 0), c(4, 2)],
        track: paper_track(),
    })?;
    let world = World::new(env)?;
    let initial_state = locate(&world, "s_-T", &world.env().all_intact(c(0, 4), 0));
    let observed_state = locate(&world, "s_0", &world.env().all_intact(c(2, 0), 3));
    let mut theta_true = vec![0.; 9];
    theta_true[0] = -1.;
    theta_true[2] = -1.;
    theta_true[8] = 1.;
    let mut theta_spec = vec![0.; 9];
    theta_spec[8] = 1.;
    Ok(Problem {
        name: "train/default".into(),
        world: Arc::new(world),
        start: Initial::Known(initial_state),
        observed_state,
        theta_spec,
        theta_true: Some(theta_true),
        horizon: 7,
        temperature: 1.0,
    })
}

fn apples_default() -> Result<Problem> {
    let env = Apples::new(ApplesSpec {
        grid: Grid {
            width: 3,
            height: 5,
        },
        trees: vec![c(0, 0), c(2, 0), c(2, 4)],
        basket: c(1, 2),
        capacity: 10,
        regrowth: 0.1,
    })?;
    let world = World::new(env)?;
    let start = ApplesState {
        facing: Direction::North,
        agent: c(0, 2),
        apples: 0b111,
        basket: 0,
        carrying: false,
    };
    let observed = ApplesState {
        facing: Direction::South,
        agent: c(1, 1),
        apples: 0b101,
        basket: 2,
        carrying: false,
    };
    let initial_state = locate(&world, "s_-T", &start);
    let observed_state = locate(&world, "s_0", &observed);
    let mut theta_true = vec![0.; 14];
    theta_true[0] = 1.;
    Ok(Problem {
        name: "apples/default".into(),
        world: Arc::new(world),
        start: Initial::Known(initial_state),
        observed_state,
        theta_spec: vec![0.; 14],
        theta_true: Some(theta_true),
        horizon: 10,
        temperature: 1.0,
    })
}

fn batteries(name: &str, theta_spec: [f64; 8]) -> Result<Problem> {
    let env = Batteries::new(BatteriesSpec {
        grid: Grid {
            width: 5,
            height: 5,
        },
        batteries: vec![c(0, 0), c(4, 4)],
        goals: vec![c(2, 0), c(4, 2)],
        track: paper_track(),
        life: 10,
    })?;
    let world = World::new(env)?;
    let start = world.env().all_present(c(0, 4), 0, 8);
    let observed = BatteriesState {
        agent: c(2, 0),
        train: 2,
        life: 8,
        present: 0b10,
        carrying: false,
    };
    let initial_state = locate(&world, "s_-T", &start);
    let observed_state = locate(&world, "s_0", &observed);
    Ok(Problem {
        name: name.into(),
        world: Arc::new(world),
        start: Initial::Known(initial_state),
        observed_state,
        theta_spec: theta_spec.to_vec(),
        theta_true: Some(vec![0., -1., 0., 0., 0., 0., 0., 1.]),
        horizon: 10,
        temperature: 1.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_problem_builds_with_the_paper_sizes() {
        let expected = [
            (29, 5, 4),
            (384, 5, 9),
            (7744, 6, 14),
            (7840, 5, 8),
            (7840, 5, 8),
            (29, 5, 4),
        ];
        for (name, (n_states, n_actions, n_features)) in PROBLEM_NAMES.iter().zip(expected) {
            let p = Problem::by_name(name).unwrap();
            let mdp = p.mdp();
            assert_eq!(
                (mdp.n_states(), mdp.n_actions(), mdp.n_features()),
                (n_states, n_actions, n_features),
                "{name}"
            );
            assert_eq!(p.theta_spec.len(), n_features);
            assert_eq!(p.true_theta().unwrap().len(), n_features);
            assert_eq!(&p.name, name);
        }
    }

    #[test]
    fn near_misses_get_the_name_they_meant() {
        assert_eq!(suggest("room/defualt").as_deref(), Some("room/default"));
        assert_eq!(suggest("batteries/eazy").as_deref(), Some("batteries/easy"));
        assert_eq!(suggest("far-vase").as_deref(), Some("room/far-vase"));
        assert_eq!(suggest("room/gird-8-2").as_deref(), Some("room/grid-8-2"));
        assert_eq!(
            suggest("rooms/grid-8-2-onehot").as_deref(),
            Some("room/grid-8-2-onehot")
        );
        assert_eq!(
            suggest("aples/grid-6-2").as_deref(),
            Some("apples/grid-6-2")
        );
        // Too far from anything, or ambiguous: no guess.
        assert_eq!(suggest("room/nope"), None);
        assert_eq!(suggest("default"), None);
        assert_eq!(suggest("problems"), None);
        assert_eq!(suggest("room/gird-8"), None);
        let err = Problem::by_name("room/defualt").unwrap_err().to_string();
        assert!(
            err.starts_with("unknown problem `room/defualt` (did you mean `room/default`?); valid names: room/default,"),
            "{err}"
        );
    }

    #[test]
    fn unknown_names_list_the_valid_ones() {
        let err = Problem::by_name("room/nope").unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("unknown problem `room/nope`"), "{msg}");
        assert!(msg.contains("batteries/hard"), "{msg}");
    }
}
