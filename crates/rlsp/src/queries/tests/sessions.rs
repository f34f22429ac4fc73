//! Questions to Alice and the cautious robot (docs/model.md section 13).

use crate::evaluation::{evaluate, EvaluationParams, Inference, Method, Planner, Risk, RlspParams};
use crate::inference::{AnswerModel, Answered, Answers, NutsParams, Question};
use crate::queries::{simulated_reply, Acquisition, AskParams, Asking, Belief, QuestionKinds};
use crate::Problem;
use rand::SeedableRng;

fn nuts(draws: usize) -> RlspParams {
    RlspParams {
        inference: Inference::Nuts(NutsParams {
            draws,
            tune: draws,
            ..NutsParams::default()
        }),
        ..RlspParams::default()
    }
}

#[test]
fn on_the_far_vase_one_question_or_caution_walks_around_it() {
    let p = Problem::by_name("room/far-vase").unwrap();
    let eval = EvaluationParams::default();
    let plain = evaluate(&p, &Method::Rlsp(nuts(500)), &eval).unwrap();
    assert!(
        plain.score < 0.9,
        "the mean's plan breaks the vase: {}",
        plain.score
    );
    let cautious = RlspParams {
        risk: Risk::Cvar(0.1),
        ..nuts(500)
    };
    let e = evaluate(&p, &Method::Rlsp(cautious), &eval).unwrap();
    assert!((e.score - 1.0).abs() < 1e-9, "cautious: {}", e.score);
    // The same caution from the session's own draws.
    let start = Asking::new(&p, &nuts(500), &eval, AskParams::default()).unwrap();
    assert_eq!(
        start.cautious_score(Risk::Cvar(0.1)).unwrap(),
        Some(e.score)
    );
    assert!(start.initial_score().unwrap() < 0.9);
    let truth = p.true_theta().unwrap().to_vec();
    let ask = |questions, n: usize| {
        let mut session = start
            .restart(AskParams {
                questions,
                ..AskParams::default()
            })
            .unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let mut texts = Vec::new();
        for _ in 0..n {
            let q = session
                .next_query()
                .unwrap()
                .expect("a question worth asking");
            assert!(q.value > 0.0);
            texts.push(q.text.clone());
            let reply = simulated_reply(&q.question, &truth, &AnswerModel::default(), &mut rng);
            session.answer(q, reply).unwrap();
        }
        (session.score().unwrap().unwrap(), texts)
    };
    // Asked about a feature, the robot asks about the vase first, and
    // walks around it once told.
    let (score, texts) = ask(QuestionKinds::Features, 1);
    assert!((score - 1.0).abs() < 1e-9, "{score} {texts:?}");
    assert!(texts[0].contains("broken_vases"), "{texts:?}");
    // Comparisons: the first question weighs the vase against Alice's own
    // goal (its answer is noisy under theta_true), the second settles it.
    let (score, texts) = ask(QuestionKinds::Comparisons, 2);
    assert!((score - 1.0).abs() < 1e-9, "{score} {texts:?}");
}

