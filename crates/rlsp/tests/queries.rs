//! Questions to Alice and the cautious robot (docs/model.md section 13).

use rand::SeedableRng;
use rlsp::evaluation::{evaluate, EvaluationParams, Inference, Method, Planner, Risk, RlspParams};
use rlsp::inference::{AnswerModel, Answered, Answers, NutsParams, Question};
use rlsp::queries::{simulated_reply, Acquisition, AskParams, Asking, Belief, QuestionKinds};
use rlsp::Problem;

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
        let mut session = start.restart(AskParams {
            questions,
            ..AskParams::default()
        });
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
    let rerun = rlsp::evaluation::infer_with_answers(&p, &rlsp, Some(answers)).unwrap();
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
            let (s2, _) = mdp.successors_of_pair(s * na + a).iter().next().unwrap();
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
    let values = rlsp::queries::acquisition_values(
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
