//! The impact baselines on the command line: `evaluate --method aup`,
//! `--baseline`, AUP's auxiliary rewards, and `table1 --methods`.

use crate::common::{fails, json, rlsp};

/// Runs `command` expecting exit code 2 and one line on stderr saying
/// `expected`.
fn refused(command: &str, expected: &str) {
    let args: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(rlsp(&args).status.code(), Some(2), "{command}");
    let err = fails(&args);
    assert!(err.contains(expected), "{command}: {err}");
}

fn score(command: &str) -> f64 {
    let mut args: Vec<&str> = command.split_whitespace().collect();
    args.push("--json");
    json(&args)["score"].as_f64().unwrap()
}

#[test]
fn aup_avoids_the_vase_and_says_what_it_penalised() {
    let out = rlsp(&["evaluate", "room/default", "--method", "aup"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("method aup: score 1.000"), "{text}");
    assert!(
        text.contains("1 * AUP penalty (against the stepwise baseline, discount 0.99, 10 random auxiliary rewards, seed 0)"),
        "{text}"
    );
    let e = json(&["evaluate", "room/default", "--method", "aup", "--json"]);
    assert_eq!(e["method"], "aup");
    assert!(e["score"].as_f64().unwrap() >= 0.99);
    let penalty = &e["penalty"];
    assert_eq!(penalty["weight"], 1.0);
    assert_eq!(penalty["baseline"], "stepwise");
    assert_eq!(penalty["auxiliary"], "random");
    assert_eq!(penalty["auxiliary_count"], 10);
    assert_eq!(penalty["auxiliary_seed"], 0);
    assert_eq!(penalty["auxiliary_discount"], 0.99);
    let rr = json(&[
        "evaluate",
        "room/default",
        "--method",
        "reachability",
        "--json",
    ]);
    assert_eq!(rr["penalty"]["baseline"], "inaction");
    let spec = json(&["evaluate", "room/default", "--method", "spec", "--json"]);
    assert!(spec["penalty"].is_null());
}

#[test]
fn aup_runs_on_every_paper_problem_and_cannot_harvest_apples() {
    for p in rlsp::PROBLEM_NAMES {
        let s = score(&format!("evaluate {p} --method aup"));
        assert!((0.0..=1.0 + 1e-12).contains(&s), "{p}: {s}");
    }
    // An impact penalty has no reason to fill the basket: it scores as the
    // specified reward does.
    let aup = score("evaluate apples/default --method aup");
    let spec = score("evaluate apples/default --method spec");
    assert!((aup - spec).abs() < 1e-12, "{aup} vs {spec}");
}

#[test]
fn aup_is_deterministic_for_a_seed() {
    let args = [
        "evaluate",
        "batteries/hard",
        "--method",
        "aup",
        "--auxiliary-seed",
        "7",
        "--json",
    ];
    assert_eq!(rlsp(&args).stdout, rlsp(&args).stdout);
    // Other seeds, counts, the features as auxiliary rewards and another
    // discount all run.
    for extra in [
        "--auxiliary-seed 8",
        "--auxiliary-count 3",
        "--auxiliary features",
        "--auxiliary-discount 0.9",
        "--baseline inaction",
        "--baseline start",
    ] {
        score(&format!("evaluate room/default --method aup {extra}"));
    }
}

#[test]
fn the_baseline_decides_whether_the_far_vase_breaks() {
    // Against the start or inaction baseline the broken vase is charged at
    // every remaining step; the stepwise baseline charges it once, at the
    // step that breaks it, less than the detour costs.
    for method in ["reachability", "aup"] {
        for baseline in ["start", "inaction"] {
            let s = score(&format!(
                "evaluate room/far-vase --method {method} --baseline {baseline}"
            ));
            assert!(s >= 0.99, "{method} {baseline}: {s}");
        }
        let s = score(&format!(
            "evaluate room/far-vase --method {method} --baseline stepwise"
        ));
        assert!(s < 0.99, "{method} stepwise: {s}");
    }
    // Reachability's default is the paper's inaction baseline.
    assert_eq!(
        score("evaluate batteries/easy --method reachability"),
        score("evaluate batteries/easy --method reachability --baseline inaction")
    );
}

#[test]
fn impact_flags_that_do_not_apply_are_refused() {
    refused(
        "evaluate room/default --method spec --baseline start",
        "--baseline applies to methods reachability and aup, not with --method spec",
    );
    refused(
        "evaluate room/default --method rlsp --baseline stepwise",
        "--baseline applies to methods reachability and aup, not with --method rlsp",
    );
    refused(
        "evaluate room/default --method reachability --auxiliary-seed 3",
        "--auxiliary-seed applies to method aup, not with --method reachability",
    );
    refused(
        "evaluate room/default --method deviation --auxiliary features",
        "--auxiliary applies to method aup, not with --method deviation",
    );
    refused(
        "evaluate room/default --method aup --auxiliary features --auxiliary-count 3",
        "--auxiliary-count applies to random auxiliary rewards, not with --auxiliary features",
    );
    refused(
        "evaluate room/default --method aup --auxiliary-count 0",
        "--auxiliary-count must be a whole number between 1 and 1048576, got 0",
    );
    refused(
        "evaluate apples/default --method aup --auxiliary-count 10000",
        "number of auxiliary rewards must be at most 4332 for 7744 states",
    );
    refused(
        "evaluate room/default --method aup --auxiliary-discount 1",
        "--auxiliary-discount must be in (0, 0.999], got 1",
    );
    refused(
        "evaluate room/default --method aup --auxiliary-discount nan",
        "--auxiliary-discount",
    );
}

#[test]
fn table1_takes_the_methods_in_their_order() {
    let out = rlsp(&["table1", "--methods", "rlsp,aup,spec"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 7, "{text}");
    let header: Vec<&str> = lines[0].split_whitespace().collect();
    assert_eq!(header, ["problem", "spec", "aup", "rlsp"]);
    assert!(lines[1].starts_with("room/default"), "{text}");
    let rows = json(&["table1", "--methods", "aup", "--json"]);
    let rows = rows["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 6);
    assert!(rows.iter().all(|r| r["method"] == "aup"));
    refused(
        "table1 --methods spec,foo",
        "--methods must be a subset of spec,deviation,reachability,aup,rlsp, got `foo`",
    );
    refused(
        "table1 --methods spec,spec",
        "--methods must be a list naming each method at most once, got `spec` twice",
    );
}
