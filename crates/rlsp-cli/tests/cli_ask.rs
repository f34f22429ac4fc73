//! `rlsp ask` and `rlsp evaluate --risk`.

use super::common::*;
use std::io::Write;
use std::process::{Command, Stdio};

/// Runs `rlsp ask` with `input` on standard input.
fn ask_with_input(args: &[&str], input: &str) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rlsp"))
        .arg("ask")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

#[test]
fn simulated_answers_give_the_contract_fields() {
    let v = json(&["ask", "room/far-vase", "--queries", "2", "--json"]);
    let rounds = v["rounds"].as_array().unwrap();
    assert_eq!(rounds.len(), 2);
    for r in rounds {
        assert!(r["question"].is_string() && r["answer"].is_string(), "{r}");
        assert!(r["score"].is_f64(), "{r}");
    }
    assert!(v["initial_score"].as_f64().unwrap() < 0.9, "{v}");
    assert!((v["score"].as_f64().unwrap() - 1.0).abs() < 1e-9, "{v}");
    assert!(v["error"].is_null());
    // The same seed, the same session.
    assert_eq!(
        v,
        json(&["ask", "room/far-vase", "--queries", "2", "--json"])
    );
}

#[test]
fn typed_answers_are_read_from_standard_input() {
    let out = ask_with_input(
        &[
            "room/far-vase",
            "--answers",
            "interactive",
            "--questions",
            "features",
            "--queries",
            "1",
            "--json",
        ],
        "bad\n",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["rounds"][0]["answer"], "bad");
    assert!(v["rounds"][0]["question"]
        .as_str()
        .unwrap()
        .contains("broken_vases"));
    assert!((v["score"].as_f64().unwrap() - 1.0).abs() < 1e-9, "{v}");
    // A comparison shows both outcomes drawn.
    let out = ask_with_input(
        &[
            "room/far-vase",
            "--answers",
            "interactive",
            "--queries",
            "1",
        ],
        "B\n",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("A (where the robot ends)") && err.contains("your answer (A/B)"),
        "{err}"
    );
}

#[test]
fn an_unreadable_reply_asks_again_and_the_session_goes_on() {
    let args = [
        "room/far-vase",
        "--answers",
        "interactive",
        "--queries",
        "3",
        "--json",
    ];
    let out = ask_with_input(&args, "I prefer B\n\nB\nA\n  b \n");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let answers: Vec<&str> = v["rounds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["answer"].as_str().unwrap())
        .collect();
    assert_eq!(answers, ["B", "A", "B"], "{v}");
    assert!(v["error"].is_null(), "{v}");
    // Each slip is named, with the replies allowed, and the question is
    // asked again: three prompts for the first question.
    assert!(
        err.contains("\"I prefer B\" is not an answer: type A or B (or 1 or 2)")
            && err.contains("an empty line is not an answer: type A or B"),
        "{err}"
    );
    let first = &err[..err.find("question 2:").unwrap()];
    assert_eq!(first.matches("your answer (A/B): ").count(), 3, "{err}");
    assert!(!err.contains("--answers"), "{err}");
    // Without --json, the round after a typed answer does not print the
    // question again (the prompt showed it).
    let out = ask_with_input(&args[..5], "B\nA\nB\n");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("question 1: answered B ("), "{text}");
    assert!(!text.contains("Which do you prefer"), "{text}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("Which do you prefer"));
}

#[test]
fn the_end_of_the_input_keeps_the_answers_given() {
    for input in ["B\nmaybe\n", "B\n"] {
        let out = ask_with_input(
            &[
                "room/far-vase",
                "--answers",
                "interactive",
                "--queries",
                "3",
                "--json",
            ],
            input,
        );
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        let last = err.trim_end().lines().last().unwrap();
        let expected = "the input ended before an answer (A/B)";
        assert_eq!(last, format!("error: question 2: {expected}"), "{err}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["rounds"].as_array().unwrap().len(), 1, "{v}");
        assert_eq!(v["rounds"][0]["answer"], "B");
        assert!(v["error"].as_str().unwrap().contains(expected));
    }
}

#[test]
fn bad_ask_options_are_refused_in_one_line() {
    refuses(
        "ask room/far-vase --queries 0",
        "--queries must be a whole number between 1 and 1000, got 0",
    );
    refuses("ask room/far-vase --acquisition best", "--acquisition");
    refuses("ask room/far-vase --questions any", "--questions");
    refuses(
        "ask room/far-vase --inference gradient",
        "--inference must be nuts, laplace or sampling",
    );
    refuses(
        "ask room/far-vase --candidates 0",
        "--candidates must be a whole number at least 1, got 0",
    );
    refuses(
        "ask room/far-vase --risk cvar:2",
        "--risk must be mean, cvar:ALPHA",
    );
}

#[test]
fn the_cautious_robot_walks_around_the_far_vase() {
    let plain = json(&["evaluate", "room/far-vase", "--inference", "nuts", "--json"]);
    let cautious = json(&[
        "evaluate",
        "room/far-vase",
        "--inference",
        "nuts",
        "--risk",
        "cvar:0.1",
        "--json",
    ]);
    assert!(plain["score"].as_f64().unwrap() < 0.9);
    assert!(
        (cautious["score"].as_f64().unwrap() - 1.0).abs() < 1e-9,
        "{cautious}"
    );
    refuses(
        "evaluate room/far-vase --risk cvar:0.1",
        "--risk applies to an inference with posterior draws",
    );
}
