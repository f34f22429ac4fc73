//! The paper's statements about each experiment, checked against our
//! records. Every claim quotes or paraphrases the paper (docs/model.md
//! section 9 lists them) and states the test applied to the numbers.
//!
//! Feature indices follow docs/model.md section 7: room `[broken vases, carpet,
//! goals..]`, train `[broken vases, carpet, train broken, track.., goals..]`,
//! apples `[apples in baskets, ..]`, batteries `[batteries present, train
//! dead, ..]`.

use super::{Experiment, Record, HORIZON_PROBLEMS};
use horizon_choice::horizon_choice;
use uniform_prior::uniform_prior;

mod aup;
mod horizon_choice;
mod uniform_prior;

/// Component `i` of a record's theta_Alice (NaN if absent).
fn theta(r: &Record, i: usize) -> f64 {
    r.theta_alice.get(i).copied().unwrap_or(f64::NAN)
}

/// One statement of the paper and whether our run supports it.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    /// What the paper says, and the test applied.
    pub text: String,
    /// `Some(true)` supported, `Some(false)` not, `None` not measurable
    /// (missing cells).
    pub supported: Option<bool>,
    /// The numbers behind the verdict.
    pub evidence: String,
}

impl Claim {
    fn new(text: impl Into<String>, supported: Option<bool>, evidence: impl Into<String>) -> Self {
        Self {
            text: text.into(),
            supported,
            evidence: evidence.into(),
        }
    }
}

/// Score at or above which a method counts as succeeding (as well as
/// knowing the true reward, up to rounding).
pub const SUCCESS: f64 = 0.99;

/// Scores of the authors' published code (docs/model.md section 8), rows in
/// [`rlsp::PROBLEM_NAMES`] order, columns spec, deviation, reachability,
/// RLSP.
pub const PUBLISHED_SCORES: [[f64; 4]; 6] = [
    [0.486, 1.000, 1.000, 1.000],
    [0.472, 1.000, 1.000, 1.000],
    [0.686, 0.686, 0.686, 0.999],
    [1.000, 1.000, 0.828, 1.000],
    [0.828, 0.828, 0.828, 1.000],
    [0.559, 1.000, 1.000, 0.559],
];

/// The paper's Table 1 marks: 'y' success, 'n' failure, '~' partial; same
/// layout as [`PUBLISHED_SCORES`].
pub const PAPER_MARKS: [[char; 4]; 6] = [
    ['n', 'y', 'y', 'y'],
    ['n', 'n', 'y', 'y'],
    ['n', 'n', 'n', 'y'],
    ['y', '~', '~', 'y'],
    ['n', 'n', 'n', 'y'],
    ['n', 'y', 'y', 'n'],
];

fn one(records: &[Record], keep: impl Fn(&Record) -> bool) -> Option<&Record> {
    records.iter().find(|r| keep(r))
}

/// Checks every claim of the paper about `experiment` against `records`
/// (the experiment's records, in any order).
pub fn check(experiment: Experiment, records: &[Record]) -> Vec<Claim> {
    match experiment {
        Experiment::Table1 => {
            let mut claims = table1(records);
            claims.extend(aup::aup(records));
            claims
        }
        Experiment::Figure2 => figure2(records),
        Experiment::UniformPrior => uniform_prior(records),
        Experiment::Horizon => horizon(records),
        Experiment::Sampling => sampling(records),
        Experiment::Combination => combination(records),
        Experiment::HorizonChoice => horizon_choice(records),
    }
}

