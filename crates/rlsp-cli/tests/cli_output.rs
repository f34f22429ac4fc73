//! Output a person can read: decoded trajectories, blocked moves named,
//! RLSP's reward written out, and the settings in every JSON.

use crate::common::{json, rlsp};

#[test]
fn trajectories_are_decoded_and_blocked_moves_named() {
    let e = json(&["evaluate", "room/default", "--method", "spec", "--json"]);
    let t = &e["trajectory"];
    let n = t["states"].as_array().unwrap().len();
    assert_eq!(t["actions"].as_array().unwrap().len(), n - 1);
    assert_eq!(t["blocked"].as_array().unwrap().len(), n - 1);
    let decoded = t["decoded"].as_array().unwrap();
    assert_eq!(decoded.len(), n);
    assert_eq!(decoded[0]["state"], t["states"][0]);
    assert_eq!(decoded[0]["agent"]["at"], serde_json::json!([2, 0]));
    // pi_spec walks through the vase: it is intact at s_0, broken after.
    let vase = |d: &serde_json::Value| {
        d["objects"]
            .as_array()
            .unwrap()
            .iter()
            .find(|o| o["kind"] == "vase")
            .map(|o| o["broken"].as_bool().unwrap())
    };
    assert_eq!(vase(&decoded[0]), Some(false));
    assert_eq!(vase(&decoded[n - 1]), Some(true));
    // It then waits by walking into the west wall.
    assert_eq!(t["blocked"][n - 2], true);
    let text =
        String::from_utf8(rlsp(&["evaluate", "room/default", "--method", "spec"]).stdout).unwrap();
    assert!(text.contains("west (blocked: stays put)"), "{text}");
    // Apples states carry the basket and the trees.
    let a = json(&["evaluate", "apples/default", "--method", "spec", "--json"]);
    let objects = a["trajectory"]["decoded"][0]["objects"]
        .as_array()
        .unwrap()
        .clone();
    assert!(objects
        .iter()
        .any(|o| o["kind"] == "basket" && o["apples"].is_u64()));
    assert!(objects.iter().any(|o| o["kind"] == "tree"));
}

#[test]
fn rlsps_reward_is_written_as_the_combination() {
    let text = String::from_utf8(
        rlsp(&[
            "evaluate",
            "room/default",
            "--method",
            "rlsp",
            "--weight",
            "2",
        ])
        .stdout,
    )
    .unwrap();
    assert!(
        text.contains("reward: (theta_spec + 2 * theta_Alice) . f(s); theta ="),
        "{text}"
    );
    let text =
        String::from_utf8(rlsp(&["evaluate", "room/default", "--method", "deviation"]).stdout)
            .unwrap();
    assert!(
        text.contains("reward: theta_spec . f(s) - 0.5 * |f(s) - f(s_0)|"),
        "{text}"
    );
}

#[test]
fn every_json_records_its_settings() {
    let i = json(&[
        "infer",
        "room/default",
        "--lr",
        "0.05",
        "--seed",
        "3",
        "--json",
    ]);
    let s = &i["settings"];
    assert_eq!(s["learning_rate"], 0.05);
    assert_eq!(s["seed"], 3);
    assert_eq!(s["start"]["kind"], "known");
    assert_eq!(s["horizon"], 6);
    assert_eq!(s["temperature"], 1.0);
    assert_eq!(s["prior"], "gaussian");
    assert_eq!(s["prior_std"], 0.5);
    assert!(i["feature_names"].is_array());
    let sampled = json(&[
        "infer",
        "room/default",
        "--inference",
        "sampling",
        "--samples",
        "100",
        "--burn-in",
        "10",
        "--json",
    ]);
    assert_eq!(sampled["settings"]["inference"], "sampling");
    assert_eq!(sampled["settings"]["step_size"], 0.01);
    let e = json(&[
        "evaluate",
        "room/default",
        "--method",
        "rlsp",
        "--start",
        "uniform",
        "--json",
    ]);
    assert_eq!(e["settings"]["start"]["kind"], "uniform");
    assert_eq!(e["robot"]["horizon_states"], 20);
    assert_eq!(e["robot"]["living_reward"], 1.0);
    assert!(e["score_note"].is_null());
    let g = json(&[
        "gradient",
        "room/default",
        "--theta",
        "spec",
        "--horizon",
        "8",
        "--json",
    ]);
    assert_eq!(g["horizon"], 8);
    assert_eq!(g["algorithm"], "adjoint");
    assert_eq!(g["start"]["kind"], "known");
    assert!(g["theta"].is_array() && g["feature_names"].is_array());
}
