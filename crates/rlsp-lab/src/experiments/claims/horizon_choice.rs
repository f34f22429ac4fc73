//! Choosing Alice's horizon from s_0 (docs/model.md section 10): the paper
//! names the choice of H_A an open problem (Section 6, "Hyperparameter
//! choice") and offers no criterion, so these are the two things a
//! criterion must do, checked for the Laplace evidence.

use super::{Claim, Record};

/// The (true, chosen) records of one problem and start.
fn pair<'a>(records: &'a [Record], p: &str, start: &str) -> Option<(&'a Record, &'a Record)> {
    let find = |m: &str| {
        records
            .iter()
            .find(|r| r.problem == p && r.start == start && r.method == m)
    };
    find("rlsp").zip(find("rlsp-auto-horizon"))
}

/// The claims for one start ("known" or "uniform").
fn for_start(records: &[Record], start: &str) -> [Claim; 2] {
    let mut recovered = Vec::new();
    let mut missed = Vec::new();
    let mut worse = Vec::new();
    let mut better = Vec::new();
    let mut missing = false;
    for p in rlsp::PROBLEM_NAMES {
        let Some((truth, chosen)) = pair(records, p, start) else {
            missing = true;
            continue;
        };
        let h = format!("{p} {} vs {}", chosen.horizon, truth.horizon);
        if chosen.horizon == truth.horizon {
            recovered.push(h);
        } else {
            missed.push(h);
        }
        let scores = format!("{p} {:.3} vs {:.3}", chosen.score, truth.score);
        if chosen.score < truth.score - 0.0005 {
            worse.push(scores);
        } else if chosen.score > truth.score + 0.0005 {
            better.push(scores);
        }
    }
    let list = |v: &[String]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join("; ")
        }
    };
    [
        Claim::new(
            format!("with the {start} start, the horizon of largest Laplace evidence is Alice's true H_A on all six problems"),
            (!missing).then_some(missed.is_empty()),
            if missing {
                "cells missing".into()
            } else {
                format!("chosen vs true: equal on {}; differs on {}", recovered.len(), list(&missed))
            },
        ),
        Claim::new(
            format!("with the {start} start, RLSP at the chosen horizon scores as well as at the true H_A on all six problems (within 0.0005)"),
            (!missing).then_some(worse.is_empty()),
            if missing {
                "cells missing".into()
            } else {
                format!("chosen vs true H_A: worse on {}; better on {}", list(&worse), list(&better))
            },
        ),
    ]
}

/// The claims of the horizon-choice experiment.
pub(super) fn horizon_choice(records: &[Record]) -> Vec<Claim> {
    ["known", "uniform"]
        .into_iter()
        .flat_map(|s| for_start(records, s))
        .collect()
}
