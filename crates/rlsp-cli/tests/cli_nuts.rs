//! `rlsp infer --method nuts|laplace` and `rlsp conflicts`: the JSON
//! contracts, seeds that do not depend on the thread count, and bad input.

use crate::common::*;
use std::process::Command;

#[test]
fn nuts_json_has_the_contract_fields_and_converges() {
    let v = json(&["infer", "room/default", "--method", "nuts", "--json"]);
    assert_eq!(v["method"], "nuts");
    for field in ["theta", "std", "ess_bulk", "ess_tail", "rhat"] {
        assert_eq!(v[field].as_array().unwrap().len(), 4, "{field}");
    }
    for q in ["0.05", "0.5", "0.95"] {
        assert_eq!(v["quantiles"][q].as_array().unwrap().len(), 4, "{q}");
    }
    assert_eq!(
        (v["chains"].as_u64(), v["draws"].as_u64()),
        (Some(4), Some(1000))
    );
    assert!(v["divergences"].as_u64().is_some());
    assert!(v["gradient_evaluations"].as_u64().unwrap() > 8000);
    for f in 0..4 {
        assert!(v["rhat"][f].as_f64().unwrap() < 1.01, "{v}");
        assert!(v["ess_bulk"][f].as_f64().unwrap() >= 400.0, "{v}");
    }
    // The 5% quantile is below the median, which is below the 95%.
    let q = |k: &str| v["quantiles"][k][0].as_f64().unwrap();
    assert!(q("0.05") < q("0.5") && q("0.5") < q("0.95"));
}

#[test]
fn same_seed_same_bytes_on_one_or_two_threads() {
    let run = |threads: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_rlsp"))
            .args([
                "infer",
                "room/default",
                "--method",
                "nuts",
                "--draws",
                "200",
                "--tune",
                "200",
                "--seed",
                "5",
                "--json",
            ])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(out.status.success());
        out.stdout
    };
    assert_eq!(run("1"), run("2"));
}

#[test]
fn laplace_json_has_sds_correlations_and_evidence() {
    let v = json(&["infer", "room/default", "--method", "laplace", "--json"]);
    assert_eq!(v["method"], "laplace");
    assert_eq!(v["std"].as_array().unwrap().len(), 4);
    let c = v["correlations"].as_array().unwrap();
    assert_eq!(c.len(), 4);
    assert!((c[1][1].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert!(v["log_evidence"].as_f64().unwrap() < 0.0);
}

#[test]
fn conflicts_reports_verdicts_and_the_plan() {
    let dir = std::env::temp_dir().join(format!("rlsp-conflicts-{}", std::process::id()));
    let dir_s = dir.to_string_lossy().into_owned();
    let v = json(&[
        "conflicts",
        "train/default",
        "--method",
        "laplace",
        "--json",
        "--out",
        &dir_s,
    ]);
    let features = v["features"].as_array().unwrap();
    assert_eq!(features.len(), 9);
    for f in features {
        for field in [
            "feature",
            "theta_spec",
            "mean",
            "std",
            "lower",
            "upper",
            "p_opposite",
            "verdict",
        ] {
            assert!(f.get(field).is_some(), "{field}: {f}");
        }
        // theta_spec is 1 on at_goal(4,2) alone: p_opposite is null
        // exactly where theta_spec is 0.
        let spec = f["theta_spec"].as_f64().unwrap();
        assert_eq!(f["p_opposite"].is_null(), spec == 0.0, "{f}");
        assert!(f["lower"].as_f64() < f["upper"].as_f64());
        let verdict = f["verdict"].as_str().unwrap();
        assert!(["conflict", "agrees", "learned", "uncertain"].contains(&verdict));
    }
    let plan = &v["plan"];
    let stays = plan["stays_optimal"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&stays));
    assert!(plan["expected_regret"].as_f64().unwrap() >= 0.0);
    assert!(dir.join("conflicts.png").is_file() && dir.join("conflicts.svg").is_file());
}

#[test]
fn conflicts_p_opposite_for_a_specified_feature() {
    let v = json(&["conflicts", "room/default", "--json"]);
    let f = &v["features"].as_array().unwrap()[2];
    assert_eq!(f["feature"], "at_goal(0,1)");
    assert_eq!(f["theta_spec"], 1.0);
    let p = f["p_opposite"].as_f64().unwrap();
    assert!(p > 0.0 && p < 1.0, "{p}");
}

#[test]
fn bad_input_gets_one_line() {
    refuses(
        "infer room/default --method nuts --draws 0",
        "--draws must be a whole number between 1 and 10000000, got 0",
    );
    refuses(
        "infer room/default --method nuts --chains 0",
        "--chains must be a whole number between 1 and 256, got 0",
    );
    refuses(
        "conflicts room/default --confidence 1",
        "--confidence must be strictly between 0.5 and 1, got 1",
    );
    refuses(
        "conflicts room/default --confidence 0.5",
        "--confidence must be strictly between 0.5 and 1",
    );
    refuses(
        "infer room/default --method nuts --steps 5",
        "--steps applies to gradient ascent (and laplace), not with --inference nuts",
    );
    refuses(
        "infer room/default --method nuts --chains 300",
        "--chains must be a whole number between 1 and 256, got 300",
    );
    refuses(
        "infer room/default --draws 10",
        "--draws applies to NUTS, not with --inference gradient-ascent",
    );
    refuses(
        "evaluate room/default --method rlsp --inference sampling --tune 5",
        "--tune applies to NUTS, not with --inference sampling",
    );
}

#[test]
fn conflicts_help_shows_its_own_default() {
    let out = rlsp(&["conflicts", "--help"]);
    let help = String::from_utf8(out.stdout).unwrap();
    assert!(help.contains("[default: nuts]"), "{help}");
    assert!(!help.contains("[default: gradient-ascent]"), "{help}");
}

#[test]
fn conflicts_text_says_verdicts_are_one_sided_and_intervals_central() {
    // A `learned` verdict (one sign with probability >= C) can stand beside
    // a central C-interval that crosses 0 (apples/default's tree_apples
    // under Laplace): the text says how each is meant.
    let out = rlsp(&["conflicts", "room/default", "--method", "laplace"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("verdicts are one-sided"), "{text}");
    assert!(text.contains("from the 5% to the 95% quantile"), "{text}");
    let out = rlsp(&[
        "conflicts",
        "room/default",
        "--method",
        "laplace",
        "--confidence",
        "0.8",
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("from the 10% to the 90% quantile"), "{text}");
}
