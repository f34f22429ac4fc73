//! `rlsp explain`: the JSON contract, its numbers' consistency, and bad
//! input.

use crate::common::{fails, json, rlsp};

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn the_json_has_the_documented_fields_and_they_agree() {
    for p in ["room/default", "apples/default"] {
        let e = json(&["explain", p, "--json"]);
        for field in [
            "problem",
            "theta",
            "feature_names",
            "horizon",
            "log_likelihood",
            "initial_state",
            "observed_state",
            "past_feature_counts",
            "free_feature_counts",
            "stochastic_correction",
            "most_likely_past",
            "start_posterior",
            "horizon_evidence",
        ] {
            assert!(e.get(field).is_some(), "{p}: {field}");
        }
        // theta is what `infer` finds.
        let i = json(&["infer", p, "--json"]);
        assert_eq!(e["theta"], i["theta"], "{p}");
        // The gradient is past - free + correction (temperature 1).
        let (past, free, corr) = (
            floats(&e["past_feature_counts"]),
            floats(&e["free_feature_counts"]),
            floats(&e["stochastic_correction"]),
        );
        let theta = e["theta"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(",");
        let g = floats(&json(&["gradient", p, "--theta", &theta, "--json"])["gradient"]);
        for k in 0..g.len() {
            assert!(
                (past[k] - free[k] + corr[k] - g[k]).abs() < 1e-8 * g[k].abs().max(1.0),
                "{p} {k}"
            );
        }
        // The most likely past runs from the known start to s_0.
        let m = &e["most_likely_past"];
        let states = m["states"].as_array().unwrap();
        let h = e["horizon"].as_u64().unwrap() as usize;
        assert_eq!(states.len(), h + 1);
        assert_eq!(m["actions"].as_array().unwrap().len(), h);
        assert_eq!(states[0], e["initial_state"]);
        assert_eq!(states[h], e["observed_state"]);
        assert!(
            m["log_probability"].as_f64().unwrap() <= e["log_likelihood"].as_f64().unwrap() + 1e-12
        );
        // The evidence at the horizon used is the log-likelihood.
        let ev = e["horizon_evidence"].as_array().unwrap();
        assert_eq!(ev[h]["horizon"], h);
        assert!(
            (ev[h]["log_likelihood"].as_f64().unwrap() - e["log_likelihood"].as_f64().unwrap())
                .abs()
                < 1e-9
        );
    }
}

#[test]
fn a_uniform_start_spreads_the_start_posterior() {
    let e = json(&[
        "explain",
        "room/default",
        "--start",
        "uniform",
        "--top",
        "3",
        "--json",
    ]);
    let starts = e["start_posterior"].as_array().unwrap();
    assert_eq!(starts.len(), 3);
    let p: Vec<f64> = starts
        .iter()
        .map(|s| s["probability"].as_f64().unwrap())
        .collect();
    assert!(p[0] >= p[1] && p[1] >= p[2] && p[0] < 1.0, "{p:?}");
    assert!(e["initial_state"].is_null(), "the start used is uniform");
    assert_eq!(e["settings"]["start"]["kind"], "uniform");
    // With H = 0 Alice's start is s_0 itself: probability 1 / |S|.
    let ev = e["horizon_evidence"].as_array().unwrap();
    assert!((ev[0]["log_likelihood"].as_f64().unwrap() + 29f64.ln()).abs() < 1e-12);
    // From the known start, s_0 cannot be reached in fewer than 4 steps.
    let known = json(&["explain", "room/default", "--json"]);
    let ev = known["horizon_evidence"].as_array().unwrap();
    assert!((0..4).all(|k| ev[k]["log_likelihood"].is_null()));
    assert!(ev[4]["log_likelihood"].is_f64());
}

#[test]
fn a_given_reward_is_explained_and_the_text_reads() {
    let e = json(&[
        "explain",
        "room/default",
        "--theta",
        "true",
        "--max-horizon",
        "8",
        "--json",
    ]);
    assert_eq!(floats(&e["theta"]), vec![-1.0, 0.0, 1.0, 0.0]);
    assert_eq!(e["horizon_evidence"].as_array().unwrap().len(), 9);
    let out = rlsp(&["explain", "room/default"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for part in [
        "past      free correction  gradient     theta",
        "the most likely past",
        "where Alice most likely started:",
        "<- the horizon used",
    ] {
        assert!(text.contains(part), "{part}: {text}");
    }
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    for (args, expected) in [
        (
            vec!["explain", "room/default", "--top", "0"],
            "--top must be a whole number between 1 and 1048576, got 0",
        ),
        (
            vec!["explain", "room/default", "--max-horizon", "3"],
            "--max-horizon 3 is below the horizon 6",
        ),
        (
            vec!["explain", "room/default", "--horizon", "2"],
            "s_0 is unreachable",
        ),
        (
            vec![
                "explain",
                "room/default",
                "--theta",
                "true",
                "--horizon",
                "2",
            ],
            "s_0 is unreachable",
        ),
        (
            vec![
                "explain",
                "room/default",
                "--theta",
                "true",
                "--seeds",
                "0-2",
            ],
            "--seeds applies to an inference (the given reward is explained), not with --theta",
        ),
        (
            vec!["explain", "room/default", "--theta", "true", "--lr", "3"],
            "--lr applies to an inference (the given reward is explained), not with --theta",
        ),
    ] {
        assert_eq!(rlsp(&args).status.code(), Some(2), "{args:?}");
        let err = fails(&args);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}

#[test]
fn out_writes_the_figure() {
    let dir = std::env::temp_dir().join(format!("rlsp-explain-{}", std::process::id()));
    let d = dir.to_string_lossy().into_owned();
    let e = json(&["explain", "apples/default", "--out", &d, "--json"]);
    let png = e["figure"].as_str().unwrap();
    assert!(png.ends_with("explain.png"), "{png}");
    for f in ["explain.png", "explain.svg"] {
        let len = std::fs::metadata(dir.join(f)).unwrap().len();
        assert!(len > 1000, "{f}: {len} bytes");
    }
    let svg = std::fs::read_to_string(dir.join("explain.svg")).unwrap();
    assert!(svg.contains("where Alice probably was"));
    assert!(json(&["explain", "room/default", "--json"])["figure"].is_null());
}

#[test]
fn explain_prints_no_negative_zero_and_names_blocked_moves() {
    let out = rlsp(&["explain", "room/default"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(!text.contains("-0.0000"), "{text}");
    // The most likely past walks north into the top wall twice.
    assert!(text.contains("t=-1 north (blocked: stays put)"), "{text}");
    assert!(
        text.contains("t=0 s_0: north (blocked: stays put)"),
        "{text}"
    );
}
