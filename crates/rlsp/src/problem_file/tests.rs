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

/// Asserts that two problems are the same problem: world kind, states and
/// their numbering, transitions, features, s_{-T}, s_0, thetas, horizon,
/// temperature, and the drawing of s_0.
pub(crate) fn assert_same_problem(a: &Problem, b: &Problem, what: &str) {
    assert_eq!(a.world.kind(), b.world.kind(), "{what}");
    let (ma, mb) = (a.mdp(), b.mdp());
    assert_eq!(ma.n_states(), mb.n_states(), "{what}");
    assert_eq!(ma.n_actions(), mb.n_actions(), "{what}");
    assert_eq!(ma.noop(), mb.noop(), "{what}");
    assert_eq!(ma.is_deterministic(), mb.is_deterministic(), "{what}");
    assert_eq!(ma.n_transitions(), mb.n_transitions(), "{what}");
    for s in 0..ma.n_states() {
        for act in 0..ma.n_actions() {
            let ra: Vec<_> = ma.successors(s, act).iter().collect();
            let rb: Vec<_> = mb.successors(s, act).iter().collect();
            assert_eq!(ra, rb, "{what}: state {s} action {act}");
        }
    }
    assert_eq!(ma.features(), mb.features(), "{what}");
    assert_eq!(ma.feature_names(), mb.feature_names(), "{what}");
    assert_eq!(a.start, b.start, "{what}");
    assert_eq!(a.observed_state, b.observed_state, "{what}");
    assert_eq!(a.theta_spec, b.theta_spec, "{what}");
    assert_eq!(a.theta_true, b.theta_true, "{what}");
    assert_eq!(a.horizon, b.horizon, "{what}");
    assert_eq!(a.temperature, b.temperature, "{what}");
    assert_eq!(
        a.world.render(a.observed_state),
        b.world.render(b.observed_state),
        "{what}"
    );
}

#[test]
fn every_paper_file_builds_the_built_in_mdp() {
    for (name, file) in PAPER_FILES {
        let (path, text) = shipped(file);
        let got = parse(&path, &text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(got.problem.temperature, 1.0, "{file}");
        assert_same_problem(&got.problem, &Problem::by_name(name).unwrap(), file);
    }
}

/// A shipped file with the first `n` occurrences of a substring replaced.
fn edited(file: &str, from: &str, to: &str, n: usize) -> String {
    let (_, text) = shipped(file);
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, n)
}