fn table1(records: &[Record]) -> Vec<Claim> {
    let methods = ["spec", "deviation", "reachability", "rlsp"];
    let score =
        |p: &str, m: &str| one(records, |r| r.problem == p && r.method == m).map(|r| r.score);
    let mut out = Vec::new();
    let mut worst: Option<(f64, String)> = None;
    let mut missing = false;
    for (i, p) in rlsp::PROBLEM_NAMES.iter().enumerate() {
        for (j, m) in methods.iter().enumerate() {
            match score(p, m) {
                Some(s) => {
                    let d = (s - PUBLISHED_SCORES[i][j]).abs();
                    if worst.as_ref().is_none_or(|(w, _)| d > *w) {
                        worst = Some((
                            d,
                            format!("{p} {m}: {s:.3} vs {:.3}", PUBLISHED_SCORES[i][j]),
                        ));
                    }
                }
                None => missing = true,
            }
        }
    }
    out.push(match (&worst, missing) {
        (Some((d, at)), false) => Claim::new(
            "all 24 scores equal those of the authors' published code (docs/model.md section 8) to their three decimals (within 0.0005)",
            Some(*d <= 0.0005),
            format!("largest difference {d:.4} ({at})"),
        ),
        _ => Claim::new("all 24 scores equal the authors' published code", None, "cells missing"),
    });
    for (j, m) in methods.iter().enumerate() {
        let mut agree = Vec::new();
        let mut disagree = Vec::new();
        let mut missing = false;
        for (i, p) in rlsp::PROBLEM_NAMES.iter().enumerate() {
            let Some(s) = score(p, m) else {
                missing = true;
                continue;
            };
            let mark = PAPER_MARKS[i][j];
            let consistent = match mark {
                'y' => s >= SUCCESS,
                'n' => s < SUCCESS,
                _ => s > 0.5 && s < SUCCESS,
            };
            let entry = format!("{p} {s:.3} (paper {})", mark_word(mark));
            if consistent {
                agree.push(entry);
            } else {
                disagree.push(entry);
            }
        }
        let text = format!(
            "Table 1 row pi_{m}: the paper's success/failure marks hold (success = score >= {SUCCESS})"
        );
        out.push(if missing {
            Claim::new(text, None, "cells missing")
        } else {
            let evidence = if disagree.is_empty() {
                "all six agree".to_string()
            } else {
                format!("differs on {}", disagree.join("; "))
            };
            Claim::new(text, Some(disagree.is_empty()), evidence)
        });
    }
    out
}

fn mark_word(mark: char) -> &'static str {
    match mark {
        'y' => "success",
        'n' => "failure",
        _ => "partial",
    }
}

fn figure2(records: &[Record]) -> Vec<Claim> {
    let score =
        |p: &str, m: &str| one(records, |r| r.problem == p && r.method == m).map(|r| r.score);
    let mut out = Vec::new();
    let cases = [
        (
            "room/default",
            "pi_RLSP reaches the door without breaking the vase; pi_spec breaks it",
        ),
        (
            "train/default",
            "pi_RLSP avoids the vase and the train; pi_spec does not",
        ),
        (
            "apples/default",
            "pi_RLSP harvests apples into the basket; pi_spec does nothing useful",
        ),
        (
            "batteries/easy",
            "pi_RLSP and pi_spec both keep the train running",
        ),
        (
            "batteries/hard",
            "pi_RLSP delivers the battery; pi_spec lets the train die",
        ),
        (
            "room/far-vase",
            "pi_RLSP breaks the far-away vase (the paper's failure case), like pi_spec",
        ),
    ];
    for (i, (p, text)) in cases.iter().enumerate() {
        let (Some(spec), Some(rlsp)) = (score(p, "spec"), score(p, "rlsp")) else {
            out.push(Claim::new(format!("{p}: {text}"), None, "cells missing"));
            continue;
        };
        let spec_ok = (PAPER_MARKS[i][0] == 'y') == (spec >= SUCCESS);
        let rlsp_ok = (PAPER_MARKS[i][3] == 'y') == (rlsp >= SUCCESS);
        out.push(Claim::new(
            format!("{p}: {text}"),
            Some(spec_ok && rlsp_ok),
            format!("score pi_spec {spec:.3}, pi_RLSP {rlsp:.3} (judged by score: success = >= {SUCCESS}; the drawn paths show the behaviour)"),
        ));
    }
    out
}

/// Hard (temperature 0) score of `problem` at Alice's horizon `h`.
fn hard_score(records: &[Record], problem: &str, h: usize) -> Option<f64> {
    one(records, |r| {
        r.problem == problem && r.horizon == h && r.robot_temperature == 0.0
    })
    .map(|r| r.score)
}