#[test]
fn restarted_sessions_with_the_same_replies_reuse_the_reruns_and_change_nothing() {
    // min_ess 1: the inference runs again after every reply, so each round
    // is a rerun whose draws a later session may find kept. Replies are
    // chosen, so which sessions share how many is known.
    let p = Problem::by_name("room/far-vase").unwrap();
    let eval = EvaluationParams::default();
    let params = AskParams {
        min_ess: 1.0,
        ..AskParams::default()
    };
    let session = |start: &Asking, model: AnswerModel, replies: [usize; 3]| {
        let mut s = start.restart(AskParams { model, ..params }).unwrap();
        let mut k = 0;
        s.run(
            3,
            |q| {
                k += 1;
                Ok::<_, crate::RlspError>(replies[k - 1] % q.replies().len())
            },
            |_, _| {},
        )
        .unwrap();
        s.rounds().to_vec()
    };
    let start = Asking::new(&p, &nuts(100), &eval, params).unwrap();
    let model = AnswerModel::default();
    let first = session(&start, model, [0, 0, 0]);
    assert_eq!(first.len(), 3);
    assert!(
        first.iter().all(|r| r.resampled),
        "every reply reran the inference"
    );
    assert_eq!(start.reused_runs(), 0);
    // The same replies again: every rerun is found, and the rounds are
    // those of the first session, bit for bit.
    assert_eq!(session(&start, model, [0, 0, 0]), first);
    assert_eq!(start.reused_runs(), 3);
    // The same first reply, then another: one run shared, and the rounds
    // are those of a start that kept nothing.
    let other = session(&start, model, [0, 1, 0]);
    assert_eq!(start.reused_runs(), 4);
    assert_eq!(other[0], first[0]);
    assert_ne!(other[1].reply, first[1].reply);
    let cold = Asking::new(&p, &nuts(100), &eval, params).unwrap();
    assert_eq!(session(&cold, model, [0, 1, 0]), other);
    assert_eq!(cold.reused_runs(), 0);
    assert_eq!(session(&cold, model, [0, 0, 0]), first);
    // Another answer model makes other likelihood terms: nothing shared.
    let noisier = AnswerModel {
        noise: 0.2,
        ..model
    };
    let before = start.reused_runs();
    let _ = session(&start, noisier, [0, 0, 0]);
    assert_eq!(start.reused_runs(), before);
    // A session that is never restarted keeps nothing (its replies only
    // grow, so it could never find them again).
    let mut lone = Asking::new(&p, &nuts(100), &eval, params).unwrap();
    for _ in 0..2 {
        let q = lone.next_query().unwrap().unwrap();
        lone.answer(q, 0).unwrap();
    }
    assert_eq!(lone.rounds(), &first[..2]);
    assert_eq!(lone.reused_runs(), 0);
}

#[test]
fn reweighted_draws_agree_with_nuts_on_the_posterior_with_the_answer() {
    let p = Problem::by_name("room/far-vase").unwrap();
    let eval = EvaluationParams::default();
    let rlsp = nuts(1000);
    let mut session = Asking::new(
        &p,
        &rlsp,
        &eval,
        AskParams {
            min_ess: 1e-9,
            ..AskParams::default()
        },
    )
    .unwrap();
    let q = session.next_query().unwrap().unwrap();
    let question = q.question.clone();
    let round = session.answer(q, 1).unwrap().clone();
    assert!(!round.resampled);
    let (offset, scale) = rlsp.combination.as_affine(&p.theta_spec);
    let answers = Answers {
        offset,
        scale,
        model: AnswerModel::default(),
        answered: vec![Answered { question, reply: 1 }],
    };
    let rerun = crate::evaluation::infer_with_answers(&p, &rlsp, Some(answers)).unwrap();
    let chains = rerun.nuts().unwrap();
    let summary = chains.summary();
    let mean = chains.mean();
    for (f, s) in round.posterior.iter().enumerate() {
        // Monte-Carlo error of each estimate from its effective sample size.
        let se = (s.std.powi(2) / round.ess + s.std.powi(2) / summary.ess_bulk[f]).sqrt();
        assert!(
            (s.mean - mean[f]).abs() < 4.0 * se,
            "{}: reweighted {} vs NUTS {} (se {se})",
            s.feature,
            s.mean,
            mean[f]
        );
    }
    // The answer moved the posterior: it is not the prior's test.
    let moved = round.posterior.iter().map(|s| s.mean).collect::<Vec<_>>();
    let before = Asking::new(&p, &rlsp, &eval, AskParams::default()).unwrap();
    let before = before.belief().summary(p.mdp().feature_names());
    assert!(
        moved
            .iter()
            .zip(&before)
            .any(|(m, b)| (m - b.mean).abs() > 0.1),
        "{moved:?}"
    );
}

