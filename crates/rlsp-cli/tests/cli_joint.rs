//! `rlsp infer`, `evaluate` and `conflicts` on a problem file of several
//! observations, and its bad input.

use std::process::Command;

fn rlsp(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rlsp"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn infer_and_evaluate_read_every_observation() {
    let (code, out, err) = rlsp(&["infer", "problems/room-two-doors.toml", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["observations"], 2);
    assert_eq!(v["theta_frame"].as_array().unwrap().len(), 5);
    assert_eq!(v["theta_task"].as_array().unwrap().len(), 2);
    assert_eq!(v["theta_task"][0].as_array().unwrap().len(), 5);
    let (code, out, err) = rlsp(&[
        "evaluate",
        "problems/room-two-doors.toml",
        "--method",
        "rlsp",
        "--combine",
        "frame",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["score"].as_f64().unwrap() > 0.99, "{v}");
    assert_eq!(v["combine"], "frame");
    let (code, out, _) = rlsp(&[
        "conflicts",
        "problems/room-two-doors.toml",
        "--json",
        "--draws",
        "200",
        "--tune",
        "200",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["read"], "theta_frame");
}

#[test]
fn bad_joint_input_is_one_line_and_exit_2() {
    let dir = std::env::temp_dir().join(format!("rlsp-joint-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../problems/room-two-doors.toml"
    ))
    .unwrap()
    .replacen("horizon = 12", "horizon = 1", 2);
    std::fs::write(&path, text).unwrap();
    let (code, _, err) = rlsp(&["infer", path.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("observation 0: "), "{err}");
    for args in [
        vec!["infer", "problems/room-two-doors.toml", "--horizon", "3"],
        vec![
            "infer",
            "problems/room-default.toml",
            "--task-prior",
            "gaussian",
        ],
        vec![
            "evaluate",
            "problems/room-two-doors.toml",
            "--method",
            "rlsp",
            "--task-prior",
            "shared",
            "--task-prior-std",
            "2",
        ],
    ] {
        let (code, _, err) = rlsp(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}
