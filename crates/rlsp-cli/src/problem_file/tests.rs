//! The shipped paper problems equal the built-ins; every error has its exact
//! message.

use super::*;

/// `problems/<file>` relative to the workspace root.
pub(crate) fn shipped(file: &str) -> (String, String) {
    let path = format!("{}/../../problems/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    (format!("problems/{file}"), text)
}

/// The shipped files of the six paper problems, with their built-in names.
pub(crate) const PAPER_FILES: [(&str, &str); 6] = [
    ("room/default", "room-default.toml"),
    ("train/default", "train-default.toml"),
    ("apples/default", "apples-default.toml"),
    ("batteries/easy", "batteries-easy.toml"),
    ("batteries/hard", "batteries-hard.toml"),
    ("room/far-vase", "room-far-vase.toml"),
];

#[test]
fn every_paper_file_builds_the_built_in_mdp() {
    for (name, file) in PAPER_FILES {
        let (path, text) = shipped(file);
        let got = parse(&path, &text).unwrap_or_else(|e| panic!("{e}"));
        assert!(!got.uniform_start, "{file}");
        let (a, b) = (&got.problem, &Problem::by_name(name).unwrap());
        assert_eq!(a.world.kind(), b.world.kind(), "{file}");
        let (ma, mb) = (a.mdp(), b.mdp());
        assert_eq!(ma.n_states(), mb.n_states(), "{file}");
        assert_eq!(ma.n_actions(), mb.n_actions(), "{file}");
        assert_eq!(ma.noop(), mb.noop(), "{file}");
        assert_eq!(ma.is_deterministic(), mb.is_deterministic(), "{file}");
        assert_eq!(ma.n_transitions(), mb.n_transitions(), "{file}");
        for s in 0..ma.n_states() {
            for act in 0..ma.n_actions() {
                let ra: Vec<_> = ma.successors(s, act).iter().collect();
                let rb: Vec<_> = mb.successors(s, act).iter().collect();
                assert_eq!(ra, rb, "{file}: state {s} action {act}");
            }
        }
        assert_eq!(ma.features(), mb.features(), "{file}");
        assert_eq!(ma.feature_names(), mb.feature_names(), "{file}");
        assert_eq!(a.initial_state, b.initial_state, "{file}");
        assert_eq!(a.observed_state, b.observed_state, "{file}");
        assert_eq!(a.theta_spec, b.theta_spec, "{file}");
        assert_eq!(a.theta_true, b.theta_true, "{file}");
        assert_eq!(a.horizon, b.horizon, "{file}");
        assert_eq!(
            a.world.render(a.observed_state),
            b.world.render(b.observed_state)
        );
    }
}

/// The room/default file with one substring replaced.
fn room_with(from: &str, to: &str) -> String {
    let (_, text) = shipped("room-default.toml");
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

fn error(text: &str) -> String {
    match parse("x.toml", text) {
        Ok(_) => panic!("parsed:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_two_vases_example_builds() {
    let (path, text) = shipped("two-vases.toml");
    let p = parse(&path, &text).unwrap();
    assert_eq!(p.goal_names, ["door", "window"]);
    assert_eq!(p.problem.mdp().n_features(), 4);
}