/// EVOI by brute force: every action sequence of a deterministic problem
/// is a plan; the best posterior-expected return before and after each
/// reply is a maximum over them.
#[test]
fn evoi_equals_brute_force_over_every_plan() {
    let p = Problem::by_name("room/default").unwrap();
    let eval = EvaluationParams {
        horizon_states: 4,
        ..EvaluationParams::default()
    };
    let planner = Planner::new(&p, &eval).unwrap();
    let mdp = p.mdp();
    let (na, d) = (mdp.n_actions(), mdp.n_features());
    // Every sequence of 3 actions: its feature counts over 4 states.
    let mut plans = Vec::new();
    for code in 0..na.pow(3) {
        let mut s = p.observed_state;
        let mut phi = mdp.features().row(s).to_vec(d);
        let mut c = code;
        for _ in 0..3 {
            let a = c % na;
            c /= na;
            let (s2, _) = mdp.successors(s, a).iter().next().unwrap();
            s = s2;
            for (x, y) in phi.iter_mut().zip(mdp.features().row(s).to_vec(d)) {
                *x += y;
            }
        }
        plans.push(phi);
    }
    let best = |mean: &[f64]| {
        plans
            .iter()
            .map(|phi| phi.iter().zip(mean).map(|(a, b)| a * b).sum::<f64>())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    // A spread of draws around theta_spec.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let draws: Vec<f64> = (0..200 * d)
        .map(|_| rand_distr::Distribution::sample(&rand_distr::StandardNormal, &mut rng))
        .collect::<Vec<f64>>();
    let belief = Belief::new(draws, &p.theta_spec, 1.0).unwrap();
    let model = AnswerModel::default();
    let questions = vec![
        Question::Compare {
            difference: vec![1.0, -0.5, 2.0, 0.0],
        },
        Question::Compare {
            difference: vec![-3.0, 0.0, 0.5, 1.0],
        },
        Question::Feature { feature: 0 },
        Question::Feature { feature: 3 },
    ];
    let values = crate::queries::acquisition_values(
        Acquisition::Evoi,
        &belief,
        &questions,
        &planner,
        &model,
        &mut rng,
    )
    .unwrap();
    let n = belief.len();
    let before = best(&belief.mean_person());
    for (q, v) in questions.iter().zip(&values) {
        let k = q.replies().len();
        let probs = belief.reply_probabilities(q, &model);
        let mut expected = 0.0;
        for a in 0..k {
            let pa: f64 = (0..n).map(|i| probs[i * k + a] / n as f64).sum();
            let mean: Vec<f64> = (0..d)
                .map(|f| {
                    (0..n)
                        .map(|i| probs[i * k + a] / n as f64 * belief.person_row(i)[f])
                        .sum::<f64>()
                        / pa
                })
                .collect();
            expected += pa * best(&mean);
        }
        let brute = expected - before;
        assert!((brute - v).abs() < 1e-9, "{q:?}: {brute} vs {v}");
    }
    assert!(values.iter().any(|&v| v > 1e-6), "{values:?}");
}

/// Every action sequence's feature counts over `steps` actions from
/// `start` on a deterministic MDP.
fn every_plan(mdp: &crate::TabularMdp, start: usize, steps: u32) -> Vec<Vec<f64>> {
    let (na, d) = (mdp.n_actions(), mdp.n_features());
    (0..na.pow(steps))
        .map(|code| {
            let mut s = start;
            let mut phi = mdp.features().row(s).to_vec(d);
            let mut c = code;
            for _ in 0..steps {
                let a = c % na;
                c /= na;
                s = mdp.successors(s, a).iter().next().unwrap().0;
                for (x, y) in phi.iter_mut().zip(mdp.features().row(s).to_vec(d)) {
                    *x += y;
                }
            }
            phi
        })
        .collect()
}

proptest::proptest! {
    #![proptest_config(super::config(24))]

    /// On random deterministic MDPs: EVOI equals brute force over every
    /// action sequence and is never negative; information gain lies in
    /// [0, ln k] and volume removal in [0, 1 - 1/k]; CVaR rises with
    /// alpha to the mean, and at alpha = 1 the cautious plan is worth the
    /// mean's plan.
    #[test]
    fn acquisitions_and_risks_keep_their_bounds(
        seed in 0u64..1000, n in 3usize..12, na in 2usize..4, steps in 1u32..4, spread in 0.2f64..3.0,
    ) {
        use rand::SeedableRng;
        let d = 3;
        let mdp = rlsp_core::testing::random_mdp(seed, n, na, d, 1);
        let world = std::sync::Arc::new(crate::TabularWorld::new(mdp.clone()));
        let p = Problem::new("random", world, crate::Initial::Known(0), 0, vec![0.5, 0.0, -0.5], Some(vec![1.0, -1.0, 0.0]), 1, 1.0).unwrap();
        let eval = EvaluationParams { horizon_states: steps as usize + 1, ..EvaluationParams::default() };
        let planner = Planner::new(&p, &eval).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let draws: Vec<f64> = (0..60 * d)
            .map(|_| spread * rand_distr::Distribution::<f64>::sample(&rand_distr::StandardNormal, &mut rng))
            .collect();
        let belief = Belief::new(draws.clone(), &p.theta_spec, 1.0).unwrap();
        let model = AnswerModel::default();
        let plans = every_plan(&mdp, 0, steps);
        let best = |mean: &[f64]| plans.iter()
            .map(|phi| phi.iter().zip(mean).map(|(a, b)| a * b).sum::<f64>())
            .fold(f64::NEG_INFINITY, f64::max);
        let questions = vec![
            Question::Compare { difference: (0..d).map(|f| plans[seed as usize % plans.len()][f] - plans[0][f]).collect() },
            Question::Compare { difference: vec![1.0, -2.0, 0.5] },
            Question::Feature { feature: (seed % 3) as usize },
        ];
        let evoi = crate::queries::acquisition_values(Acquisition::Evoi, &belief, &questions, &planner, &model, &mut rng).unwrap();
        let info = crate::queries::acquisition_values(Acquisition::Information, &belief, &questions, &planner, &model, &mut rng).unwrap();
        let volume = crate::queries::acquisition_values(Acquisition::Volume, &belief, &questions, &planner, &model, &mut rng).unwrap();
        let nd = belief.len();
        let before = best(&belief.mean_person());
        for (i, q) in questions.iter().enumerate() {
            let k = q.replies().len();
            let probs = belief.reply_probabilities(q, &model);
            let mut expected = 0.0;
            for a in 0..k {
                let pa: f64 = (0..nd).map(|j| probs[j * k + a] / nd as f64).sum();
                let mean: Vec<f64> = (0..d)
                    .map(|f| (0..nd).map(|j| probs[j * k + a] / nd as f64 * belief.person_row(j)[f]).sum::<f64>() / pa)
                    .collect();
                expected += pa * best(&mean);
            }
            let scale = before.abs().max(1.0);
            proptest::prop_assert!((expected - before - evoi[i]).abs() < 1e-9 * scale, "{}: {} vs {}", i, expected - before, evoi[i]);
            proptest::prop_assert!(evoi[i] >= 0.0);
            proptest::prop_assert!(info[i] >= 0.0 && info[i] <= (k as f64).ln() + 1e-12);
            proptest::prop_assert!(volume[i] >= 0.0 && volume[i] <= 1.0 - 1.0 / k as f64 + 1e-12);
        }
        let person = belief.person();
        let plan = planner.plan(&belief.mean_person()).unwrap();
        let returns: Vec<f64> = person.chunks_exact(d).map(|t| plan.value(t)).collect();
        let w = vec![1.0 / nd as f64; nd];
        let mut last = f64::NEG_INFINITY;
        for alpha in [0.05, 0.1, 0.3, 0.7, 1.0] {
            let c = Risk::Cvar(alpha).measure(&returns, &w);
            proptest::prop_assert!(c >= last - 1e-12);
            last = c;
        }
        proptest::prop_assert!((last - Risk::Mean.measure(&returns, &w)).abs() < 1e-9 * last.abs().max(1.0));
        let choice = crate::evaluation::cautious_plan(&planner, person, Risk::Cvar(1.0)).unwrap();
        proptest::prop_assert!((choice.measure - choice.mean_plan_measure).abs() < 1e-9 * choice.measure.abs().max(1.0));
    }
}
