//! The paper's claims, checked at the published settings: every claim the
//! reports check is asserted with the verdict our runs give (what
//! `docs/results/*/report.md` shows), so a change that flips one fails here.
//! And a claim with nothing to measure is "not measured", never a verdict.

use rayon::prelude::*;
use rlsp::Problem;
use rlsp_lab::experiments::claims::check;
use rlsp_lab::experiments::{cells, run_cell, Experiment, Record, Scale};

/// Runs every cell of an experiment at the published settings.
fn records(experiment: Experiment) -> Vec<Record> {
    let cell_list = cells(experiment, Scale::Published);
    let mut names: Vec<&str> = cell_list.iter().map(|c| c.problem).collect();
    names.sort_unstable();
    names.dedup();
    let problems: Vec<Problem> = names.iter().map(|n| Problem::by_name(n).unwrap()).collect();
    cell_list
        .par_iter()
        .map(|c| {
            let p = &problems[names.binary_search(&c.problem).unwrap()];
            run_cell(c, p).unwrap()
        })
        .flatten()
        .collect()
}

/// Asserts each claim's verdict, in order, by the start of its text.
fn assert_verdicts(experiment: Experiment, expected: &[(&str, bool)]) {
    let claims = check(experiment, &records(experiment));
    assert_eq!(claims.len(), expected.len(), "{experiment:?}: {claims:#?}");
    for (claim, (start, verdict)) in claims.iter().zip(expected) {
        assert!(
            claim.text.starts_with(start),
            "{experiment:?}: `{}` is not `{start}..`",
            claim.text
        );
        assert_eq!(
            claim.supported,
            Some(*verdict),
            "{experiment:?}: {} ({})",
            claim.text,
            claim.evidence
        );
    }
}

#[test]
#[ignore = "slow (every experiment at the published settings, about 100 s): ./test.sh runs it"]
fn table1_claims() {
    assert_verdicts(
        Experiment::Table1,
        &[
            (
                "all 24 scores equal those of the authors' published code",
                true,
            ),
            ("Table 1 row pi_spec", true),
            ("Table 1 row pi_deviation", false),
            ("Table 1 row pi_reachability", true),
            ("Table 1 row pi_rlsp", true),
        ],
    );
}

#[test]
#[ignore = "slow (every experiment at the published settings, about 100 s): ./test.sh runs it"]
fn figure2_claims() {
    assert_verdicts(
        Experiment::Figure2,
        &[
            ("room/default: pi_RLSP reaches the door", true),
            ("train/default: pi_RLSP avoids the vase and the train", true),
            ("apples/default: pi_RLSP harvests apples", true),
            (
                "batteries/easy: pi_RLSP and pi_spec both keep the train running",
                true,
            ),
            ("batteries/hard: pi_RLSP delivers the battery", true),
            ("room/far-vase: pi_RLSP breaks the far-away vase", true),
        ],
    );
}

#[test]
#[ignore = "slow (every experiment at the published settings, about 100 s): ./test.sh runs it"]
fn uniform_prior_claims() {
    assert_verdicts(
        Experiment::UniformPrior,
        &[
            (
                "room: a uniform prior gives a smaller negative reward on broken vases",
                true,
            ),
            (
                "train: a uniform prior gives a smaller negative reward on broken vases",
                false,
            ),
            ("room: the small positive carpet weight", true),
            (
                "train: the broken-train weight becomes slightly more negative",
                true,
            ),
            (
                "train: the other features stay approximately the same",
                false,
            ),
            (
                "apples: a uniform prior gives a smaller positive weight",
                true,
            ),
            (
                "apples: following the uniform-prior reward still harvests apples",
                false,
            ),
            (
                "batteries: a uniform prior gives a slightly smaller negative weight",
                true,
            ),
            (
                "batteries: a uniform prior gives a near-zero positive weight",
                false,
            ),
            ("batteries: RLSP still delivers the battery", false),
            (
                "far-away vase: with a uniform prior pi_RLSP avoids the vase",
                false,
            ),
            ("overall: RLSP is robust to a uniform prior", false),
        ],
    );
}

#[test]
#[ignore = "slow (every experiment at the published settings, about 100 s): ./test.sh runs it"]
fn horizon_claims() {
    assert_verdicts(
        Experiment::Horizon,
        &[
            (
                "performance worsens when RLSP assumes a shorter horizon",
                false,
            ),
            (
                "with a longer assumed horizon RLSP still infers what not to do",
                true,
            ),
            ("apples: an overestimated horizon hurts", false),
            (
                "batteries: performance degrades at a long assumed horizon",
                false,
            ),
        ],
    );
}

#[test]
#[ignore = "slow (every experiment at the published settings, about 100 s): ./test.sh runs it"]
fn sampling_claims() {
    assert_verdicts(
        Experiment::Sampling,
        &[("the sampler is noisier than gradient-based RLSP", true)],
    );
}

#[test]
#[ignore = "slow (every experiment at the published settings, about 100 s): ./test.sh runs it"]
fn combination_claims() {
    assert_verdicts(
        Experiment::Combination,
        &[
            (
                "overall the Additive and Bayesian methods perform very similarly",
                true,
            ),
            ("some evidence that Additive is slightly more robust", true),
            ("at temperature 0 the two often behave identically", true),
        ],
    );
}

#[test]
fn no_records_means_not_measured() {
    for experiment in Experiment::ALL {
        for claim in check(experiment, &[]) {
            assert_eq!(
                claim.supported, None,
                "{experiment:?}: {} ({})",
                claim.text, claim.evidence
            );
        }
    }
}
