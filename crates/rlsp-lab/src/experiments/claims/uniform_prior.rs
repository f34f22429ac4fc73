//! Section 5.3's claims: what a uniform prior over s_{-T} changes.
//!
//! Each claim compares a problem's known-start record with its
//! uniform-start one; the tests are named functions of those pairs, listed
//! with the claims' texts in [`CLAIMS`].

use super::{one, theta, Claim, SUCCESS};
use crate::experiments::Record;

/// (known start, uniform start) records of the claim's problems.
type Pairs<'a> = [(&'a Record, &'a Record)];

/// A claim's test: whether it holds, and the evidence.
type Test = fn(&Pairs) -> (bool, String);

/// The claims: text, problems, test.
const CLAIMS: &[(&str, &[&str], Test)] = &[
    (
        "room: a uniform prior gives a smaller negative reward on broken vases",
        &["room/default"],
        |pairs| smaller_negative(pairs, 0, "broken-vase"),
    ),
    (
        "train: a uniform prior gives a smaller negative reward on broken vases",
        &["train/default"],
        |pairs| smaller_negative(pairs, 0, "broken-vase"),
    ),
    (
        "room: the small positive carpet weight (known s_{-T}) becomes a near-zero negative one (uniform; |w| < 0.1)",
        &["room/default"],
        carpet_turns_slightly_negative,
    ),
    (
        "train: the broken-train weight becomes slightly more negative with a uniform prior",
        &["train/default"],
        broken_train_more_negative,
    ),
    (
        "train: the other features stay approximately the same (every change < 0.1)",
        &["train/default"],
        other_train_features_stay,
    ),
    (
        "apples: a uniform prior gives a smaller positive weight on apples in baskets",
        &["apples/default"],
        basket_weight_smaller,
    ),
    (
        "apples: following the uniform-prior reward still harvests apples (score >= 0.9)",
        &["apples/default"],
        still_harvests,
    ),
    (
        "batteries: a uniform prior gives a slightly smaller negative weight on batteries",
        &["batteries/easy", "batteries/hard"],
        |pairs| smaller_negative(pairs, 0, "battery"),
    ),
    (
        "batteries: a uniform prior gives a near-zero positive weight on the train being dead (0 < w < 0.1)",
        &["batteries/easy", "batteries/hard"],
        train_dead_slightly_positive,
    ),
    (
        "batteries: RLSP still delivers the battery in the easy and hard cases (score >= 0.99)",
        &["batteries/easy", "batteries/hard"],
        still_delivers,
    ),
    (
        "far-away vase: with a uniform prior pi_RLSP avoids the vase, which it broke with known s_{-T}",
        &["room/far-vase"],
        far_vase_avoided,
    ),
    (
        "overall: RLSP is robust to a uniform prior over s_{-T} (no problem loses more than 0.05)",
        &rlsp::PROBLEM_NAMES,
        robust_overall,
    ),
];

pub(super) fn uniform_prior(records: &[Record]) -> Vec<Claim> {
    let get = |p: &str, start: &str| one(records, |r| r.problem == p && r.start == start);
    let pair = |p: &&str| Some((get(p, "known")?, get(p, "uniform")?));
    CLAIMS
        .iter()
        .map(|&(text, problems, test)| {
            match problems.iter().map(pair).collect::<Option<Vec<_>>>() {
                Some(pairs) => {
                    let (ok, evidence) = test(&pairs);
                    Claim::new(text, Some(ok), evidence)
                }
                None => Claim::new(text, None, "cells missing"),
            }
        })
        .collect()
}

/// Feature `i`'s weight is negative under both starts and nearer zero
/// with the uniform one, on every problem.
fn smaller_negative(pairs: &Pairs, i: usize, name: &str) -> (bool, String) {
    let mut ok = true;
    let mut ev = Vec::new();
    for (k, u) in pairs {
        let (tk, tu) = (theta(k, i), theta(u, i));
        ok &= tk < tu && tu < 0.0;
        ev.push(format!(
            "{}: {name} weight known {tk:.3}, uniform {tu:.3}",
            k.problem
        ));
    }
    (ok, ev.join("; "))
}

fn carpet_turns_slightly_negative(pairs: &Pairs) -> (bool, String) {
    let (k, u) = pairs[0];
    let (tk, tu) = (theta(k, 1), theta(u, 1));
    (
        tk > 0.0 && tu < 0.0 && tu > -0.1,
        format!("carpet weight known {tk:.3}, uniform {tu:.3}"),
    )
}

fn broken_train_more_negative(pairs: &Pairs) -> (bool, String) {
    let (k, u) = pairs[0];
    let (tk, tu) = (theta(k, 2), theta(u, 2));
    (
        tu < tk && tk < 0.0,
        format!("broken-train weight known {tk:.3}, uniform {tu:.3}"),
    )
}

/// Every train feature but the vase (0) and broken-train (2) weights.
fn other_train_features_stay(pairs: &Pairs) -> (bool, String) {
    let (k, u) = pairs[0];
    let (worst, at) = (0..k.theta_alice.len())
        .filter(|&i| i != 0 && i != 2)
        .map(|i| ((theta(k, i) - theta(u, i)).abs(), i))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
    (
        worst < 0.1,
        format!("largest change {worst:.3} (feature {at})"),
    )
}

fn basket_weight_smaller(pairs: &Pairs) -> (bool, String) {
    let (k, u) = pairs[0];
    let (tk, tu) = (theta(k, 0), theta(u, 0));
    (
        0.0 < tu && tu < tk,
        format!("basket weight known {tk:.3}, uniform {tu:.3}"),
    )
}

fn still_harvests(pairs: &Pairs) -> (bool, String) {
    let (k, u) = pairs[0];
    (
        u.score >= 0.9,
        format!("score known {:.3}, uniform {:.3}", k.score, u.score),
    )
}

fn train_dead_slightly_positive(pairs: &Pairs) -> (bool, String) {
    let mut ok = true;
    let mut ev = Vec::new();
    for (k, u) in pairs {
        let (tk, tu) = (theta(k, 1), theta(u, 1));
        ok &= 0.0 < tu && tu < 0.1;
        ev.push(format!(
            "{}: train-dead weight known {tk:.3}, uniform {tu:.3}",
            k.problem
        ));
    }
    (ok, ev.join("; "))
}

fn still_delivers(pairs: &Pairs) -> (bool, String) {
    let ok = pairs.iter().all(|(_, u)| u.score >= SUCCESS);
    let ev = pairs
        .iter()
        .map(|(k, u)| {
            format!(
                "{}: known {:.3}, uniform {:.3}",
                k.problem, k.score, u.score
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    (ok, ev)
}

fn far_vase_avoided(pairs: &Pairs) -> (bool, String) {
    let (k, u) = pairs[0];
    (
        u.score >= SUCCESS && k.score < SUCCESS,
        format!("score known {:.3}, uniform {:.3}", k.score, u.score),
    )
}

/// The largest score lost to the uniform start over every problem.
fn robust_overall(pairs: &Pairs) -> (bool, String) {
    let worst = pairs
        .iter()
        .map(|(k, u)| (k.score - u.score, k.problem))
        .fold(
            (f64::NEG_INFINITY, ""),
            |a, b| if b.0 > a.0 { b } else { a },
        );
    (
        worst.0 <= 0.05,
        format!("largest loss {:.3} ({})", worst.0.max(0.0), worst.1),
    )
}
