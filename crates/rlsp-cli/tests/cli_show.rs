//! `rlsp show` in the problem-file legend, `show --toml` round trips,
//! `check` on built-in names, and the flags shared by `infer` and `evaluate`.

use crate::common::*;

fn stdout(args: &[&str]) -> String {
    let out = rlsp(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn show_draws_maps_in_the_problem_file_legend() {
    let text = stdout(&["show", "train/default"]);
    // Goal digits and track arrows, as in problems/train-default.toml.
    assert!(text.contains(".  .  T> v  ."), "{text}");
    assert!(text.contains(".  .  A0 .  c"), "{text}");
    assert!(!text.contains('G') && !text.contains('#'), "{text}");
    let text = stdout(&["show", "batteries/hard"]);
    assert!(text.contains("T8<") && text.contains("T8>"), "{text}");
    // Goal names come from the file.
    let text = stdout(&["show", &problem_file("two-vases.toml")]);
    assert!(
        text.contains("goals: 0 = door at_goal(0,1), 1 = window at_goal(2,0)"),
        "{text}"
    );
    let v = json(&["show", &problem_file("two-vases.toml"), "--json"]);
    assert_eq!(v["goal_names"], serde_json::json!(["door", "window"]));
    assert_eq!(
        v["observed_map"],
        ".  .  A1 .  V\n0  c  V  c  .\n.  .  .  .  .\n"
    );
    assert_eq!(v["features"][0]["theta_true"], -1.0);
}

/// The six paper problems and two small families: `infer` on the file
/// `show --toml` prints gives the theta `infer` gives on the name.
#[test]
fn show_toml_round_trips_through_infer() {
    let names = rlsp::PROBLEM_NAMES.iter().copied().chain([
        "room/grid-6-2",
        "apples/grid-4-2",
        "room/grid-5-1-onehot",
    ]);
    for name in names {
        let text = stdout(&["show", name, "--toml"]);
        let file = temp_file(&format!("{}.toml", name.replace('/', "-")), &text);
        assert!(stdout(&["check", &file]).contains(": ok: "), "{name}");
        let from_name = json(&["infer", name, "--json"]);
        let from_file = json(&["infer", &file, "--json"]);
        assert_eq!(from_name["theta"], from_file["theta"], "{name}");
        assert_eq!(
            from_name["log_likelihood"], from_file["log_likelihood"],
            "{name}"
        );
        assert_eq!(
            from_file["problem"], name,
            "{name}: the file keeps the name"
        );
        // Showing the written file writes the same file again.
        assert_eq!(stdout(&["show", &file, "--toml"]), text, "{name}");
    }
}

#[test]
fn show_toml_refuses_what_a_file_cannot_hold() {
    refuses(
        "show room/grid-101-1 --toml",
        "room/grid-101-1 cannot be written as a problem file: its 101 x 101 grid has 10201 cells, more than a map's limit of 10000",
    );
    refuses(
        "show room/default --toml --json",
        "--toml cannot be used with --json",
    );
}

#[test]
fn check_accepts_built_in_names() {
    let text = stdout(&["check", "room/default"]);
    assert!(
        text.starts_with(
            "room/default: ok: room/default (room), 29 states, 5 actions, 4 features, H_A = 6"
        ),
        "{text}"
    );
    let v = json(&["check", "apples/grid-4-1", "--json"]);
    assert_eq!(v["file"], serde_json::Value::Null);
    assert_eq!(v["name"], "apples/grid-4-1");
    let v = json(&["check", &problem_file("room-default.toml"), "--json"]);
    assert!(v["file"].as_str().unwrap().ends_with("room-default.toml"));
    refuses("check room/defualt", "(did you mean `room/default`?)");
}

#[test]
fn infer_and_evaluate_name_the_inference_the_same_way() {
    let a = json(&[
        "infer",
        "room/default",
        "--inference",
        "sampling",
        "--samples",
        "300",
        "--burn-in",
        "50",
        "--json",
    ]);
    let b = json(&[
        "infer",
        "room/default",
        "--method",
        "sampling",
        "--samples",
        "300",
        "--burn-in",
        "50",
        "--json",
    ]);
    assert_eq!(a["method"], "sampling");
    assert_eq!(a["theta"], b["theta"]);
    refuses(
        "infer room/default --method magic",
        "--method does not take `magic`; give one of: gradient-ascent, sampling",
    );
    refuses(
        "evaluate room/default --method rlsp --inference magic",
        "--inference does not take `magic`; give one of: gradient-ascent, sampling",
    );
    let help = stdout(&["infer", "--help"]);
    assert!(
        help.contains("--inference <INFERENCE>") && help.contains("[alias: --method]"),
        "{help}"
    );
    assert!(
        help.contains("How the posterior is explored: its mode"),
        "{help}"
    );
    let help = stdout(&["evaluate", "--help"]);
    assert!(
        help.contains("How the posterior is explored: its mode"),
        "{help}"
    );
}

#[test]
fn help_texts_show_defaults_and_every_combination() {
    for cmd in ["infer", "evaluate"] {
        let help = stdout(&[cmd, "--help"]);
        let combine = &help[help.find("--combine <COMBINE>").unwrap()..];
        let summary: String = combine.lines().take(3).collect();
        assert!(
            summary.contains("additive") && summary.contains("bayesian"),
            "{cmd}: {summary}"
        );
        for default in [
            "[default: additive]",
            "[default: gradient-ascent]",
            "[default: 0.1]",
            "[default: 50]",
        ] {
            assert!(help.contains(default), "{cmd}: {default}");
        }
    }
}