/// The room/default file with one substring replaced.
fn room_with(from: &str, to: &str) -> String {
    edited("room-default.toml", from, to, 1)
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

#[test]
fn unknown_map_characters_list_the_legend() {
    let text = room_with("0  c  V  c  .\n.  .  .", "0  c  Q  c  .\n.  .  .");
    assert_eq!(
        error(&text),
        "x.toml:14:7: unknown map character 'Q' for a room problem (expected one of: . A V x c 0-9)"
    );
    // A train character in a room.
    let text = room_with(".  .  A  .  .", ".  .  A  T  .");
    assert_eq!(
        error(&text),
        "x.toml:10:10: unknown map character 'T' for a room problem (expected one of: . A V x c 0-9)"
    );
}

#[test]
fn ragged_rows_are_refused() {
    let text = room_with("0  c  V  c  .\n.  .  .", "0  c  V  c\n.  .  .");
    assert_eq!(
        error(&text),
        "x.toml:14:1: ragged map: row 2 of the s_0 map has 4 cells but row 1 has 5"
    );
}

#[test]
fn fixed_objects_must_agree_between_the_maps() {
    // The tree at (2,4) moved to (1,4) in s_0.
    let text = edited(
        "apples-default.toml",
        ".  .  @\n\"\"\"\n\n",
        ".  @  .\n\"\"\"\n\n",
        1,
    );
    assert_eq!(
        error(&text),
        "x.toml:22:4: the two maps disagree on fixed objects at (1,4): s_-T has nothing, s_0 has a tree"
    );
    // The vase vanished from s_0.
    let text = room_with("0  c  V  c  .\n.  .  .", "0  c  .  c  .\n.  .  .");
    assert_eq!(
        error(&text),
        "x.toml:14:7: the two maps disagree on fixed objects at (2,1): s_-T has a vase, s_0 has nothing"
    );
    let text = room_with(".  .  A1 .  .", ".  .  A1 .  .  .");
    assert_eq!(
        error(&text),
        "x.toml:14:1: ragged map: row 2 of the s_0 map has 5 cells but row 1 has 6"
    );
}

#[test]
fn the_agent_must_appear_once_and_not_on_a_vase() {
    let text = room_with(".  .  A  .  .", ".  .  .  .  .");
    assert_eq!(
        error(&text),
        "x.toml:7:11: the s_-T map has no agent (write A in its cell)"
    );
    let text = room_with(".  .  A  .  .", ".  .  A  .  A");
    assert_eq!(
        error(&text),
        "x.toml:10:13: second agent in the s_-T map at (4,2); the first is at (2,2) and a map has exactly one"
    );
    let text = room_with(".  .  A1 .  .", ".  .  A1 .  .").replacen(
        "0  c  V  c  .\n.  .  .",
        "0  c  AV c  .\n.  .  .",
        1,
    );
    assert_eq!(
        error(&text),
        "x.toml:14:7: second agent in the s_0 map at (2,1); the first is at (2,0) and a map has exactly one"
    );
    let text = room_with("0  c  V  c  .\n.  .  A", "0  c  AV c  .\n.  .  .");
    assert_eq!(
        error(&text),
        "x.toml:9:7: the agent at (2,1) stands on an intact vase (stepping on a vase breaks it: write 'Ax')"
    );
    let text = edited("apples-default.toml", "^  B0", ".  B0^", 1);
    assert_eq!(
        error(&text),
        "x.toml:13:4: the agent at (1,2) stands on the basket (the basket is impassable)"
    );
}

#[test]
fn the_track_must_be_a_cycle() {
    // (3,2) points north, back to (3,1).
    let text = edited("train-default.toml", "<  1", "^  1", 2);
    assert_eq!(
        error(&text),
        "x.toml:19:10: the track is not a cycle: the arrow at (3,2) leads back to (3,1), which the track already passed, not to its start (2,1)"
    );
    let text =
        edited("train-default.toml", "T> v  .", "T> >  .", 1).replacen(">  v  .", ">  >  .", 1);
    assert_eq!(
        error(&text),
        "x.toml:18:10: the track is not a cycle: the arrow at (3,1) leads to (4,1), which is not a track cell"
    );
    let text = edited("train-default.toml", ".  .  .  .  .", "^  .  .  .  .", 2);
    assert_eq!(
        error(&text),
        "x.toml:20:1: the track is not a cycle: the loop from (2,1) has 4 cells and misses the track cell (0,3)"
    );
}

#[test]
fn theta_names_must_exist_and_the_nearest_is_suggested() {
    let text = room_with("\"broken_vases\" = -1.0", "\"brokn_vases\" = -1.0");
    assert_eq!(
        error(&text),
        "x.toml:20:10: unknown feature `brokn_vases` in theta.true (did you mean `broken_vases`?); valid names: broken_vases, on_carpet, at_goal(0,1), at_goal(2,0), goal:0, goal:1"
    );
    let text = room_with(
        "\"at_goal(0,1)\" = 1.0 }",
        "\"goal:0\" = 1.0, \"at_goal(0,1)\" = 2.0 }",
    );
    assert_eq!(
        error(&text),
        "x.toml:19:26: `at_goal(0,1)` in theta.spec names the same feature as `goal:0`"
    );
}

#[test]
fn numbers_must_be_in_range_and_finite() {
    let cases = [
        (
            "horizon = 6",
            "horizon = -6",
            "x.toml:4:11: horizon must be a non-negative whole number, got -6",
        ),
        (
            "horizon = 6",
            "horizon = 100000",
            "x.toml:4:11: horizon must be at most 10000, got 100000",
        ),
        (
            "horizon = 6",
            "horizon = 6\ntemperature = 0",
            "x.toml:5:15: temperature must be a positive finite number, got 0",
        ),
        (
            "horizon = 6",
            "horizon = 6\ntemperature = inf",
            "x.toml:5:15: temperature must be a positive finite number, got inf",
        ),
        (
            "horizon = 6",
            "horizon = 6\ntemperature = 1e-320",
            "x.toml:5:15: temperature must be at least 1e-300, got 1e-320",
        ),
        (
            "\"broken_vases\" = -1.0",
            "\"broken_vases\" = nan",
            "x.toml:20:27: theta.true weight of `broken_vases` must be a finite number, got NaN",
        ),
        (
            "\"broken_vases\" = -1.0",
            "\"broken_vases\" = -inf",
            "x.toml:20:27: theta.true weight of `broken_vases` must be a finite number, got -inf",
        ),
        (
            "horizon = 6",
            "horizon = 6.5",
            "x.toml:4:11: invalid type: floating point `6.5`, expected i64",
        ),
        (
            "horizon = 6",
            "horizon = 6\ncapacity = 3",
            "x.toml:5:12: `capacity` applies to apples problems, not room",
        ),
    ];
    for (from, to, want) in cases {
        assert_eq!(error(&room_with(from, to)), want, "{to}");
    }
    let apples = [
        (
            "regrowth = 0.1",
            "regrowth = 1.5",
            "x.toml:5:12: regrowth must be a probability in [0, 1], got 1.5",
        ),
        (
            "regrowth = 0.1",
            "regrowth = nan",
            "x.toml:5:12: regrowth must be a probability in [0, 1], got NaN",
        ),
        (
            "capacity = 10",
            "capacity = -1",
            "x.toml:4:12: capacity must be a non-negative whole number, got -1",
        ),
        (
            "capacity = 10",
            "capacity = 1",
            "x.toml:20:4: the basket at (1,2) holds 2 apples, more than its capacity of 1",
        ),
    ];
    for (from, to, want) in apples {
        assert_eq!(
            error(&edited("apples-default.toml", from, to, 1)),
            want,
            "{to}"
        );
    }
    let text = edited("batteries-hard.toml", "life = 10", "life = 0", 1);
    assert_eq!(
        error(&text),
        "x.toml:4:8: life must be a whole number of at least 1, got 0"
    );
    let text = edited("batteries-hard.toml", "life = 10", "life = 8", 1);
    assert_eq!(
        error(&text),
        "x.toml:11:7: the train at (2,1) has remaining life 8, out of range: with life = 8 it runs 0..=7"
    );
}

#[test]
fn an_unreachable_observed_state_is_refused() {
    let text = room_with("horizon = 6", "horizon = 1");
    assert_eq!(
        error(&text),
        "x.toml:12:12: s_0 is unreachable from s_-T in exactly horizon = 1 actions: no trajectory of Alice's ends in it"
    );
    // Long horizons are checked through the period of the reachable sets
    // (how fast is the benchmark's business, not a test's).
    let text = edited("train-default.toml", "horizon = 7", "horizon = 9999", 1);
    assert!(parse("x.toml", &text).is_ok());
}

#[test]
fn state_spaces_too_large_to_enumerate_are_refused_before_enumerating() {
    let row = |c: &str| format!("A {}", vec![c; 24].join(" "));
    let text = format!(
        "kind = \"room\"\nhorizon = 1\ninitial = \"{}\"\nobserved = \"{}\"\n[theta]\ntrue = {{}}\n",
        row("V"),
        row("V")
    );
    assert_eq!(
        error(&text),
        "x.toml:4:12: the state space is too large to enumerate: 419430400 combinations of state variables (25 cells x 2^24 vase states), limit 10000000"
    );
    let wide = format!("A{}", " .".repeat(20_000));
    let text = format!("kind = \"room\"\nhorizon = 1\nstart = \"uniform\"\nobserved = \"{wide}\"\n[theta]\ntrue = {{}}\n");
    assert_eq!(
        error(&text),
        "x.toml:4:12: the s_0 map has 20001 x 1 cells, more than the limit of 10000"
    );
}

#[test]
fn other_mistakes_name_their_place() {
    let cases = [
        ("kind = \"room\"", "kind = \"rom\"", "x.toml:3:8: unknown variant `rom`, expected one of `room`, `train`, `apples`, `batteries`"),
        ("horizon = 6", "horizon = 6\nstart = \"uniform\"", "x.toml:8:11: give either an `initial` map or start = \"uniform\", not both"),
        ("horizon = 6", "horizon = 6\nstart = \"sometimes\"", "x.toml:5:9: start must be \"known\" or \"uniform\", got \"sometimes\""),
        (".  .  1  .  .\n0", ".  .  1  .  0\n0", "x.toml:13:13: the two maps disagree on fixed objects at (4,0): s_-T has goal 0, s_0 has nothing"),
        ("horizon = 6", "horizon = 6\ngoals = [\"door\"]", "x.toml:5:9: `goals` names 1 goals but the map numbers 2"),
        ("horizon = 6", "horizon = 6\ngoals = [\"door\", \"door\"]", "x.toml:5:9: goal name \"door\" in `goals` is given twice"),
        ("horizon = 6", "horizon = 6\ngoals = [\"door\", \"1\"]", "x.toml:5:9: goal name \"1\" in `goals` must be a non-empty name that is not a number"),
    ];
    for (from, to, want) in cases {
        assert_eq!(error(&room_with(from, to)), want, "{to}");
    }
    let text =
        room_with(".  .  1  .  .", ".  .  2  .  .").replacen(".  .  A1 .  .", ".  .  A2 .  .", 1);
    assert_eq!(
        error(&text),
        "x.toml:13:7: goal 2 is numbered but goal 1 is missing; number goals 0, 1, 2, ... in feature order"
    );
    let text = room_with("initial = \"\"\"", "initial_map = \"\"\"");
    assert!(
        error(&text).starts_with("x.toml:7:1: unknown field `initial_map`, expected one of"),
        "{}",
        error(&text)
    );
    assert_eq!(
        error("kind = \"room\"\n"),
        "x.toml:1:1: missing field `horizon`"
    );
    let e = load("/nonexistent/x.toml").unwrap_err();
    assert_eq!(
        e.to_string(),
        "cannot read problem file /nonexistent/x.toml"
    );
}

#[test]
fn a_uniform_start_needs_no_initial_map() {
    let text = room_with("horizon = 6", "horizon = 6\nstart = \"uniform\"");
    let i = text.find("initial").unwrap();
    let j = text.find("observed").unwrap();
    let text = format!("{}{}", &text[..i], &text[j..]);
    let p = parse("x.toml", &text).unwrap();
    assert_eq!(p.problem.start, crate::Initial::Uniform);
    assert_eq!(p.problem.initial_state(), None);
}

#[test]
fn the_largest_maps_parse_in_linear_time() {
    // 100 x 100 cells, the map limit; the agent walks 99 cells east.
    let row = |first: &str| format!("{first}{}\n", " .".repeat(99));
    let body = |first: &str| format!("{}{}", row(first), row(".").repeat(99));
    let init = body("A");
    let obs = format!("{}{}", ". ".repeat(99) + "A\n", row(".").repeat(99));
    let text = format!(
        "kind = \"room\"\nhorizon = 99\ninitial = \"\"\"\n{init}\"\"\"\nobserved = \"\"\"\n{obs}\"\"\"\n[theta]\ntrue = {{}}\n"
    );
    let started = std::time::Instant::now();
    let p = parse("x.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p.problem.mdp().n_states(), 10_000);
    assert!(
        started.elapsed().as_secs_f64() < 2.0,
        "{:?}",
        started.elapsed()
    );
    let huge = format!("# {}\n", "x".repeat(1 << 20));
    assert_eq!(
        error(&huge),
        "x.toml:1:1: the file has 1048579 bytes, more than the limit of 1048576"
    );
}

#[test]
fn state_marks_reach_the_states() {
    // The agent on the broken vase.
    let text = room_with(".  .  A1 .  .\n0  c  V", ".  .  1  .  .\n0  c  Ax");
    let p = parse("x.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    let mdp = p.problem.mdp();
    assert_eq!(mdp.state_features(p.problem.observed_state).get(0), 1.0);
    assert_eq!(
        mdp.state_features(p.problem.initial_state().unwrap())
            .get(0),
        0.0
    );
    // Alice carrying the apple she picked from (0,0), facing it.
    let text = edited(
        "apples-default.toml",
        "@  .  o\n.  v  .\n.  B2 .",
        "o  .  @\n^+ .  .\n.  B0 .",
        1,
    );
    let p = parse("x.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    let f = p.problem.mdp().state_features(p.problem.observed_state);
    assert_eq!((f.get(0), f.get(1), f.get(2)), (0.0, 2.0, 1.0));
    // Alice stepped in front of the train at (3,2) on step 6; it stays there.
    let text = edited("train-default.toml", ".  .  A0 .  c", ".  .  0  .  c", 1).replacen(
        ".  V  T^ <  1",
        ".  V  ^  At< 1",
        1,
    );
    let p = parse("x.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    let f = p.problem.mdp().state_features(p.problem.observed_state);
    // train_broken, then the train's one-hot cell (3,2), third on the track.
    assert_eq!((f.get(2), f.get(5)), (1.0, 1.0));
}

#[test]
fn track_start_sets_the_track_order() {
    let text = edited(
        "train-default.toml",
        "horizon = 7",
        "horizon = 7\ntrack_start = [3, 1]",
        1,
    );
    let p = parse("x.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    let names = p.problem.mdp().feature_names();
    assert_eq!(
        names[3..7],
        [
            "train_at(3,1)",
            "train_at(3,2)",
            "train_at(2,2)",
            "train_at(2,1)"
        ]
    );
    let text = edited(
        "train-default.toml",
        "horizon = 7",
        "horizon = 7\ntrack_start = [0, 0]",
        1,
    );
    assert_eq!(
        error(&text),
        "x.toml:4:15: track_start (0,0) is not a track cell"
    );
}
