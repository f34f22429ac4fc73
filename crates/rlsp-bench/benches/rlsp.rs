//! `cargo bench -p rlsp-bench`: one gradient per paper problem (both algorithms),
//! the scalable families (building the MDP and one adjoint gradient),
//! relative reachability on the largest problems, the passes of `rlsp
//! explain`, the whole Table 1, and soft value iteration at the cost
//! model's base size.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rlsp::inference::GradientAlgorithm;
use rlsp::{InferenceProblem, Initial, Prior, Problem, PROBLEM_NAMES};

/// The posterior of `p` from a known or a uniform start, no prior.
fn posterior<'a>(p: &'a Problem, initial: &Initial) -> InferenceProblem<'a> {
    InferenceProblem::new(
        p.mdp(),
        p.observed_state,
        initial,
        p.horizon,
        1.0,
        Prior::None,
    )
    .unwrap()
}

fn gradients(c: &mut Criterion) {
    let mut group = c.benchmark_group("gradient");
    for name in PROBLEM_NAMES {
        let p = Problem::by_name(name).unwrap();
        for (label, initial) in [("known", p.start.clone()), ("uniform", Initial::Uniform)] {
            let ip = posterior(&p, &initial);
            for (alg_name, alg) in [
                ("adjoint", GradientAlgorithm::Adjoint),
                ("dp", GradientAlgorithm::Dp),
            ] {
                group.bench_with_input(
                    BenchmarkId::new(format!("{name}/{label}"), alg_name),
                    &alg,
                    |b, &alg| {
                        b.iter(|| {
                            ip.log_likelihood_gradient(p.true_theta().unwrap(), alg)
                                .unwrap()
                        })
                    },
                );
            }
        }
    }
    group.finish();
}

fn families(c: &mut Criterion) {
    let mut group = c.benchmark_group("family");
    group.sample_size(10);
    group.bench_function("room/grid-64-8/build", |b| {
        b.iter(|| Problem::by_name("room/grid-64-8").unwrap())
    });
    for name in ["room/grid-64-8", "room/grid-32-6-onehot", "apples/grid-8-4"] {
        let p = Problem::by_name(name).unwrap();
        for (label, initial) in [("known", p.start.clone()), ("uniform", Initial::Uniform)] {
            let ip = posterior(&p, &initial);
            group.bench_function(format!("{name}/{label}/adjoint"), |b| {
                b.iter(|| {
                    ip.log_likelihood_gradient(p.true_theta().unwrap(), GradientAlgorithm::Adjoint)
                        .unwrap()
                })
            });
        }
    }
    group.finish();
}

/// The impact penalties side by side on the paper's two large problems:
/// relative reachability against the inaction (the paper's) and stepwise
/// baselines, AUP against the stepwise (its default) and inaction baselines,
/// and AUP's whole evaluation (penalty, planning, scoring).
fn impact_penalties(c: &mut Criterion) {
    use rlsp::evaluation::{evaluate, AupParams, EvaluationParams, Method};
    use rlsp::penalties::{
        attainable_utility, relative_reachability_with, Auxiliary, Baseline, AUXILIARY_DISCOUNT,
    };
    let mut group = c.benchmark_group("impact_penalties");
    group.sample_size(10);
    for name in ["apples/default", "batteries/hard"] {
        let p = Problem::by_name(name).unwrap();
        let (mdp, s0) = (p.mdp(), p.observed_state);
        for baseline in [Baseline::Inaction, Baseline::Stepwise] {
            group.bench_function(format!("{name} reachability {}", baseline.name()), |b| {
                b.iter(|| relative_reachability_with(mdp, s0, 20, baseline).unwrap())
            });
        }
        for baseline in [Baseline::Stepwise, Baseline::Inaction] {
            group.bench_function(format!("{name} aup {}", baseline.name()), |b| {
                b.iter(|| {
                    let aux = Auxiliary::default();
                    attainable_utility(mdp, s0, 20, aux, AUXILIARY_DISCOUNT, baseline).unwrap()
                })
            });
        }
        group.bench_function(format!("{name} evaluate aup"), |b| {
            let method = Method::Aup(AupParams::default());
            b.iter(|| evaluate(&p, &method, &EvaluationParams::default()).unwrap())
        });
    }
    group.finish();
}

/// The passes `rlsp explain` runs after the inference, at the true reward:
/// the past (one backward pass: counts, most likely past, marginals) and
/// the evidence up to 2 H, on every paper problem and the million-state
/// room.
fn explain(c: &mut Criterion) {
    let mut group = c.benchmark_group("explain");
    group.sample_size(10);
    for name in PROBLEM_NAMES.iter().copied().chain(["room/grid-64-8"]) {
        let p = Problem::by_name(name).unwrap();
        let theta = p.true_theta().unwrap();
        for (label, initial) in [("known", p.start.clone()), ("uniform", Initial::Uniform)] {
            let ip = posterior(&p, &initial);
            group.bench_function(format!("{name}/{label}"), |b| {
                b.iter(|| {
                    let past = ip.past(theta).unwrap();
                    let counts = past.feature_counts().unwrap();
                    let most_likely = past.most_likely_past().unwrap();
                    let marginals = past.marginals();
                    let evidence = ip.horizon_evidence(theta, 2 * p.horizon).unwrap();
                    (counts, most_likely, marginals, evidence)
                })
            });
        }
    }
    group.finish();
}

fn table1(c: &mut Criterion) {
    let mut group = c.benchmark_group("table1");
    group.sample_size(10);
    group.bench_function("all 24 cells", |b| {
        b.iter(|| rlsp::table1::table1().unwrap())
    });
    group.finish();
}

/// Soft (and hard) value iteration on `rlsp bench scaling`'s base size,
/// its random MDP (|S| 4096, H 20, |A| 4, F 8, up to 3 successors within a
/// band of 8 states): divide the time by |S| |A| H = 327,680 for the cost
/// per pair and step.
fn soft_planning(c: &mut Criterion) {
    use rlsp::planning::{value_iteration, Reward};
    let (n, h, na, f) = (4096, 20, 4, 8);
    let mdp = rlsp::testing::random_mdp_within(n as u64 ^ 0x5ca1e, n, na, f, 3, 8);
    let theta: Vec<f64> = (0..f).map(|i| ((i % 5) as f64 - 2.0) / 4.0).collect();
    let r = mdp.reward(&theta).unwrap();
    let mut group = c.benchmark_group("planning");
    for tau in [1.0, 0.1, 0.0] {
        group.bench_function(
            format!("value_iteration/4096x4x20/temperature-{tau}"),
            |b| b.iter(|| value_iteration(&mdp, Reward::Stationary(&r), h, tau).unwrap()),
        );
    }
    group.finish();
}

criterion_group!(
    benches,
    soft_planning,
    gradients,
    families,
    impact_penalties,
    explain,
    table1
);
criterion_main!(benches);