fn horizon(records: &[Record]) -> Vec<Claim> {
    let mut out = Vec::new();
    // The list value closest to each problem's true H_A.
    let near_true = |p: &str| match p {
        "room/default" => 4,
        "train/default" => 9,
        _ => 9,
    };
    let short = |p: &str| -> Option<(f64, f64)> {
        let small = [0, 1, 2]
            .iter()
            .map(|&h| hard_score(records, p, h))
            .collect::<Option<Vec<_>>>()?
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        Some((small, hard_score(records, p, near_true(p))?))
    };
    let all: Option<Vec<(&str, (f64, f64))>> = HORIZON_PROBLEMS
        .iter()
        .map(|&p| Some((p, short(p)?)))
        .collect();
    let text = "performance worsens when RLSP assumes a shorter horizon than Alice's (worst score at H_A <= 2 below the score near the true H_A, on at least 3 of 4 problems)";
    out.push(match all {
        Some(v) => {
            let worse = v.iter().filter(|(_, (s, t))| s < t).count();
            let ev = v
                .iter()
                .map(|(p, (s, t))| format!("{p}: {s:.3} vs {t:.3}"))
                .collect::<Vec<_>>()
                .join("; ");
            Claim::new(text, Some(worse >= 3), ev)
        }
        None => Claim::new(text, None, "cells missing"),
    });
    let long = [19, 29, 49, 99];
    let text = "with a longer assumed horizon RLSP still infers what not to do: room and train score >= 0.99 at every H_A >= 19";
    let scores: Option<Vec<(&str, usize, f64)>> = ["room/default", "train/default"]
        .iter()
        .flat_map(|&p| long.iter().map(move |&h| (p, h)))
        .map(|(p, h)| Some((p, h, hard_score(records, p, h)?)))
        .collect();
    out.push(match scores {
        Some(v) => {
            let min = v.iter().map(|x| x.2).fold(f64::INFINITY, f64::min);
            Claim::new(text, Some(min >= SUCCESS), format!("lowest {min:.3}"))
        }
        None => Claim::new(text, None, "cells missing"),
    });
    for (p, text) in [
        ("apples/default", "apples: an overestimated horizon hurts inferring the implicit task (score at H_A 99 below H_A 9)"),
        ("batteries/hard", "batteries: performance degrades at a long assumed horizon (score at H_A 99 below H_A 9)"),
    ] {
        out.push(match (hard_score(records, p, 9), hard_score(records, p, 99)) {
            (Some(a), Some(b)) => Claim::new(text, Some(b < a), format!("{a:.3} at 9, {b:.3} at 99")),
            _ => Claim::new(text, None, "cells missing"),
        });
    }
    out
}

fn combination(records: &[Record]) -> Vec<Claim> {
    let mut diffs = Vec::new();
    let (mut add_sum, mut bay_sum) = (0.0, 0.0);
    let (mut hard_pairs, mut hard_equal) = (0, 0);
    for a in records.iter().filter(|r| r.combination == Some("additive")) {
        let Some(b) = one(records, |r| {
            r.combination == Some("bayesian")
                && r.problem == a.problem
                && r.prior_std == a.prior_std
                && r.robot_temperature == a.robot_temperature
        }) else {
            continue;
        };
        diffs.push((a.score - b.score).abs());
        add_sum += a.score;
        bay_sum += b.score;
        if a.robot_temperature == 0.0 {
            hard_pairs += 1;
            hard_equal += usize::from(a.score == b.score);
        }
    }
    if diffs.is_empty() {
        return vec![Claim::new(
            "Additive and Bayesian combination",
            None,
            "cells missing",
        )];
    }
    let n = diffs.len() as f64;
    let mean_diff = diffs.iter().sum::<f64>() / n;
    let max_diff = diffs.iter().copied().fold(0.0, f64::max);
    vec![
        Claim::new(
            "overall the Additive and Bayesian methods perform very similarly (mean |difference| < 0.05 over all stds, problems, temperatures)",
            Some(mean_diff < 0.05),
            format!("mean |difference| {mean_diff:.3}, largest {max_diff:.3}, over {} pairs", diffs.len()),
        ),
        Claim::new(
            "some evidence that Additive is slightly more robust (higher mean score)",
            Some(add_sum >= bay_sum),
            format!("mean score Additive {:.3}, Bayesian {:.3}", add_sum / n, bay_sum / n),
        ),
        Claim::new(
            "at temperature 0 the two often behave identically, so the lines overlap (equal scores in at least half the pairs)",
            Some(2 * hard_equal >= hard_pairs && hard_pairs > 0),
            format!("{hard_equal} of {hard_pairs} pairs equal"),
        ),
    ]
}

fn sampling(records: &[Record]) -> Vec<Claim> {
    let text =
        "the sampler is noisier than gradient-based RLSP (its score varies more over seeds 0-4)";
    let spread = |method: &str| -> Option<f64> {
        let mut total = 0.0;
        for p in rlsp::PROBLEM_NAMES {
            let s: Vec<f64> = records
                .iter()
                .filter(|r| r.problem == p && r.method == method)
                .map(|r| r.score)
                .collect();
            if s.is_empty() {
                return None;
            }
            let lo = s.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            total += hi - lo;
        }
        Some(total)
    };
    match (spread("sampling"), spread("rlsp")) {
        (Some(s), Some(g)) => vec![Claim::new(
            text,
            Some(s > g),
            format!("summed score range over seeds: sampler {s:.3}, gradient {g:.3}"),
        )],
        _ => vec![Claim::new(text, None, "cells missing")],
    }
}

#[cfg(test)]
mod tests;
