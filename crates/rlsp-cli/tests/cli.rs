//! The `rlsp` binary: every command's output.

use crate::common::*;

#[test]
fn problems_lists_sizes() {
    let v = json(&["problems", "--json"]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 6);
    let apples = rows.iter().find(|r| r["name"] == "apples/default").unwrap();
    assert_eq!(apples["states"], 7744);
    assert_eq!(apples["actions"], 6);
    assert_eq!(apples["features"], 14);
    let text = String::from_utf8(rlsp(&["problems"]).stdout).unwrap();
    assert!(text.contains("batteries/hard") && text.contains("7840"));
}

#[test]
fn show_draws_both_states() {
    let out = rlsp(&["show", "room/default"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("s_-T") && text.contains("s_0"));
    assert!(text.contains("broken_vases") && text.contains("at_goal(2,0)"));
    assert!(text.contains('V') && text.contains('A'));
}

#[test]
fn gradient_json_has_the_documented_fields() {
    let v = json(&["gradient", "room/default", "--theta", "-1,0,1,0", "--json"]);
    assert_eq!(v["problem"], "room/default");
    assert_eq!(v["horizon"], 6);
    assert!(v["log_likelihood"].as_f64().unwrap() < 0.0);
    assert_eq!(v["gradient"].as_array().unwrap().len(), 4);
    let dp = json(&[
        "gradient",
        "room/default",
        "--theta",
        "-1,0,1,0",
        "--algorithm",
        "dp",
        "--json",
    ]);
    for (a, b) in v["gradient"]
        .as_array()
        .unwrap()
        .iter()
        .zip(dp["gradient"].as_array().unwrap())
    {
        assert!((a.as_f64().unwrap() - b.as_f64().unwrap()).abs() < 1e-9);
    }
    let u = json(&[
        "gradient",
        "apples/default",
        "--theta",
        "1,0,0,0,0,0,0,0,0,0,0,0,0,0",
        "--start",
        "uniform",
        "--horizon",
        "20",
        "--json",
    ]);
    assert_eq!(u["horizon"], 20);
}

#[test]
fn infer_returns_theta_with_names() {
    let v = json(&["infer", "room/default", "--json"]);
    assert_eq!(v["theta"].as_array().unwrap().len(), 4);
    assert!(v["theta"][0].as_f64().unwrap() < 0.0, "vases matter: {v}");
    let steps = v["steps"].as_u64().unwrap();
    assert!((1..=50).contains(&steps));
    let zero = json(&["infer", "room/default", "--init", "zero", "--json"]);
    let diff = (zero["theta"][0].as_f64().unwrap() - v["theta"][0].as_f64().unwrap()).abs();
    assert!(
        diff < 1e-3,
        "the start barely matters (docs/model.md section 3)"
    );
    let text =
        String::from_utf8(rlsp(&["infer", "room/default", "--prior", "laplace"]).stdout).unwrap();
    assert!(text.contains("broken_vases"));
}

#[test]
fn evaluate_scores_and_draws_the_trajectory() {
    let v = json(&["evaluate", "room/default", "--method", "spec", "--json"]);
    assert!((v["score"].as_f64().unwrap() - 0.486).abs() < 0.005);
    assert_eq!(v["trajectory"]["states"].as_array().unwrap().len(), 20);
    let out = rlsp(&["evaluate", "room/default", "--method", "rlsp"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("score 1.000"), "{text}");
    assert!(text.contains("t=19"));
    let b = json(&[
        "evaluate",
        "room/default",
        "--method",
        "rlsp",
        "--combine",
        "bayesian",
        "--json",
    ]);
    assert!(b["score"].as_f64().unwrap() > 0.0);
}

#[test]
fn table1_json_has_24_rows() {
    let v = json(&["table1", "--json"]);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 24);
    assert!(rows.iter().all(|r| r["score"].as_f64().unwrap() > 0.4));
}

#[test]
fn gradient_at_a_long_horizon() {
    // docs/model.md section 9 (item 3): p(s_0 | theta) at H_A = 1000 with a uniform start
    // (apples takes about 12 s and 1.2 GB, so the cheaper batteries here).
    let v = json(&[
        "gradient",
        "batteries/hard",
        "--theta",
        "0,-1,0,0,0,0,0,1",
        "--start",
        "uniform",
        "--horizon",
        "1000",
        "--json",
    ]);
    assert_eq!(v["horizon"], 1000);
    let ll = v["log_likelihood"].as_f64().unwrap();
    assert!(ll.is_finite() && ll < 0.0, "{ll}");
    assert!(v["gradient"]
        .as_array()
        .unwrap()
        .iter()
        .all(|g| g.as_f64().unwrap().is_finite()));
}

#[test]
fn infer_by_sampling_reports_the_chain() {
    let args = [
        "infer",
        "room/default",
        "--method",
        "sampling",
        "--samples",
        "3000",
        "--burn-in",
        "500",
        "--seed",
        "3",
        "--json",
    ];
    let v = json(&args);
    assert_eq!(v["method"], "sampling");
    assert_eq!(v["kept"], 2500);
    assert_eq!(v["seed"], 3);
    for key in ["theta", "std", "ess"] {
        assert_eq!(v[key].as_array().unwrap().len(), 4, "{key}");
    }
    let rate = v["acceptance_rate"].as_f64().unwrap();
    assert!(rate > 0.0 && rate < 1.0, "{rate}");
    assert_eq!(v, json(&args), "a seed fixes the chain");
    let out = rlsp(&["infer", "room/default", "--method", "sampling"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("acceptance rate") && text.contains("ESS"),
        "{text}"
    );
    assert!(text.contains("posterior mean over 9000 samples"), "{text}");
    let g = json(&["infer", "room/default", "--json"]);
    assert_eq!(g["method"], "gradient-ascent");
}

#[test]
fn bad_sampler_settings_are_refused() {
    let sampling = |extra: &[&str]| {
        let mut args = vec!["infer", "room/default", "--method", "sampling"];
        args.extend_from_slice(extra);
        fails(&args)
    };
    let err = sampling(&["--burn-in", "20000", "--samples", "100"]);
    assert!(
        err.contains(
            "--burn-in must be less than the samples (100) so that some are kept, got 20000"
        ),
        "{err}"
    );
    let err = sampling(&["--step-size", "-1"]);
    assert!(
        err.contains("--step-size must be positive and finite, got -1"),
        "{err}"
    );
    let err = sampling(&["--step-size", "nan"]);
    assert!(
        err.contains("--step-size must be positive and finite, got NaN"),
        "{err}"
    );
    let err = sampling(&["--samples", "0", "--burn-in", "0"]);
    assert!(
        err.contains("--samples must be a whole number between 1 and 10000000, got 0"),
        "{err}"
    );
    let err = sampling(&["--samples", "many"]);
    assert!(
        err.contains("--samples must be a whole number between 1 and 10000000, got `many`"),
        "{err}"
    );
    let err = sampling(&["--burn-in", "-5"]);
    assert!(err.contains("--burn-in must be a non-negative"), "{err}");
    for args in [
        vec![
            "infer",
            "room/default",
            "--method",
            "sampling",
            "--samples",
            "100",
            "--burn-in",
            "100",
        ],
        vec![
            "infer",
            "room/default",
            "--method",
            "sampling",
            "--step-size",
            "0",
        ],
    ] {
        assert_eq!(rlsp(&args).status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn evaluate_sweeps_robot_temperatures() {
    let v = json(&[
        "evaluate",
        "room/default",
        "--method",
        "spec",
        "--robot-temperature",
        "sweep",
        "--json",
    ]);
    let scores = v["scores"].as_array().unwrap();
    let temps: Vec<f64> = scores
        .iter()
        .map(|s| s["robot_temperature"].as_f64().unwrap())
        .collect();
    assert_eq!(temps, [0.0, 0.1, 0.5, 1.0, 5.0, 10.0]);
    // Temperature 0 is Table 1's hard score.
    assert!((scores[0]["score"].as_f64().unwrap() - 0.486).abs() < 0.005);
    let one = json(&[
        "evaluate",
        "room/default",
        "--method",
        "spec",
        "--robot-temperature",
        "0.5",
        "--json",
    ]);
    assert_eq!(one["robot_temperature"], 0.5);
    assert_eq!(one["score"], scores[2]["score"]);
    let text = String::from_utf8(
        rlsp(&[
            "evaluate",
            "room/default",
            "--method",
            "rlsp",
            "--robot-temperature",
            "0,1",
        ])
        .stdout,
    )
    .unwrap();
    assert_eq!(
        text.lines().count(),
        4,
        "a header and one line each: {text}"
    );
    let s = json(&[
        "evaluate",
        "room/default",
        "--method",
        "rlsp",
        "--inference",
        "sampling",
        "--samples",
        "2000",
        "--burn-in",
        "200",
        "--json",
    ]);
    let rate = s["acceptance_rate"].as_f64().unwrap();
    assert!(rate > 0.0 && rate < 1.0);
    assert!(s["score"].as_f64().unwrap() > 0.0);
}

#[test]
fn bad_robot_temperatures_are_refused() {
    for (value, message) in [
        ("-1", "--robot-temperature must be at least 0"),
        ("inf", "--robot-temperature must be a finite number"),
        ("hot", "--robot-temperature expects a number, got `hot`"),
        ("0,,1", "--robot-temperature expects a number"),
        ("0,-0.5", "--robot-temperature must be at least 0"),
    ] {
        let err = fails(&[
            "evaluate",
            "room/default",
            "--method",
            "spec",
            "--robot-temperature",
            value,
        ]);
        assert!(err.contains(message), "{value}: {err}");
    }
}

#[test]
fn usage_errors_exit_non_zero() {
    assert!(!rlsp(&["frobnicate"]).status.success());
    assert!(!rlsp(&["evaluate", "room/default", "--method", "magic"])
        .status
        .success());
    let help = String::from_utf8(rlsp(&["--help"]).stdout).unwrap();
    for cmd in [
        "problems", "show", "gradient", "infer", "evaluate", "table1",
    ] {
        assert!(help.contains(cmd), "--help mentions {cmd}");
    }
}

#[test]
fn families_work_by_name_in_every_command() {
    let text = String::from_utf8(rlsp(&["problems"]).stdout).unwrap();
    assert!(text.contains("room/grid-<N>-<K>-onehot") && text.contains("apples/grid-<N>-<K>"));
    let out = rlsp(&["show", "room/grid-8-2"]);
    assert!(out.status.success());
    let v = json(&["infer", "room/grid-8-2-onehot", "--steps", "3", "--json"]);
    assert_eq!(v["theta"].as_array().unwrap().len(), 68);
    refuses("show room/grid-4-2", "N must be in 5..=4096, got 4");
    refuses("show room/nope", "room/grid-<N>-<K>[-onehot]");
}
