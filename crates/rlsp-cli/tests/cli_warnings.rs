//! Unconverged answers come with a warning on stderr and in JSON.

use crate::common::rlsp;

fn run(command: &str) -> (serde_json::Value, String) {
    let args: Vec<&str> = command.split_whitespace().collect();
    let out = rlsp(&args);
    assert!(out.status.success(), "{command}");
    let stderr = String::from_utf8(out.stderr).unwrap();
    (serde_json::from_slice(&out.stdout).unwrap(), stderr)
}

#[test]
fn a_stuck_chain_is_flagged() {
    let (j, err) = run("infer room/default --method sampling --step-size 1e9 --json");
    let w: Vec<&str> = j["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w[0].starts_with("effective sample size below 100 for 4 of 4 features"));
    assert!(w[1].starts_with("acceptance rate 0.0000 is below 0.1"));
    // The same sentences on stderr, one line each.
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert_eq!(lines[0], format!("warning: {}", w[0]));
}

#[test]
fn the_papers_chain_is_flagged_too() {
    // Step 0.01 and 10,000 samples (Appendix C): ESS 3-12, acceptance 98%.
    let (j, err) = run("infer room/default --method sampling --json");
    assert_eq!(j["warnings"].as_array().unwrap().len(), 2, "{err}");
    assert!(err.contains("acceptance rate 0.98"), "{err}");
    let (e, err) = run("evaluate room/default --method rlsp --inference sampling --json");
    assert_eq!(e["warnings"], j["warnings"], "{err}");
}

#[test]
fn ascent_cut_short_is_flagged_and_a_converged_one_is_not() {
    let (j, err) = run("infer room/default --steps 2 --json");
    assert_eq!(j["converged"], false);
    let w = j["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 1);
    assert!(w[0]
        .as_str()
        .unwrap()
        .contains("stopped on its step limit (2 steps)"));
    assert!(err.starts_with("warning: gradient ascent stopped"), "{err}");
    let (j, err) = run("infer room/default --json");
    assert_eq!(j["converged"], true);
    assert!(j["warnings"].as_array().unwrap().is_empty());
    assert!(err.is_empty(), "{err}");
}
