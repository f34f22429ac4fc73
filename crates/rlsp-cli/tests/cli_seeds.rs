//! `--seeds`: one run per seed, then the mean and spread.

use crate::common::{fails, json, rlsp};

#[test]
fn infer_over_seeds_reports_each_and_the_spread() {
    let j = json(&["infer", "room/default", "--seeds", "0-2", "--json"]);
    assert_eq!(j["seeds"], serde_json::json!([0, 1, 2]));
    let runs = j["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    // Each run is the single-seed run.
    for r in runs {
        let seed = r["seed"].as_u64().unwrap().to_string();
        let one = json(&["infer", "room/default", "--seed", &seed, "--json"]);
        assert_eq!(r["theta"], one["theta"]);
    }
    let f = j["feature_names"].as_array().unwrap().len();
    assert_eq!(j["mean"].as_array().unwrap().len(), f);
    assert_eq!(j["std"].as_array().unwrap().len(), f);
}

#[test]
fn sampling_scores_vary_by_seed_and_the_mean_says_so() {
    let j = json(&[
        "evaluate",
        "room/default",
        "--method",
        "rlsp",
        "--inference",
        "sampling",
        "--samples",
        "400",
        "--burn-in",
        "10",
        "--seeds",
        "0,1,2,3",
        "--json",
    ]);
    let scores: Vec<f64> = j["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["score"].as_f64().unwrap())
        .collect();
    assert_eq!(scores.len(), 4);
    let mean = scores.iter().sum::<f64>() / 4.0;
    assert!((j["mean_score"].as_f64().unwrap() - mean).abs() < 1e-12);
    let sd = (scores.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / 3.0).sqrt();
    assert!((j["std_score"].as_f64().unwrap() - sd).abs() < 1e-12);
    // Each run has its chain's warnings (400 samples at step 0.01 do not mix).
    assert!(!j["runs"][0]["warnings"].as_array().unwrap().is_empty());
    let text = String::from_utf8(
        rlsp(&[
            "evaluate",
            "room/default",
            "--method",
            "rlsp",
            "--seeds",
            "0-1",
        ])
        .stdout,
    )
    .unwrap();
    assert!(
        text.contains("seed    1  1.000") && text.contains("mean 1.000, std 0.000"),
        "{text}"
    );
}

#[test]
fn seeds_at_the_default_robot_temperature_typed_out_still_run() {
    let a = json(&["evaluate", "room/default", "--seeds", "0-1", "--json"]);
    let b = json(&[
        "evaluate",
        "room/default",
        "--seeds",
        "0-1",
        "--robot-temperature",
        "0",
        "--json",
    ]);
    assert_eq!(a, b);
}

#[test]
fn seeds_that_cannot_apply_are_refused() {
    for (args, expected) in [
        (
            vec!["infer", "room/default", "--seeds", "0-2", "--seed", "1"],
            "--seeds cannot be used with --seed",
        ),
        (
            vec!["infer", "room/default", "--seeds", "0-2", "--init", "zero"],
            "--seeds applies to the random start and the samplers, not with --init zero",
        ),
        (
            vec![
                "evaluate",
                "room/default",
                "--method",
                "spec",
                "--seeds",
                "0-2",
            ],
            "--seeds applies to method rlsp, not with --method spec",
        ),
        (vec!["infer", "room/default", "--seeds", "4-0"], "write 0-4"),
        (
            vec!["infer", "room/default", "--seeds", "1,1"],
            "listed twice",
        ),
        (
            vec![
                "evaluate",
                "room/default",
                "--method",
                "rlsp",
                "--seeds",
                "0-1",
                "--robot-temperature",
                "sweep",
            ],
            "--seeds scores at one robot temperature",
        ),
    ] {
        assert_eq!(rlsp(&args).status.code(), Some(2), "{args:?}");
        let err = fails(&args);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}
