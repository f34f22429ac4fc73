//! Flags that do nothing for the chosen method are refused with one line
//! naming the flag, exit code 2, instead of being silently ignored.

use crate::common::{fails, rlsp};

fn refused(command: &str, expected: &str) {
    let args: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(rlsp(&args).status.code(), Some(2), "{command}");
    let err = fails(&args);
    assert!(err.contains(expected), "{command}: {err}");
}

fn runs(command: &str) {
    let args: Vec<&str> = command.split_whitespace().collect();
    let out = rlsp(&args);
    assert!(
        out.status.success(),
        "{command}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn inference_flags_on_methods_without_inference() {
    refused(
        "evaluate room/default --method spec --inference sampling --samples 5",
        "--inference applies to method rlsp, not with --method spec; drop it",
    );
    refused(
        "evaluate room/default --method deviation --combine bayesian --lr 5",
        "--combine applies to method rlsp, not with --method deviation",
    );
    refused(
        "evaluate room/default --method reachability --seed 3",
        "--seed applies to method rlsp, not with --method reachability",
    );
    refused(
        "evaluate room/default --method aup --start uniform",
        "--start applies to method rlsp, not with --method aup",
    );
}

#[test]
fn flags_of_the_other_optimiser() {
    refused(
        "infer room/default --method sampling --steps 3 --lr 9",
        "--lr applies to gradient ascent (and laplace), not with --inference sampling",
    );
    refused(
        "infer room/default --samples 5",
        "--samples applies to the random walk (sampling), not with --inference gradient-ascent",
    );
    refused(
        "evaluate room/default --method rlsp --inference sampling --lr 3",
        "--lr applies to gradient ascent (and laplace), not with --inference sampling",
    );
    refused(
        "evaluate room/default --method rlsp --step-size 0.1",
        "--step-size applies to the random walk (sampling), not with --inference gradient-ascent",
    );
}

#[test]
fn settings_that_cancel_out() {
    refused(
        "infer room/default --init zero --seed 7",
        "--seed applies to the random start and the samplers, not with --init zero",
    );
    refused(
        "infer room/default --combine bayesian --prior none",
        "--combine applies to a prior (bayesian centres it at theta_spec), not with --prior none",
    );
    refused(
        "infer room/default --prior none --prior-std 2",
        "--prior-std applies to the Gaussian and Laplace priors, not with --prior none",
    );
    refused(
        "evaluate room/default --method rlsp --combine bayesian --weight 2",
        "--weight applies to the additive combination (its lambda), not with --combine bayesian",
    );
    refused(
        "evaluate room/default --method spec --weight 2",
        "--weight applies to the penalties and rlsp, not with --method spec",
    );
    refused(
        "evaluate room/default --method deviation --weight -1",
        "--weight must be at least 0 for a penalty",
    );
}

#[test]
fn flags_that_do_apply_still_run() {
    runs("infer room/default --method sampling --seed 3 --samples 200 --burn-in 10");
    runs("infer room/default --init zero --steps 5");
    runs("infer room/default --prior none --steps 5");
    runs("evaluate room/default --method rlsp --lr 0.05 --combine additive --weight 2");
    runs("evaluate room/default --method deviation --weight 0.25");
    // A negative lambda is an experiment (theta_spec - theta_Alice).
    runs("evaluate room/default --method rlsp --weight -1");
    // Typing a flag's default is still typing it: the same rules apply.
    refused(
        "evaluate room/default --method spec --combine additive",
        "--combine applies to method rlsp, not with --method spec",
    );
}
