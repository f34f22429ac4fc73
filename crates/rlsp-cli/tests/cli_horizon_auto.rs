//! `--horizon auto`: the horizon with the largest Laplace evidence, for
//! infer, evaluate and explain.

use crate::common::{fails, json, rlsp};

#[test]
fn auto_picks_a_horizon_and_says_which() {
    let out = rlsp(&["infer", "batteries/hard", "--horizon", "auto", "--json"]);
    assert!(out.status.success());
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let h = j["settings"]["horizon"].as_u64().unwrap();
    assert!((1..=20).contains(&h));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.starts_with(&format!(
            "--horizon auto: H_A = {h} (largest Laplace evidence"
        )),
        "{err}"
    );
    // The same horizon given by hand gives the same theta.
    let fixed = json(&[
        "infer",
        "batteries/hard",
        "--horizon",
        &h.to_string(),
        "--json",
    ]);
    assert_eq!(j["theta"], fixed["theta"]);
    let e = json(&[
        "evaluate",
        "batteries/hard",
        "--method",
        "rlsp",
        "--horizon",
        "auto",
        "--json",
    ]);
    assert_eq!(e["settings"]["horizon"], h);
    let x = json(&["explain", "batteries/hard", "--horizon", "auto", "--json"]);
    assert_eq!(x["horizon"], h);
}

#[test]
fn auto_needs_a_prior_and_the_mode() {
    let cases: [(&[&str], &str); 3] = [
        (
            &[
                "infer",
                "room/default",
                "--horizon",
                "auto",
                "--prior",
                "none",
            ],
            "choosing the horizon needs the Gaussian prior",
        ),
        (
            &[
                "infer",
                "room/default",
                "--horizon",
                "auto",
                "--prior",
                "laplace",
            ],
            "use --prior gaussian",
        ),
        (
            &[
                "infer",
                "room/default",
                "--horizon",
                "auto",
                "--inference",
                "sampling",
            ],
            "expands around the posterior mode",
        ),
    ];
    for (args, expected) in cases {
        assert_eq!(rlsp(args).status.code(), Some(2), "{args:?}");
        let err = fails(args);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}
