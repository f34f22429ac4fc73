//! Written files build the problems they were written from.

use super::super::tests::{assert_same_problem, shipped, PAPER_FILES};
use super::*;

/// Writes `p`, parses the text back and checks it is the same problem.
fn round_trip(p: &Problem, goal_names: &[String]) -> String {
    let text = to_toml(p, goal_names).unwrap_or_else(|e| panic!("{e}"));
    let back = super::super::parse("written.toml", &text)
        .unwrap_or_else(|e| panic!("{}: {e}\n{text}", p.name));
    assert_same_problem(&back.problem, p, &p.name);
    assert_eq!(back.problem.name, p.name);
    assert_eq!(back.goal_names, goal_names, "{}", p.name);
    text
}

#[test]
fn every_paper_problem_round_trips() {
    for name in crate::PROBLEM_NAMES {
        round_trip(&Problem::by_name(name).unwrap(), &[]);
    }
}

#[test]
fn family_instances_round_trip() {
    // Small and awkward instances: vases before the path vase in reading
    // order (5-4), trees before the picked one (4-2, 6-5), one-hot features.
    for name in [
        "room/grid-5-0",
        "room/grid-5-4",
        "room/grid-12-3",
        "room/grid-8-2-onehot",
        "apples/grid-4-2",
        "apples/grid-6-5",
    ] {
        round_trip(&Problem::by_name(name).unwrap(), &[]);
    }
}

#[test]
fn written_maps_match_the_shipped_files() {
    // The shipped files draw the same states with the same legend; only
    // the spacing may differ.
    let squash = |m: &str| m.split_whitespace().collect::<Vec<_>>().join(" ");
    for (name, file) in PAPER_FILES {
        let p = Problem::by_name(name).unwrap();
        let text = to_toml(&p, &[]).unwrap();
        let (_, shipped) = shipped(file);
        let observed = |t: &str| {
            let from = t.find("observed = \"\"\"").unwrap() + 14;
            let to = from + t[from..].find("\"\"\"").unwrap();
            squash(&t[from..to])
        };
        assert_eq!(observed(&text), observed(&shipped), "{file}");
        assert_eq!(
            squash(&maps(&p, &[p.observed_state]).unwrap()[0]),
            observed(&shipped),
            "{file}"
        );
    }
}

#[test]
fn files_keep_goal_names_temperature_and_uniform_starts() {
    let (path, text) = shipped("two-vases.toml");
    let f = super::super::parse(&path, &text).unwrap();
    let written = round_trip(&f.problem, &f.goal_names);
    assert!(
        written.contains("goals = [\"door\", \"window\"]"),
        "{written}"
    );
    let mut p = Problem::by_name("train/default").unwrap();
    p.start = Initial::Uniform;
    p.temperature = 0.25;
    p.name = "a \"quoted\" name".into();
    let written = round_trip(&p, &[]);
    assert!(written.contains("start = \"uniform\""), "{written}");
    assert!(written.contains("temperature = 0.25"), "{written}");
}

#[test]
fn what_a_file_cannot_hold_is_refused_in_one_line() {
    let mut p = Problem::by_name("room/default").unwrap();
    p.theta_true = None;
    let err = to_toml(&p, &[]).unwrap_err().to_string();
    assert_eq!(
        err,
        "room/default cannot be written as a problem file: it has no theta_true, which a problem file requires"
    );
    let big = Problem::by_name("room/grid-101-1").unwrap();
    let err = to_toml(&big, &[]).unwrap_err().to_string();
    assert!(
        err.contains("10201 cells, more than a map's limit of 10000"),
        "{err}"
    );
    let tabular = Problem {
        world: std::sync::Arc::new(crate::TabularWorld::new(p.mdp().clone())),
        ..Problem::by_name("room/default").unwrap()
    };
    let err = to_toml(&tabular, &[]).unwrap_err().to_string();
    assert!(err.contains("its world is a tabular MDP"), "{err}");
    let p = Problem::by_name("room/default").unwrap();
    let err = to_toml(&p, &["one".into()]).unwrap_err().to_string();
    assert!(
        err.contains("`goals` names 1 goals but the map numbers 2"),
        "{err}"
    );
    assert!(!err.contains('\n'));
}

#[test]
fn objects_out_of_reading_order_are_refused() {
    use crate::envs::{Cell, Grid, Room, RoomSpec, World};
    let spec = RoomSpec {
        grid: Grid {
            width: 3,
            height: 1,
        },
        vases: vec![Cell::new(2, 0), Cell::new(0, 0)],
        carpets: vec![],
        goals: vec![],
        cell_features: false,
    };
    let world = World::new(Room::new(spec).unwrap()).unwrap();
    let s = world
        .index_of(&world.env().all_intact(Cell::new(1, 0)))
        .unwrap();
    let p = Problem {
        name: "shuffled".into(),
        world: std::sync::Arc::new(world),
        start: Initial::Known(s),
        observed_state: s,
        theta_spec: vec![0.0; 2],
        theta_true: Some(vec![0.0; 2]),
        horizon: 0,
        temperature: 1.0,
    };
    assert_eq!(
        to_toml(&p, &[]).unwrap_err().to_string(),
        "shuffled cannot be written as a problem file: its vases are numbered (2,0) before (0,0), not in reading order (row by row, west to east) as a problem file numbers them"
    );
    // Its maps are still drawn, for `rlsp show`.
    assert_eq!(maps(&p, &[s]).unwrap(), ["V  A  V\n"]);
}

#[test]
fn cell_features_is_a_room_key() {
    let (_, text) = shipped("train-default.toml");
    let text = text.replacen("horizon = 7", "horizon = 7\ncell_features = true", 1);
    let err = super::super::parse("x.toml", &text)
        .unwrap_err()
        .to_string();
    assert_eq!(
        err,
        "x.toml:4:17: `cell_features` applies to room problems, not train"
    );
    let (_, text) = shipped("room-default.toml");
    let text = text.replacen("horizon = 6", "horizon = 6\ncell_features = true", 1);
    let p = super::super::parse("x.toml", &text).unwrap().problem;
    assert_eq!(p.mdp().n_features(), 4 + 15);
    assert_eq!(p.mdp().feature_names()[4], "agent_at(0,0)");
}
