//! The `rlsp` binary's bad-input paths: one line on stderr, a non-zero exit.

mod common;

use common::*;

#[test]
fn unknown_problem_lists_the_valid_names() {
    let err = fails(&["show", "room/nope"]);
    assert!(err.contains("unknown problem `room/nope`"), "{err}");
    assert!(
        err.contains("room/default") && err.contains("batteries/hard"),
        "{err}"
    );
}

#[test]
fn wrong_theta_length_names_the_features() {
    refuses("gradient room/default --theta 1,2", "--theta has 2 values but the problem has 4 features (broken_vases, on_carpet, at_goal(0,1), at_goal(2,0))");
}

#[test]
fn bad_numbers_are_named() {
    refuses(
        "gradient room/default --theta 1,x,0,0",
        "feature `on_carpet` is not a number: `x`",
    );
    refuses("gradient room/default --theta 1,inf,0,0", "must be finite");
    refuses("gradient room/default --theta NaN,0,0,0", "must be finite");
    refuses(
        "infer room/default --lr fast",
        "--lr expects a number, got `fast`",
    );
    refuses("infer room/default --lr -0.1", "--lr must be positive");
    refuses(
        "infer room/default --prior-std 0",
        "--prior-std must be positive",
    );
    refuses(
        "infer room/default --steps 1e9",
        "--steps expects a whole number",
    );
    refuses(
        "evaluate room/default --method deviation --weight inf",
        "--weight must be a finite number",
    );
}

#[test]
fn bad_horizons_are_refused() {
    refuses(
        "gradient room/default --theta 0,0,0,0 --horizon -3",
        "--horizon must be a non-negative whole number",
    );
    refuses(
        "gradient room/default --theta 0,0,0,0 --horizon 10000000",
        "--horizon must be at most 100000",
    );
    refuses(
        "infer apples/default --horizon 90000",
        "horizon must be at most 34662",
    );
}

#[test]
fn unreachable_observed_state_says_so() {
    refuses(
        "gradient room/default --theta 0,0,0,0 --horizon 1",
        "s_0 is unreachable from the start distribution in 1 steps",
    );
    refuses("infer room/default --horizon 2", "s_0 is unreachable");
}

#[test]
fn extreme_values_stay_exact_or_are_refused() {
    // pi underflows to 0 in f64 here, but log pi = (Q - V) / tau does not:
    // p(s_0 | theta) is tiny, not zero.
    let v = json(&[
        "gradient",
        "room/default",
        "--theta",
        "1000,0,0,0",
        "--json",
    ]);
    let ll = v["log_likelihood"].as_f64().unwrap();
    assert!(ll < -5000.0 && ll.is_finite(), "{ll}");
    refuses(
        "gradient room/default --theta 0,0,0,0 --temperature 1e-309",
        "temperature must be positive",
    );
    refuses(
        "evaluate room/default --method deviation --weight 1.7e308",
        "the robot's reward (a weight is too large) must be finite",
    );
    refuses(
        "gradient room/default --theta 1.7e308,0,1.7e308,0",
        "theta is too large",
    );
    refuses(
        "gradient room/default --theta 1e308,0,0,0",
        "the reward is too large for this horizon",
    );
    // The plain-f64 reference says when it can no longer be trusted.
    refuses(
        "gradient room/default --theta 0,0,0,0 --horizon 20000 --algorithm dp",
        "the dp gradient underflows at horizon 20000",
    );
    let fb = json(&[
        "gradient",
        "room/default",
        "--theta",
        "0,0,0,0",
        "--horizon",
        "20000",
        "--json",
    ]);
    assert!(fb["log_likelihood"].as_f64().unwrap() < -800.0);
}
