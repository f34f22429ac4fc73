//! The `rlsp` binary with problem files.

use crate::common::*;

#[test]
fn every_paper_file_infers_the_built_in_theta() {
    let pairs = [
        ("room/default", "room-default.toml"),
        ("train/default", "train-default.toml"),
        ("apples/default", "apples-default.toml"),
        ("batteries/easy", "batteries-easy.toml"),
        ("batteries/hard", "batteries-hard.toml"),
        ("room/far-vase", "room-far-vase.toml"),
    ];
    for (name, file) in pairs {
        let path = problem_file(file);
        let built_in = json(&["infer", name, "--json"]);
        let from_path = json(&["infer", &path, "--json"]);
        let from_flag = json(&["infer", "--problem-file", &path, "--json"]);
        assert_eq!(built_in["theta"], from_path["theta"], "{file}");
        assert_eq!(built_in["theta"], from_flag["theta"], "{file}");
        assert_eq!(built_in["feature_names"], from_path["feature_names"]);
        assert_eq!(from_path["problem"], path.as_str());
    }
}

#[test]
fn every_command_accepts_a_problem_file() {
    let path = problem_file("room-default.toml");
    let a = json(&["gradient", &path, "--theta", "-1,0,1,0", "--json"]);
    let b = json(&["gradient", "room/default", "--theta", "-1,0,1,0", "--json"]);
    assert_eq!(a["gradient"], b["gradient"]);
    assert_eq!(a["log_likelihood"], b["log_likelihood"]);
    let a = json(&[
        "evaluate",
        "--problem-file",
        &path,
        "--method",
        "rlsp",
        "--json",
    ]);
    let b = json(&["evaluate", "room/default", "--method", "rlsp", "--json"]);
    assert_eq!(a["score"], b["score"]);
    let out = rlsp(&["show", &path]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("s_-T") && text.contains("broken_vases"),
        "{text}"
    );
}

#[test]
fn check_prints_size_and_features() {
    let path = problem_file("two-vases.toml");
    let v = json(&["check", &path, "--json"]);
    assert_eq!(v["name"], "room/two-vases");
    assert_eq!(v["kind"], "room");
    // 15 cells x 2^2 vase states, minus the 2 x 2 with the agent on an intact vase.
    assert_eq!(v["states"], 56);
    assert_eq!(v["features"], 4);
    assert_eq!(v["goal_names"], serde_json::json!(["door", "window"]));
    assert_eq!(v["theta_spec"], serde_json::json!([0.0, 0.0, 1.0, 0.0]));
    let out = rlsp(&["check", &path]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains(": ok: room/two-vases (room), 56 states, 5 actions, 4 features, H_A = 6, start known, deterministic"), "{text}");
    assert!(text.contains("broken_vases"), "{text}");
}

#[test]
fn bad_problem_files_give_one_line_with_file_line_and_column() {
    let text = std::fs::read_to_string(problem_file("room-default.toml"))
        .unwrap()
        .replacen("0  c  V  c  .\n.  .  .", "0  c  Q  c  .\n.  .  .", 1);
    let path = temp_file("bad.toml", &text);
    for cmd in ["check", "show", "infer"] {
        let err = fails(&[cmd, &path]);
        assert_eq!(
            err.trim_end(),
            format!("error: {path}:14:7: unknown map character 'Q' for a room problem (expected one of: . A V x c 0-9)")
        );
    }
    let missing = format!("{path}.missing.toml");
    let err = fails(&["infer", &missing]);
    assert!(
        err.starts_with(&format!("error: cannot read problem file {missing}: ")),
        "{err}"
    );
    refuses("infer room/nope", "a path to a .toml problem file");
}

#[test]
fn a_uniform_start_file_defaults_to_the_uniform_start() {
    let text = std::fs::read_to_string(problem_file("room-default.toml")).unwrap();
    let (i, j) = (
        text.find("initial").unwrap(),
        text.find("observed").unwrap(),
    );
    let text = format!("start = \"uniform\"\n{}{}", &text[..i], &text[j..]);
    let path = temp_file("uniform.toml", &text);
    let a = json(&["gradient", &path, "--theta", "-1,0,1,0", "--json"]);
    let b = json(&[
        "gradient",
        "room/default",
        "--theta",
        "-1,0,1,0",
        "--start",
        "uniform",
        "--json",
    ]);
    assert_eq!(a["log_likelihood"], b["log_likelihood"]);
    let err = fails(&["infer", &path, "--start", "known"]);
    assert!(
        err.contains("has no known initial state s_-T, got known"),
        "{err}"
    );
    let out = rlsp(&["show", &path]);
    assert!(String::from_utf8(out.stdout)
        .unwrap()
        .contains("uniform over every state"));
}

#[test]
fn a_file_temperature_is_the_default() {
    let text = std::fs::read_to_string(problem_file("room-default.toml"))
        .unwrap()
        .replacen("horizon = 6", "horizon = 6\ntemperature = 0.5", 1);
    let path = temp_file("warm.toml", &text);
    let a = json(&["gradient", &path, "--theta", "-1,0,1,0", "--json"]);
    let b = json(&[
        "gradient",
        "room/default",
        "--theta",
        "-1,0,1,0",
        "--temperature",
        "0.5",
        "--json",
    ]);
    assert_eq!(a["log_likelihood"], b["log_likelihood"]);
    let c = json(&[
        "gradient",
        &path,
        "--theta",
        "-1,0,1,0",
        "--temperature",
        "0.5",
        "--json",
    ]);
    assert_eq!(a["log_likelihood"], c["log_likelihood"]);
}
