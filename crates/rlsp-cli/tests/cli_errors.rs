//! The `rlsp` binary's bad-input paths: one line on stderr, a non-zero exit.

use crate::common::*;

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
        "--lr must be a number (positive and finite), got `fast`",
    );
    refuses("infer room/default --lr -0.1", "--lr must be positive");
    refuses(
        "infer room/default --prior-std 0",
        "--prior-std must be positive",
    );
    refuses(
        "infer room/default --steps 1e9",
        "--steps must be a whole number between 1 and 1000000, got `1e9`",
    );
    refuses(
        "evaluate room/default --method deviation --weight inf",
        "--weight must be finite, got inf",
    );
}

#[test]
fn bad_horizons_are_refused() {
    refuses(
        "gradient room/default --theta 0,0,0,0 --horizon -3",
        "--horizon must be a non-negative whole number at most 100000, got -3",
    );
    refuses(
        "gradient room/default --theta 0,0,0,0 --horizon 10000000",
        "--horizon must be a non-negative whole number at most 100000, got 10000000",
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

#[test]
fn usage_errors_are_one_line_with_what_to_do() {
    refuses(
        "infr room/default",
        "unknown command `infr` (did you mean `infer`?); commands: problems, show,",
    );
    refuses(
        "infer room/default --lrr 3",
        "`rlsp infer` has no flag `--lrr` (did you mean `--lr`?); its flags: --problem-file,",
    );
    refuses(
        "infer room/default --method foo",
        "--method does not take `foo`; give one of: gradient-ascent, sampling",
    );
    refuses(
        "infer",
        "`rlsp infer` needs PROBLEM (a built-in name from `rlsp problems`, or a .toml problem file; or --problem-file PATH)",
    );
    refuses(
        "gradient room/default",
        "`rlsp gradient` needs --theta; usage: rlsp gradient --theta <V1,..|NAME=V,..|true|spec> <PROBLEM>",
    );
    refuses(
        "infer room/default extra",
        "unexpected extra argument `extra` to `rlsp infer`",
    );
    refuses(
        "infer room/default --problem-file x.toml",
        "PROBLEM cannot be used with --problem-file",
    );
    refuses("", "`rlsp` needs a command: problems, show,");
    refuses(
        "--bogus",
        "`rlsp` has no flag `--bogus`; give a command first",
    );
    // No tip about `-- --json`: the flag is simply not one of the command's.
    let err = fails(&["problems", "--toml"]);
    assert!(
        err.contains("`rlsp problems` has no flag `--toml`; its flags: --json, --help"),
        "{err}"
    );
    assert!(!err.contains("-- --"), "{err}");
}

#[test]
fn help_and_version_still_print_in_full() {
    for args in [&["--help"][..], &["infer", "--help"], &["--version"]] {
        let out = rlsp(args);
        assert_eq!(out.status.code(), Some(0), "{args:?}");
        assert!(out.stderr.is_empty(), "{args:?}");
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.contains("rlsp"), "{args:?}: {text}");
    }
    let help = String::from_utf8(rlsp(&["infer", "--help"]).stdout).unwrap();
    assert!(help.lines().count() > 20, "{help}");
}

#[test]
fn mistyped_problem_names_get_a_suggestion() {
    refuses(
        "show room/defualt",
        "unknown problem `room/defualt` (did you mean `room/default`?)",
    );
    refuses(
        "infer room/gird-8-2",
        "unknown problem `room/gird-8-2` (did you mean `room/grid-8-2`?)",
    );
    refuses("show far-vase", "(did you mean `room/far-vase`?)");
}

#[test]
fn a_directory_is_named_as_one() {
    let dir = format!("{}/../../problems", env!("CARGO_MANIFEST_DIR"));
    for args in [
        vec!["infer", dir.as_str()],
        vec!["show", "--problem-file", dir.as_str()],
    ] {
        let err = fails(&args);
        assert!(
            err.contains("is a directory, not a problem: give a problem file such as "),
            "{err}"
        );
        assert!(err.contains("apples-default.toml"), "{err}");
    }
}

#[test]
fn a_learning_rate_that_diverges_says_so() {
    refuses(
        "infer room/default --lr 1e6",
        "--lr 1e6: gradient ascent diverged after",
    );
    refuses("infer room/default --lr 1e6", "use a smaller learning rate");
}

#[test]
fn empty_values_are_named_as_empty() {
    let err = fails(&["gradient", "room/default", "--theta", ""]);
    assert!(
        err.contains("--theta is empty; give one comma-separated value per feature (broken_vases, on_carpet, at_goal(0,1), at_goal(2,0)), e.g. 0,0,0,0, or name=value pairs, `true` or `spec`"),
        "{err}"
    );
    let err = fails(&["infer", "room/default", "--lr", ""]);
    assert!(
        err.contains("--lr must be a number (positive and finite), got nothing"),
        "{err}"
    );
}

#[test]
fn a_family_too_large_for_its_horizon_fails_before_building() {
    let t = std::time::Instant::now();
    refuses(
        "gradient room/grid-4096-2 --theta 0,0,0,0",
        "`room/grid-4096-2`: 67108860 states is too many: a gradient at the family's horizon H_A = 20 keeps (H_A + 1) x |S| numbers per table, at most 268435456, so |S| <= 12782640; choose a smaller N or K",
    );
    refuses("infer apples/grid-256-10", "states is too many");
    assert!(t.elapsed().as_secs_f64() < 5.0, "{:?}", t.elapsed());
}

#[test]
fn missing_and_repeated_values_say_so() {
    refuses(
        "infer room/default --inference",
        "--inference needs a value: one of gradient-ascent, sampling, nuts, laplace; see `rlsp infer --help`",
    );
    refuses(
        "infer room/default --lr",
        "--lr needs a value; see `rlsp infer --help`",
    );
    refuses(
        "infer room/default --json --json",
        "--json is given twice; give it once",
    );
}

#[test]
fn a_memory_budget_too_small_names_the_estimate_and_the_budget() {
    // The one-hot room's MDP is about 10 MB while it is built (65,344
    // states x 5 actions, one successor each): over a 2 MB budget.
    let err = fails(&[
        "gradient",
        "room/grid-32-6-onehot",
        "--theta",
        "true",
        "--max-memory",
        "2M",
    ]);
    assert!(
        err.contains("the MDP of room (65344 states) would need about"),
        "{err}"
    );
    assert!(
        err.contains("more than 2.00 MB (the memory budget)"),
        "{err}"
    );
    assert!(err.contains("build a smaller problem"), "{err}");
    // The flag is global: it may come before the command too.
    refuses(
        "--max-memory 1K evaluate room/grid-32-6 --method spec",
        "more than 1.00 KB",
    );
    refuses("problems --max-memory lots", "--max-memory");
}

#[test]
fn memory_budgets_that_are_no_size_say_so() {
    for (size, expected) in [
        ("0", "memory size must be at least 1 byte"),
        ("foo", "memory size `foo` cannot be read"),
        ("-1G", "memory size must be at least 1 byte"),
    ] {
        let flag = format!("--max-memory={size}");
        let err = fails(&[&flag, "table1"]);
        assert!(err.contains(expected), "{size}: {err}");
        assert!(!err.contains("NaN"), "{size}: {err}");
    }
}

#[test]
fn one_draw_per_chain_is_no_panic() {
    // Split R-hat has nothing to compare with one draw a chain: NaN, not
    // an index out of bounds.
    for command in [
        "infer room/default --inference nuts --draws 1 --tune 20 --chains 2",
        "conflicts room/default --draws 1 --tune 20 --chains 2",
    ] {
        let args: Vec<&str> = command.split_whitespace().collect();
        let out = rlsp(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{command}: {err}");
        assert!(!err.contains("panicked"), "{command}: {err}");
    }
}
