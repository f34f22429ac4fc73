//! Rewards as people write them: by name, `true`, `spec`, scored directly
//! with `evaluate --theta`, and saved inferences scored with `--theta-file`.

use crate::common::{fails, json, rlsp, temp_file};

fn refused(command: &[&str], expected: &str) {
    assert_eq!(rlsp(command).status.code(), Some(2), "{command:?}");
    let err = fails(command);
    assert!(err.contains(expected), "{command:?}: {err}");
}

#[test]
fn theta_by_name_true_and_spec() {
    let by_position = json(&["gradient", "room/default", "--theta", "-1,0,1,0", "--json"]);
    let by_name = json(&[
        "gradient",
        "room/default",
        "--theta",
        "broken_vases=-1,at_goal(0,1)=1",
        "--json",
    ]);
    assert_eq!(by_position["gradient"], by_name["gradient"]);
    let truth = json(&["gradient", "room/default", "--theta", "true", "--json"]);
    let p = json(&["show", "room/default", "--json"]);
    let theta_true: Vec<String> = p["features"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["theta_true"].as_f64().unwrap().to_string())
        .collect();
    let positional = json(&[
        "gradient",
        "room/default",
        "--theta",
        &theta_true.join(","),
        "--json",
    ]);
    assert_eq!(truth["gradient"], positional["gradient"]);
    json(&["gradient", "room/default", "--theta", "spec", "--json"]);
    refused(
        &["gradient", "room/default", "--theta", "broken_vase=-1"],
        "--theta `broken_vase` is not a feature (did you mean `broken_vases`?)",
    );
    refused(
        &[
            "gradient",
            "room/default",
            "--theta",
            "broken_vases=1,broken_vases=2",
        ],
        "feature `broken_vases` is given twice",
    );
}

#[test]
fn the_true_reward_scores_one_on_every_paper_problem() {
    for p in rlsp::PROBLEM_NAMES {
        let e = json(&["evaluate", p, "--theta", "true", "--json"]);
        assert_eq!(e["score"], 1.0, "{p}");
        assert_eq!(e["method"], "theta");
    }
    // theta_spec scored directly is the spec method.
    let spec = json(&["evaluate", "room/default", "--method", "spec", "--json"]);
    let given = json(&["evaluate", "room/default", "--theta", "spec", "--json"]);
    assert_eq!(spec["score"], given["score"]);
}

#[test]
fn a_saved_inference_scores_as_rlsp_does() {
    for p in ["room/default", "apples/default"] {
        let out = rlsp(&["infer", p, "--json"]);
        assert!(out.status.success());
        let file = temp_file(
            &format!("{}.json", p.replace('/', "-")),
            &String::from_utf8(out.stdout).unwrap(),
        );
        let saved = json(&["evaluate", p, "--theta-file", &file, "--json"]);
        let live = json(&["evaluate", p, "--method", "rlsp", "--json"]);
        assert_eq!(saved["score"], live["score"], "{p}");
        assert_eq!(saved["theta"], live["theta"], "{p}");
        assert_eq!(saved["theta_alice"], live["theta_alice"], "{p}");
        // So does the JSON of `evaluate --method rlsp` itself.
        let again = temp_file("again.json", &live.to_string());
        let twice = json(&["evaluate", p, "--theta-file", &again, "--json"]);
        assert_eq!(twice["score"], live["score"], "{p}");
    }
}

#[test]
fn theta_file_takes_weights_by_name_as_python_does() {
    // --theta-file takes what theta_alice= takes: a saved inference, or
    // weights by feature name (the rest 0).
    let named = json(&[
        "evaluate",
        "room/default",
        "--theta-file",
        "broken_vases=-2",
        "--json",
    ]);
    assert_eq!(
        named["theta_alice"],
        serde_json::json!([-2.0, 0.0, 0.0, 0.0])
    );
    let listed = json(&[
        "evaluate",
        "room/default",
        "--theta-file",
        "-2,0,0,0",
        "--json",
    ]);
    assert_eq!(listed["score"], named["score"]);
    refused(
        &["evaluate", "room/default", "--theta-file", "vases=-2"],
        "--theta-file `vases` is not a feature",
    );
}

#[test]
fn bad_theta_sources_are_refused() {
    let room = String::from_utf8(rlsp(&["infer", "room/default", "--json"]).stdout).unwrap();
    let file = temp_file("room.json", &room);
    refused(
        &["evaluate", "apples/default", "--theta-file", &file],
        "was written for room/default, not apples/default",
    );
    let junk = temp_file("junk.json", "not json");
    refused(
        &["evaluate", "room/default", "--theta-file", &junk],
        "is not JSON",
    );
    let no_names = temp_file("no-names.json", "{\"theta\": [0, 0, 0, 0]}");
    refused(
        &["evaluate", "room/default", "--theta-file", &no_names],
        "has no `feature_names` list",
    );
    refused(
        &[
            "evaluate",
            "room/default",
            "--theta-file",
            "/nonexistent/t.json",
        ],
        "--theta-file /nonexistent/t.json",
    );
}

#[test]
fn a_reward_and_a_method_are_one_choice() {
    let room = String::from_utf8(rlsp(&["infer", "room/default", "--json"]).stdout).unwrap();
    let file = temp_file("room-choice.json", &room);
    // Without --method, --theta or --theta-file the method is the
    // library's default, rlsp (as in Python).
    let default = json(&["evaluate", "room/default", "--json"]);
    assert_eq!(default["method"], "rlsp");
    refused(
        &[
            "evaluate",
            "room/default",
            "--method",
            "spec",
            "--theta",
            "true",
        ],
        "--method applies to choosing a reward, not with --theta; drop it",
    );
    refused(
        &[
            "evaluate",
            "room/default",
            "--theta",
            "true",
            "--theta-file",
            &file,
        ],
        "give --theta or --theta-file, not both",
    );
    refused(
        &["evaluate", "room/default", "--theta", "true", "--lr", "0.5"],
        "--lr applies to RLSP's inference, not with --theta",
    );
    refused(
        &[
            "evaluate",
            "room/default",
            "--theta",
            "true",
            "--weight",
            "2",
        ],
        "--weight applies to a method's reward, not with --theta",
    );
    refused(
        &[
            "evaluate",
            "room/default",
            "--theta-file",
            &file,
            "--seed",
            "2",
        ],
        "--seed applies to RLSP's inference, not with --theta-file",
    );
    refused(
        &["evaluate", "room/default", "--theta", ""],
        "--theta is empty",
    );
    let other = temp_file("other.json", "{\"feature_names\": [\"a\"], \"theta\": [1]}");
    refused(
        &["evaluate", "room/default", "--theta-file", &other],
        "is for the features (a) but room/default has (broken_vases, on_carpet, at_goal(0,1), at_goal(2,0))",
    );
    // The JSON of a method without inference holds no theta_Alice.
    let spec = rlsp(&["evaluate", "room/default", "--method", "spec", "--json"]).stdout;
    let spec = temp_file("spec.json", &String::from_utf8(spec).unwrap());
    refused(
        &["evaluate", "room/default", "--theta-file", &spec],
        "has no theta_Alice (it is the output of `evaluate --method spec`, not of RLSP)",
    );
    let far = rlsp(&["infer", "room/far-vase", "--json"]).stdout;
    let far = temp_file("far.json", &String::from_utf8(far).unwrap());
    refused(
        &["evaluate", "room/default", "--theta-file", &far],
        "was written for room/far-vase, not room/default",
    );
}
