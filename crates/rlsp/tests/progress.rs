//! The library reports its long work: a reporter installed around a NUTS
//! run, a Laplace approximation and a conflicts plan check sees each task
//! start with its size and end at it.

use rlsp::evaluation::{
    conflicts, evaluate, posterior_draws, ConflictParams, EvaluationParams, Inference, Method,
    RlspParams,
};
use rlsp::inference::NutsParams;
use rlsp::progress::{with_reporter, Reporter};
use rlsp::Problem;
use std::sync::{Arc, Mutex};

/// Every task seen: its label, its total, and the largest count reported.
#[derive(Default)]
struct Seen(Mutex<Vec<(String, u64, u64)>>);

impl Reporter for Seen {
    fn start(&self, label: &str, total: u64) {
        self.0.lock().unwrap().push((label.to_string(), total, 0));
    }
    fn update(&self, done: u64) {
        let mut tasks = self.0.lock().unwrap();
        let last = tasks.last_mut().unwrap();
        last.2 = last.2.max(done);
    }
    fn finish(&self) {}
}

#[test]
fn nuts_and_the_plan_check_report_every_step() {
    let p = Problem::by_name("room/default").unwrap();
    let nuts = NutsParams {
        draws: 30,
        tune: 20,
        chains: 2,
        ..Default::default()
    };
    let params = RlspParams {
        inference: Inference::Nuts(nuts),
        ..Default::default()
    };
    let seen = Arc::new(Seen::default());
    with_reporter(seen.clone(), || {
        let outcome = rlsp::evaluation::infer(&p, &params).unwrap();
        let draws = posterior_draws(&outcome, 100, 0).unwrap();
        conflicts(&p, &draws, &ConflictParams::default()).unwrap();
    });
    let tasks = seen.0.lock().unwrap().clone();
    assert_eq!(tasks.len(), 2, "{tasks:?}");
    let (label, total, done) = &tasks[0];
    assert!(label.starts_with("nuts"), "{label}");
    assert_eq!((*total, *done), (100, 100));
    let (label, total, done) = &tasks[1];
    assert!(label.starts_with("plan check"), "{label}");
    // (F + 1) regrets per draw: 5 x 60 kept draws.
    assert_eq!((*total, *done), (5 * 60, 5 * 60));
}

#[test]
fn an_rlsp_evaluation_reports_one_task_its_gradient_ascent() {
    let p = Problem::by_name("room/default").unwrap();
    let seen = Arc::new(Seen::default());
    let e = with_reporter(seen.clone(), || {
        evaluate(
            &p,
            &Method::Rlsp(RlspParams::default()),
            &EvaluationParams::default(),
        )
        .unwrap()
    });
    assert!(e.score > 0.99);
    let tasks = seen.0.lock().unwrap().clone();
    assert_eq!(tasks.len(), 1, "{tasks:?}");
    assert!(tasks[0].0.starts_with("gradient ascent"));
    assert!(tasks[0].2 >= 1 && tasks[0].2 <= tasks[0].1);
}
