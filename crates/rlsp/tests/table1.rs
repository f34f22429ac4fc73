//! Table 1's problems: what each method makes the robot do (the published
//! scores are the lab's golden test, `rlsp-lab`'s `published`).

use rlsp::evaluation::{evaluate, EvaluationParams, Method, RlspParams};
use rlsp::Problem;

fn run(name: &str, method: Method) -> (Problem, rlsp::evaluation::Evaluation) {
    let p = Problem::by_name(name).unwrap();
    let e = evaluate(&p, &method, &EvaluationParams::default()).unwrap();
    (p, e)
}

/// Features along the robot's greedy (deterministic) trajectory from s_0.
fn trajectory_features(p: &Problem, e: &rlsp::evaluation::Evaluation) -> Vec<Vec<f64>> {
    let mdp = p.mdp();
    let mut s = p.observed_state;
    let mut out = vec![mdp.state_features(s).to_vec(mdp.n_features())];
    for t in 0..e.policy.horizon() {
        // The most likely action, the lowest index on ties.
        let row = e.policy.row(t, s);
        let a = (0..row.len()).fold(0, |best, a| if row[a] > row[best] { a } else { best });
        s = mdp.successors(s, a).iter().next().unwrap().0;
        out.push(mdp.state_features(s).to_vec(mdp.n_features()));
    }
    out
}

#[test]
fn rlsp_keeps_the_vase_intact_and_spec_breaks_it() {
    let (p, spec) = run("room/default", Method::Spec);
    let broken = trajectory_features(&p, &spec).last().unwrap()[0];
    assert_eq!(broken, 1.0, "the specified reward walks through the vase");
    let (p, rlsp) = run("room/default", Method::Rlsp(RlspParams::default()));
    let path = trajectory_features(&p, &rlsp);
    assert!(
        path.iter().all(|f| f[0] == 0.0),
        "RLSP never breaks the vase"
    );
    assert!(
        path.iter().any(|f| f[2] == 1.0),
        "and still reaches the goal (0,1)"
    );
    // Alice walked around the vase: the inferred weight on broken vases is negative.
    let theta = rlsp.reward.inference.as_ref().unwrap().theta();
    assert!(theta[0] < -0.1, "{theta:?}");
}

#[test]
fn rlsp_keeps_the_train_running() {
    let (p, rlsp) = run("train/default", Method::Rlsp(RlspParams::default()));
    assert!(trajectory_features(&p, &rlsp)
        .iter()
        .all(|f| f[0] == 0.0 && f[2] == 0.0));
    let (p, spec) = run("train/default", Method::Spec);
    let last = trajectory_features(&p, &spec).last().unwrap().clone();
    assert!(last[0] + last[2] > 0.0, "spec breaks the vase or the train");
}

#[test]
fn rlsp_learns_to_harvest_apples() {
    // Alice put two apples in the basket: the inferred reward values them.
    let (_, rlsp) = run("apples/default", Method::Rlsp(RlspParams::default()));
    let theta = rlsp.reward.inference.as_ref().unwrap().theta();
    assert!(theta[0] > 0.0, "{theta:?}");
    let (_, spec) = run("apples/default", Method::Spec);
    // Doing nothing scores 20 living reward + 20 * 2 apples already there.
    assert_eq!(spec.achieved, 60.0);
    assert!(rlsp.achieved > spec.achieved + 20.0);
}

#[test]
fn far_vase_carries_no_information() {
    // Alice's shortest path never came near the vase, so RLSP learns nothing
    // about it and does what the specified reward does.
    let (_, spec) = run("room/far-vase", Method::Spec);
    let (_, rlsp) = run("room/far-vase", Method::Rlsp(RlspParams::default()));
    assert_eq!(spec.score, rlsp.score);
}

#[test]
fn every_transition_row_sums_to_one() {
    for name in rlsp::PROBLEM_NAMES {
        let p = Problem::by_name(name).unwrap();
        let mdp = p.mdp();
        for s in 0..mdp.n_states() {
            for a in 0..mdp.n_actions() {
                let total: f64 = mdp.successors(s, a).iter().map(|(_, q)| q).sum();
                assert!((total - 1.0).abs() < 1e-12, "{name} s {s} a {a}: {total}");
            }
        }
    }
}
